"""validation/dehuller/steady.py's arithmetic on synthetic series (no LIGGGHTS): white noise is
called steady, a drift is not, a run-in is left out; the batch-means standard error against its
analytic value for white and for AR(1) noise; the revolutions of a hand-made run folder."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("steady", ROOT / "validation" / "dehuller" / "steady.py")
steady = importlib.util.module_from_spec(spec)
spec.loader.exec_module(steady)


def test_batch_means_se_by_hand():
    # batches of 2: means 1.5 and 3.5, their sd sqrt(2), over sqrt(2) batches: 1
    assert steady.batch_means_se([1, 2, 3, 4], 2) == pytest.approx(1.0, rel=1e-12)
    # a partial last batch is left out: [1, 2 | 3, 4 | 5] as above
    assert steady.batch_means_se([1, 2, 3, 4, 5], 2) == pytest.approx(1.0, rel=1e-12)
    assert math.isnan(steady.batch_means_se([1, 2, 3], 2))
    with pytest.raises(ValueError, match="batch must be >= 1, got 0"):
        steady.batch_means_se([1, 2], 0)


def test_batch_means_se_of_white_noise_is_sigma_over_root_n():
    # E[se^2] = sigma^2 / N for independent values, whatever the batch; the mean of R estimates
    # of se^2 from k batches has a relative sd of sqrt(2 / (k - 1) / R) (a chi-square's)
    rng = np.random.default_rng(11)
    sigma, n, batch, reps = 0.3, 400, 10, 2000
    k = n // batch
    se2 = np.array([steady.batch_means_se(rng.normal(5.0, sigma, n), batch) ** 2 for _ in range(reps)])
    tol = 5 * math.sqrt(2 / (k - 1) / reps)
    assert se2.mean() == pytest.approx(sigma ** 2 / n, rel=tol)


def test_batch_means_se_of_ar1_noise_counts_the_correlation():
    # AR(1), x_i = phi x_(i-1) + e_i: the variance of a batch mean of b values is
    # s^2 / b [(1 + phi) / (1 - phi) - 2 phi (1 - phi^b) / (b (1 - phi)^2)], s^2 = var(e) / (1 - phi^2);
    # batches of b >> 1 / (1 - phi) are nearly independent, so se^2 -> that over k
    rng = np.random.default_rng(5)
    phi, sd_e, n, b, reps = 0.5, 1.0, 2000, 100, 600
    k = n // b
    s2 = sd_e ** 2 / (1 - phi ** 2)
    var_bm = s2 / b * ((1 + phi) / (1 - phi) - 2 * phi * (1 - phi ** b) / (b * (1 - phi) ** 2))
    se2 = []
    for _ in range(reps):
        e = rng.normal(0, sd_e, n + 200)
        x = np.empty_like(e)
        x[0] = e[0]
        for i in range(1, len(e)):
            x[i] = phi * x[i - 1] + e[i]
        se2.append(steady.batch_means_se(x[200:], b) ** 2)
    tol = 5 * math.sqrt(2 / (k - 1) / reps) + 0.02   # and the batches' small correlation
    assert np.mean(se2) == pytest.approx(var_bm / k, rel=tol)
    # the naive one, batches of 1, is short by the factor (1 + phi) / (1 - phi) = 3 in se^2
    naive = np.mean([steady.batch_means_se(rng.normal(0, math.sqrt(s2), n), 1) ** 2 for _ in range(50)])
    assert np.mean(se2) / naive == pytest.approx(3.0, rel=0.15)


def test_white_noise_is_steady_from_the_start():
    # a difference of means over its standard error: about N(0, 1) for white noise, so at
    # z_max 2 about 95 % of series pass (a little fewer: the standard errors are estimated
    # from 12 and 25 batches)
    rng = np.random.default_rng(3)
    calls = [steady.steady_test(rng.normal(0.05, 0.01, 50))["steady"] for _ in range(400)]
    assert 0.88 <= np.mean(calls) <= 0.99
    onsets = [steady.steady_onset(rng.normal(0.05, 0.01, 50))["onset"] for _ in range(100)]
    assert np.mean(np.array(onsets) == 0) >= 0.88


def test_a_drift_is_not_steady():
    # a rise of 0.2 over 50 revolutions (0.004 a revolution), noise 0.01. On the shortest tail
    # tested, 25 revolutions: its last half's middle is 10 revolutions after its second quarter's,
    # 0.04 higher, against a standard error of about 0.007 (the parts' sds, noise and the drift
    # within them, 0.004 * length / sqrt(12), over the root of their lengths, 12 and 6): z about
    # 5.7, and more on longer tails; white noise alone would pass at z below 2
    rng = np.random.default_rng(4)
    t = np.arange(50)
    for _ in range(200):
        x = 0.05 + 0.2 * t / 50 + rng.normal(0, 0.01, 50)
        r = steady.steady_onset(x)
        assert not r["steady"] and r["onset"] == -1 and r["steady_from"] == -1
        assert "no onset leaves a steady tail of half the series (25 values)" in r["reason"]


def test_a_run_in_is_left_out():
    # an exponential run-in of 5 revolutions' time constant, 0.05 high at the start, then noise
    # 0.002: the test leaves the first quarter of the tail out (15 of 60 revolutions at onset 0,
    # where the run-in has fallen to 0.05 e^-3 = 0.0025), so the series is steady from at least
    # there; the mean from there is the level 0.03 within a few of its standard errors and the
    # run-in's remainder (at most 0.0025 e^(-k/5) averaged over the steady part: < 0.0003)
    rng = np.random.default_rng(8)
    k = np.arange(60)
    for _ in range(50):
        x = 0.03 + 0.05 * np.exp(-k / 5) + rng.normal(0, 0.002, 60)
        r = steady.steady_onset(x)
        assert r["steady"] and r["steady_from"] >= 15
        tail = x[r["steady_from"]:]
        se = steady.batch_means_se(tail)
        assert abs(tail.mean() - 0.03) <= 4 * se + 0.0003


def test_a_step_is_found():
    # a level of 1 for 20 revolutions, then 2 for 40, noise 0.05: the tail is steady once its
    # second quarter holds few enough of the step's low values: a quarter of 14 with k at 1 is
    # k / 14 low, and those values widen its sd to sqrt(k (14 - k)) / 14, so z = sqrt(14 k /
    # (14 - k)) without the noise and the half's error: 1.95 at k = 3, 2.37 at k = 4, which the
    # noise and the half's error bring near 2. Steady from at most 4 revolutions before the
    # step, the mean from there 2 less at most 4 / 44 (and the noise's 0.05 / sqrt(44))
    rng = np.random.default_rng(9)
    for _ in range(50):
        x = np.where(np.arange(60) < 20, 1.0, 2.0) + rng.normal(0, 0.05, 60)
        r = steady.steady_onset(x)
        assert r["steady"] and r["steady_from"] >= 16
        assert x[r["steady_from"]:].mean() == pytest.approx(2.0, abs=4 / 44 + 0.03)


def test_too_short_a_series_is_not_steady():
    r = steady.steady_onset(np.ones(10), min_values=16)
    assert not r["steady"] and "too short: 10 values" in r["reason"]
    assert not steady.steady_test([1.0, 2.0, 3.0])["steady"]


def test_rate_statistics_by_hand():
    s = steady.rate_statistics([0.0, 1.0, 2.0, 3.0])
    assert s["mean"] == pytest.approx(1.5) and s["sd"] == pytest.approx(math.sqrt(5 / 3))
    assert s["cv"] == pytest.approx(math.sqrt(5 / 3) / 1.5)
    assert s["p50"] == pytest.approx(1.5) and s["zero_fraction"] == pytest.approx(0.25)
    assert s["n"] == 4


def test_zones_of_hand_placed_kernels():
    g = {"disc_spacing": 0.045, "disc_thickness": 0.0125, "disc_radius": 0.125, "barrel_radius": 0.135}
    r = 0.002
    # in disc 2's plane beyond its rim; beside its face (gap 1 mm); midway between the discs;
    # against the barrel between them; against the end plate; beyond disc 1, away from walls
    x = np.array([0.0225, 0.0225 - 0.00625 - 0.001, 0.0, 0.0, 0.044, -0.036])
    rho = np.array([0.13, 0.08, 0.08, 0.132, 0.08, 0.08])
    zones = steady.zone_of(x, rho, np.full(6, r), g)
    assert list(zones) == ["rim", "disc_face", "between_discs", "barrel", "end_plate", "beyond_discs"]


def write_run(folder: Path, torque: float, rate_kg_s: float, lines: int, dt=5e-6, rpm=1500, every=0.01):
    """A run folder of the slice's tables: a constant torque on each disc, removal at a constant
    rate, a fifth of it on disc 1."""
    folder.mkdir()
    start, step_every = 14000, int(round(every / dt))
    omega = rpm * 2 * math.pi / 60
    (folder / "run_info.txt").write_text(
        f"milling_start_step {start}\nkernels 2\nrpm {rpm}\nomega_rad_s {omega}\ndt_s {dt}\n"
        f"milling_s {lines * every}\n")
    tq = ["# Time-averaged data for fix torque",
          "# TimeStep v_t_mill f_disc_1[4] f_disc_2[4] f_shaft[4] f_barrel[4] f_end_lo[4] f_end_hi[4]"]
    rem = ["# Time-averaged data for fix removal",
           "# TimeStep v_t_mill f_wear[1] f_wear[2] f_wear[3] f_wear[4] f_wear[7] f_wear[8] f_wear[9] "
           "f_wear[10] f_wear[11] f_wear[12] f_wear[13]", f"{start} 0" + " 0" * 11]
    for i in range(1, lines + 1):
        t = i * every
        tq.append(f"{start + i * step_every} {t - every / 2} {-torque} {-torque} 0 {torque} 0 0")
        m = rate_kg_s * t
        rem.append(f"{start + i * step_every} {t} {m} 0 {m / 2} {m / 2} 0 {m / 5} {m / 10} {m / 5} 0 0 0")
    (folder / "torque.txt").write_text("\n".join(tq) + "\n")
    (folder / "removal.txt").write_text("\n".join(rem) + "\n")
    (folder / "kernels_start.txt").write_text(
        f"ITEM: TIMESTEP\n{start}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n"
        "-0.05 0.05\n-0.14 0.14\n-0.14 0.14\nITEM: ATOMS id type x y z radius mass\n"
        "1 1 0 0 -0.1 0.002 0.02\n2 1 0.01 0 -0.1 0.002 0.03\n")


def test_revolutions_of_a_hand_made_run(tmp_path):
    # 1500 rpm: a revolution in 0.04 s, 4 lines of 0.01 s; 10 lines: 2 whole revolutions.
    # torque 0.03 N m on each disc: 0.06 driven, power 0.06 omega; removal 1e-6 kg/s of a
    # 0.05 kg charge: 0.002 % per s, a fifth of it by disc 1
    write_run(tmp_path / "run", torque=0.03, rate_kg_s=1e-6, lines=10)
    revs = steady.revolutions(tmp_path / "run")
    assert list(revs["revolution"]) == [1, 2]
    assert revs["t_end_s"].iloc[-1] == pytest.approx(0.08)
    assert revs["torque_driven_n_m"].to_numpy() == pytest.approx([0.06, 0.06])
    assert revs["power_w"].to_numpy() == pytest.approx(0.06 * 1500 * 2 * math.pi / 60)
    assert revs["removal_pct_per_s"].to_numpy() == pytest.approx(100 * 1e-6 / 0.05)
    assert revs["removal_disc_1_pct_per_s"].to_numpy() == pytest.approx(100 * 1e-6 / 0.05 / 5)


def test_an_interval_that_does_not_divide_the_revolution_is_refused(tmp_path):
    write_run(tmp_path / "run", torque=0.03, rate_kg_s=1e-6, lines=10, every=0.015)
    with pytest.raises(Exception, match=r"interval \(0.015 s, -var out_every\) does not divide the revolution \(0.04 s"):
        steady.revolutions(tmp_path / "run")


@pytest.mark.parametrize("argv,words", [
    (["--batch", "0"], "--batch must be >= 1, got 0"),
    (["--min-revolutions", "3"], "--min-revolutions must be >= 8"),
    (["--z-max", "0"], "--z-max must be > 0, got 0.0"),
])
def test_bad_options_are_refused_with_the_option_named(tmp_path, argv, words):
    with pytest.raises(SystemExit, match=words):
        steady.main(argv + ["--run-dir", str(tmp_path), "--out", str(tmp_path)])


def test_a_folder_without_a_run_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="no run_info.txt"):
        steady.main(["--run-dir", str(tmp_path / "none"), "--out", str(tmp_path)])
