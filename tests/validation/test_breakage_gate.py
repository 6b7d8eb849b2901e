"""validation/breakage/gate.py: Tavares and King's damage accumulation against hand cases (a
few loadings of known energy), its continuum form against the loading-by-loading law, and the
share of a lognormal population at or below a critical energy."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("gate", ROOT / "validation" / "breakage" / "gate.py")
gate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gate)


def test_damage_of_three_loadings_by_hand():
    # gamma = 2.5: D = r / (2 - D), i.e. D = 1 - sqrt(1 - r) with r = e / E
    # E0 = 100 J/kg; e = 19: D = 0.1, E = 90; e = 36 (r = 0.4): D = 1 - sqrt(0.6), E = 90 sqrt(0.6);
    # e = 80 >= 69.7: the third loading breaks the kernel
    assert gate.damage_one_loading(19.0, 100.0, 2.5) == pytest.approx(0.1, rel=1e-12)
    broke, strength = gate.accumulate_damage([19.0, 36.0], 100.0, 2.5)
    assert broke is None and strength == pytest.approx(90.0 * math.sqrt(0.6), rel=1e-12)
    broke, _ = gate.accumulate_damage([19.0, 36.0, 80.0], 100.0, 2.5)
    assert broke == 2
    # without the first two, 80 < 100 only damages it
    assert gate.accumulate_damage([80.0], 100.0, 2.5)[0] is None


def test_damage_of_one_loading_at_gamma_5_by_hand():
    # gamma = 5: D = (10 r / (15 - 5 D))^2; r = 0.3: D solves D (15 - 5 D)^2 = 9, D = 0.04174...
    d = gate.damage_one_loading(30.0, 100.0, 5.0)
    assert d * (15 - 5 * d) ** 2 == pytest.approx(9.0, rel=1e-10)
    assert 0.041 < d < 0.042


@pytest.mark.parametrize("gamma", [2.0, 4.0])
def test_continuum_form_matches_loading_by_loading(gamma):
    # many small loadings, the largest last: a kernel just above the critical strength
    # survives them, one just below breaks
    rng = np.random.default_rng(7)
    e = np.exp(rng.uniform(np.log(1e-3), np.log(1.0), 20000))
    e = np.append(e, 2.0)
    beta = 2 * gamma / 5
    e_crit = float(gate.critical_strength(np.array(np.sum(e[:-1] ** beta)), np.array(2.0), gamma))
    assert e_crit > 2.0
    assert gate.accumulate_damage(e, 1.02 * e_crit, gamma)[0] is None
    assert gate.accumulate_damage(e, 0.98 * e_crit, gamma)[0] is not None


def test_fraction_broken_of_a_lognormal_by_hand():
    assert gate.fraction_broken(np.array([242.0, 242.0]), 242.0, 0.5) == pytest.approx(0.5)
    # one sigma above the median: Phi(1) = 0.8413; far below: 0
    assert gate.fraction_broken(np.array([242.0 * math.e]), 242.0, 1.0) == pytest.approx(0.841345, rel=1e-5)
    assert gate.fraction_broken(np.array([242.0 * math.e, 1e-6]), 242.0, 1.0) == pytest.approx(0.841345 / 2, rel=1e-5)


def test_bin_mean_power_is_the_log_uniform_mean():
    low, high, beta = np.array([1e-3]), np.array([1e-3 * 10 ** 0.25]), 1.6
    x = np.exp(np.linspace(np.log(low[0]), np.log(high[0]), 200001))
    assert gate.bin_mean_power(low, high, beta)[0] == pytest.approx(np.mean(x ** beta), rel=1e-6)


# --- the speed study at equal removal (shepherd.py) and the gate on converged loads
# (gate_converged.py) ------------------------------------------------------------------------

def _module(name):
    s = importlib.util.spec_from_file_location(name, ROOT / "validation" / "breakage" / f"{name}.py")
    m = importlib.util.module_from_spec(s)
    s.loader.exec_module(m)
    return m


shepherd = _module("shepherd")
converged = _module("gate_converged")


def test_crossing_time_interpolates_between_outputs():
    # removal 0, 1.5, 2.5 % at 0, 1, 2 s: 2 % is reached half way through the second interval
    assert shepherd.crossing_time([0.0, 1.0, 2.0], [0.0, 1.5, 2.5], 2.0) == pytest.approx(1.5)
    # 0.25 s outputs, 1.9 then 2.3 %: a quarter of the way, 10.0625 s
    assert shepherd.crossing_time([9.75, 10.0, 10.25, 10.5], [1.7, 1.9, 2.3, 2.6], 2.0) == pytest.approx(10.0625)
    # reached on an output exactly, and never reached
    assert shepherd.crossing_time([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], 2.0) == pytest.approx(1.0)
    assert math.isnan(shepherd.crossing_time([0.0, 1.0], [0.5, 1.9], 2.0))
    with pytest.raises(ValueError, match="2 times for 3 values"):
        shepherd.crossing_time([0.0, 1.0], [0.0, 1.0, 2.0], 2.0)


def _fisher_by_hand(a, n1, b, n2):
    # hypergeometric probability of each table with the margins fixed; two-sided: the sum of
    # those no more probable than the observed one
    k, n = a + b, n1 + n2
    prob = lambda x: math.comb(n1, x) * math.comb(n2, k - x) / math.comb(n, k)  # noqa: E731
    observed = prob(a)
    return sum(prob(x) for x in range(max(0, k - n2), min(k, n1) + 1) if prob(x) <= observed * (1 + 1e-7))


def test_fisher_two_sided_on_small_tables_by_hand():
    # 1 of 10 against 6 of 10 broken, 7 broken in all: P(x) = C(10, x) C(10, 7 - x) / C(20, 7);
    # P(0) = P(7) = 120 / 77520, P(1) = P(6) = 1200 / 77520, P(2) = 11340 / 77520 more probable
    # than the observed: p = 2640 / 77520 = 0.03406
    p = shepherd.fisher_two_sided(1, 10, 6, 10)
    assert p == pytest.approx(_fisher_by_hand(1, 10, 6, 10), rel=1e-9)
    assert p == pytest.approx(2 * (math.comb(10, 0) * math.comb(10, 7) + math.comb(10, 1) * math.comb(10, 6))
                              / math.comb(20, 7), rel=1e-9)
    # a lopsided pair of unequal cells, and equal cells: p = 1
    assert shepherd.fisher_two_sided(3, 189, 12, 189) == pytest.approx(_fisher_by_hand(3, 189, 12, 189), rel=1e-9)
    assert shepherd.fisher_two_sided(5, 360, 5, 360) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="12 broken of 10 kernels"):
        shepherd.fisher_two_sided(12, 10, 1, 10)


def test_holm_by_hand():
    # p 0.01, 0.04, 0.03: sorted 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04 -> kept at 0.06
    assert shepherd.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    # capped at 1, and a single test unchanged
    assert shepherd.holm([0.5, 0.6, 0.2]) == pytest.approx([1.0, 1.0, 0.6])
    assert shepherd.holm([0.02]) == pytest.approx([0.02])


def test_dispersion_and_the_dispersed_test_by_hand():
    # one cell of two seeds: 10 and 30 broken of 100 each, share 0.2:
    # X^2 = (10 - 20)^2 / 16 + (30 - 20)^2 / 16 = 12.5 on 1 dof; a second cell of 20, 20 of 100
    # adds 0 on 1 dof: phi = 12.5 / 2
    assert shepherd.dispersion([[10, 30], [20, 20]], [[100, 100], [100, 100]]) == pytest.approx(6.25)
    # cells of one seed, or a share of 0, carry no dof
    assert math.isnan(shepherd.dispersion([[5], [0, 0]], [[100], [100, 100]]))
    # phi 6.25: 40 of 200 against 80 of 200 is tested as 6 of 32 against 13 of 32 (rounded)
    assert shepherd.fisher_dispersed(40, 200, 80, 200, 6.25) == pytest.approx(
        _fisher_by_hand(6, 32, 13, 32), rel=1e-9)
    # phi at most 1, or unknown: the counts as they are
    for phi in (0.7, float("nan")):
        assert shepherd.fisher_dispersed(40, 200, 80, 200, phi) == pytest.approx(
            shepherd.fisher_two_sided(40, 200, 80, 200), rel=1e-12)


def test_kept_rows_are_the_runs_not_read_again(tmp_path):
    import pandas as pd
    columns = ["strength", "fracture_energy_j_kg", "rpm", "seed", "deck_commit", "grain", "broken"]
    cells = pd.DataFrame([["24 J/kg", 24, 1000.0, 3, "abc1234", "millet", 9]], columns=columns)
    earlier = pd.DataFrame([["24 J/kg", 24, 1000.0, 3, "millet", 7],     # read again: dropped
                            ["24 J/kg", 24, 1000.0, 1, "millet", 8]],    # kept
                           columns=[c for c in columns if c != "deck_commit"])
    path = tmp_path / "shepherd.csv"
    earlier.to_csv(path, index=False)
    kept = shepherd.kept_rows(path, cells, "dee2a4f")
    assert kept["seed"].tolist() == [1] and kept["deck_commit"].tolist() == ["dee2a4f"]
    assert list(kept.columns) == columns
    with pytest.raises(SystemExit, match="--keep-commit"):
        shepherd.kept_rows(path, cells, None)


def test_converged_thresholds_are_contiguous_from_the_lowest():
    import pandas as pd
    rows = [("sorghum", "disk", 10, f"loadings/kernel/s > {t:g} J", v) for t, v in
            ((1e-8, "converged (within 25 %)"), (1e-7, "converged (within 25 %)"),
             (1e-6, "not converged"), (1e-5, "converged (within the seeds' spread)"),
             (1e-4, "none at any modulus"))]
    rows += [("millet", "cup walls", 10, f"loadings/kernel/s > {t:g} J", "not converged")
             for t in (1e-8, 1e-7, 1e-6, 1e-5, 1e-4)]
    table = pd.DataFrame(rows, columns=["grain", "kind", "every", "quantity", "verdict"])
    # 1e-5 J converged within the spread but above an unconverged 1e-6 J: not taken
    assert converged.converged_thresholds(table, "sorghum", "disk", 10) == [1e-8, 1e-7]
    assert converged.converged_thresholds(table, "millet", "cup walls", 10) == []
    with pytest.raises(ValueError, match="no verdict"):
        converged.converged_thresholds(table, "sorghum", "disk", 1)


def test_band_counts_by_lower_edges():
    # bins of 4 a decade from 1e-9 J: counts 1, 2, ... ; bands [1e-8, 1e-7) and [1e-7, inf)
    lows = 1e-9 * 10.0 ** (np.arange(16) / 4)
    counts = np.arange(1.0, 17.0)
    bands = converged.band_counts(lows, counts, [1e-8, 1e-7])
    assert bands == pytest.approx([5 + 6 + 7 + 8, sum(range(9, 17))])


def test_hertz_force_of_energy_and_mean_pressure_by_hand():
    # E* = 2 GPa, R = 2 mm: k = E* sqrt(R); at F = 10 N the stored energy is 8/15 k (3F/4k)^(5/3)
    e_star, radius, force = 2e9, 2e-3, 10.0
    k = e_star * math.sqrt(radius)
    energy = 8.0 * k / 15.0 * (3.0 * force / (4.0 * k)) ** (5.0 / 3.0)
    assert float(converged.hertz_force_of_energy(energy, radius, e_star)) == pytest.approx(force, rel=1e-12)
    # contact radius a = (3 F R / 4 E*)^(1/3) = (7.5e-12)^(1/3) m; mean pressure F / (pi a^2)
    a = (3 * 10.0 * 2e-3 / (4 * 2e9)) ** (1 / 3)
    assert a == pytest.approx(1.957434e-4, rel=1e-6)
    assert float(converged.hertz_mean_pressure(force, radius, e_star)) == pytest.approx(10.0 / (math.pi * a * a), rel=1e-12)


def test_fatigue_critical_with_a_threshold_by_hand():
    # gamma 2.5: beta 1, c = 1/2; bands at 0.01 and 1 J/kg with 1000 and 10 loadings:
    # E_crit = 1/2 (1000 x 0.01 + 10 x 1) + 1 = 11 J/kg; a threshold of 0.1 (of the largest,
    # 1 J/kg) leaves out the 0.01 J/kg band: 1/2 x 10 + 1 = 6 J/kg
    e, n = np.array([0.01, 1.0]), np.array([1000.0, 10.0])
    assert converged.fatigue_critical(e, n, 2.5, 0.0) == pytest.approx(11.0, rel=1e-12)
    assert converged.fatigue_critical(e, n, 2.5, 0.1) == pytest.approx(6.0, rel=1e-12)
    assert converged.fatigue_critical(e, np.zeros(2), 2.5, 0.0) == 0.0


def test_the_one_percent_quantile():
    # the median at which 1 % of the kernels break is e_crit exp(2.326 sigma): Phi(-2.326) = 1 %
    from scipy.special import ndtr
    assert float(ndtr(-converged.Z_99)) == pytest.approx(0.01, rel=1e-9)


def test_wilson_interval_by_hand():
    # 0 of 189: the interval is [0, z^2 / (n + z^2)]; 18 of 360 (p = 0.05) by the formula
    z = 1.959964
    low, high = shepherd.wilson(np.array([0, 18]), np.array([189, 360]))
    assert low[0] == pytest.approx(0.0, abs=1e-15) and high[0] == pytest.approx(z * z / (189 + z * z), rel=1e-12)
    n, p = 360.0, 0.05
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    assert (low[1], high[1]) == pytest.approx((centre - half, centre + half), rel=1e-12)
    assert 0.031 < low[1] < 0.05 < high[1] < 0.08
