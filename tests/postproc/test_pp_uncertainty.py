"""tadd_post.uncertainty: the experiment's rounding, the parameters' joint covariance, the
model's discrepancy, the coverage factor, the interval's terms, the flags' rules and the
comparison against an interval; each worked out here by hand."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from pp_paths import PAPER_DATA, REPO
from tadd_post import analysis, experiments
from tadd_post.uncertainty import (comparison, coverage, discrepancy, experiment, flags,
                                   interval, parameters, results)

U_C = 0.005 / math.sqrt(3.0)   # a coefficient printed to two decimals


def test_a_rounded_line_s_values_share_its_rounding():
    cov = experiment.line_covariance([15.0, 60.0])
    assert cov[0, 1] == pytest.approx((15 * 60 + 1) * U_C ** 2)
    assert cov[1, 1] == pytest.approx((60 * 60 + 1) * U_C ** 2)
    # a = 0.03 +- 0.005 is +-1.2 pp at 240 s: standard uncertainty 1.2 / sqrt 3 with b's
    assert experiment.line_value_u(240.0) == pytest.approx(
        math.sqrt((1.2 / math.sqrt(3)) ** 2 + U_C ** 2))
    assert experiment.point_u("measured", 240.0) == pytest.approx(0.05 / math.sqrt(3))
    assert experiment.point_u("fit", 60.0, given=0.2) == 0.2


def test_the_sorghum_240_s_line_against_the_weighing():
    c = experiment.line_against_weighing(0.03, 0.48, 240.0, 8.5)
    assert c["line"] == pytest.approx(7.68) and c["gap"] == pytest.approx(0.82)
    need = (8.5 - 0.48) / 240.0
    assert c["a_needed"] == pytest.approx(need) and c["within_rounding"]
    assert c["share_allowing"] == pytest.approx((0.035 - need) / 0.01)
    assert "inconsistency of the data" in experiment.inconsistency_note(0.03, 0.48, 240, 8.5)
    # a weighing the rounding cannot reach
    assert not experiment.line_against_weighing(0.03, 0.48, 240.0, 9.5)["within_rounding"]


def test_scale_fit_by_hand():
    t = np.array([15.0, 30.0, 45.0, 60.0])
    Y = 0.043 * t + 0.01
    y = 0.04 * t + 0.15
    got = parameters.scale_fit(Y, y, experiment.line_covariance(t))
    sYY = np.sum(Y * Y)
    assert got["f"] == pytest.approx(np.sum(Y * y) / sYY)
    dfa, dfb = np.sum(Y * t) / sYY, np.sum(Y) / sYY   # f's derivatives by a and b
    assert got["u_f"] == pytest.approx(math.sqrt(dfa ** 2 + dfb ** 2) * U_C)


def test_coat_gradient_is_the_hull_rule_s():
    s, e, h, D = 5.0, 0.2, 8.0, 0.02   # Y = h + e (100 s D - h) once through
    Y = lambda s_, e_: h + e_ * (100 * s_ * D - h)
    gs, ge = parameters.coat_gradient(Y(s, e), s, e, h)
    eps = 1e-6
    assert gs == pytest.approx((Y(s + eps, e) - Y(s - eps, e)) / (2 * eps), rel=1e-6)
    assert ge == pytest.approx((Y(s, e + eps) - Y(s, e - eps)) / (2 * eps), rel=1e-6)
    assert parameters.coat_gradient(4.0, s, e, h) == (4.0 / s, 0.0)


def test_joint_covariance_of_a_line_and_a_weighing_by_hand():
    """Four points of one line fix the scale; the weighing past the coat then fixes the
    endosperm: var_s from the line, cov = -g_s / g_e var_s, var_e = (u_w^2 + g_s^2 var_s) / g_e^2."""
    t = np.array([15.0, 30.0, 45.0, 60.0])
    s, e, h = 5.0, 0.12, 8.3
    Y = 0.043 * t
    y240 = 8.5
    pts = pd.DataFrame({"grain": ["g"] * 5, "series_s": [60.0] * 4 + [240.0],
                        "t_s": list(t) + [240.0], "kind": ["fit"] * 4 + ["measured"],
                        "sim_pct": list(Y) + [y240]})
    J = parameters.target_jacobian(pts, {"wear_scale": s, "endosperm": e}, {"g": h})
    C = parameters.fit_covariance(J, parameters.experiment_covariance(pts))
    k = Y / s
    w = k / np.sum(k * k)
    var_s = w @ experiment.line_covariance(t) @ w
    gs, ge = (e * h + y240 - h) / s, (y240 - h) / e
    assert C[0, 0] == pytest.approx(var_s)
    assert C[0, 1] == pytest.approx(-gs / ge * var_s)
    assert C[1, 1] == pytest.approx(((0.05 / math.sqrt(3)) ** 2 + gs ** 2 * var_s) / ge ** 2)


def test_the_committed_calibration_s_joint_covariance():
    jc = parameters.joint_calibration()
    assert jc.joint and jc.correlation < -0.5   # a higher scale needs a smaller endosperm
    rows = results.read_removal_rows()
    d = rows[(rows["grain"] == "sorghum") & (rows["series_s"] == 60.0)].sort_values("t_s")
    s = jc.values["wear_scale"]
    w = (d["sim_pct"] / s).to_numpy() / np.sum((d["sim_pct"] / s).to_numpy() ** 2)
    var_s = w @ experiment.line_covariance(d["t_s"].to_numpy()) @ w
    assert jc.cov_experiment[0, 0] == pytest.approx(var_s, rel=1e-9)
    assert jc.u("wear_scale") == pytest.approx(math.sqrt(var_s + 0.011 ** 2), rel=1e-9)
    g = {"wear_scale": 2.0, "endosperm": -3.0}
    c = jc.cov
    assert parameters.propagate(g, c) == pytest.approx(
        math.sqrt(4 * c[0, 0] + 9 * c[1, 1] - 12 * c[0, 1]))


def _misses():
    # two held-out series: A misses by 0.5 at both points with u 0.3 (excess 0.16), B by 0.1
    # with u 0.2 (excess negative: -0.03)
    return pd.DataFrame({"case": ["a", "a", "b"], "held_out": ["A", "A", "B"],
                         "fitted_to": ["B", "B", "A"], "diff_pp": [0.5, -0.5, 0.1],
                         "u_exp_pp": [0.3, 0.3, 0.2], "u_pred_pp": [0.0, 0.0, 0.0],
                         "se_pp": [0.0, 0.0, 0.0]})


def test_discrepancy_by_the_method_of_moments():
    d = discrepancy.estimate(_misses())
    assert d.sigma_pp == pytest.approx(math.sqrt((0.16 - 0.03) / 2)) and d.dof == 2
    # without A: only b, which fits to A, is left out too: nothing to estimate from
    assert math.isnan(discrepancy.estimate(_misses(), without="A").sigma_pp)
    m = _misses().assign(fitted_to="C")
    assert discrepancy.estimate(m, without="A").sigma_pp == 0.0   # floored at 0


def test_coverage_factor_by_welch_satterthwaite():
    k, nu = discrepancy.coverage_factor({"a": 1.0, "b": 1.0}, {"b": 4})
    assert nu == pytest.approx(4.0 * 4.0)            # (1 + 1)^2 / (1 / 4)
    assert k == pytest.approx(stats.t.ppf(0.975, 16.0))
    assert discrepancy.coverage_factor({"a": 1.0}, {})[0] == pytest.approx(stats.norm.ppf(0.975))


def test_an_interval_names_its_terms_and_one_sample_apart():
    iv = interval.PredictionInterval(100.0, "s", [interval.Term("a", 3.0, "x"),
                                                  interval.Term("b", 4.0, "y")],
                                     sample_sd=12.0, sample_what="cups")
    z = stats.norm.ppf(0.975)
    assert iv.u == pytest.approx(5.0) and iv.half_width == pytest.approx(5.0 * z)
    assert iv.sample_half_width == pytest.approx(13.0 * z)
    text = "\n".join(iv.lines())
    assert "a: 3 s: x" in text and "b: 4 s: y" in text and "one sample" in text


def test_flags_and_their_rules():
    assert flags.doublings(588, 63, 120) == pytest.approx(math.log2(588 / 120))
    assert flags.doublings(90, 63, 120) == 0.0
    fl = flags.question_flags(rpm=1500, rpm_range=(1500, 1500), modulus_pa=1.426e9,
                              modulus_range=(9e8, 1e9), kernels=588, kernels_range=(63, 120),
                              grain="labsorg", grains=("sorghum", "millet"), breakage=True)
    names = [f.quantity for f in fl]
    assert names == ["modulus of rigidity used 1426 MPa", "kernels per cup 588 kernels",
                     "breakage on", "grain labsorg"]
    assert flags.discrepancy_factor(fl) == pytest.approx(
        1 + math.log2(1.426) + math.log2(588 / 120) + 1 + 1)
    with pytest.raises(flags.FlagRefused, match="disk speed 7000 rpm"):
        flags.question_flags(rpm=7000, rpm_range=(1500, 1500), modulus_pa=1e9,
                             modulus_range=(9e8, 1e9), kernels=None, kernels_range=(63, 120),
                             grain="sorghum", grains=("sorghum",), breakage=False)
    f, term = flags.coat_flag(10.0, 8.3, 300.0, 240.0, 0.4)
    assert term == pytest.approx(60.0 * 0.4) and "8.5 %" in f.checked
    assert flags.coat_flag(8.4, 8.3, 230.0, 240.0, 0.4) == (None, 0.0)


def test_coverage_of_the_committed_results():
    cov = coverage.build()
    rows = results.read_removal_rows()
    exp = experiments.load(PAPER_DATA).removal
    # sorghum 60 s -> millet 60 s at 60 s: the millet curve scaled by sorghum's own factor
    s = rows[(rows["grain"] == "sorghum") & (rows["series_s"] == 60.0)].sort_values("t_s")
    y = exp[(exp["grain"] == "sorghum") & (exp["series_s"] == 60)].sort_values("retention_s")
    f = np.sum(s["sim_pct"].to_numpy() * y["pct_removed"].to_numpy()) / np.sum(s["sim_pct"] ** 2)
    m60 = rows[(rows["grain"] == "millet") & (rows["t_s"] == 60.0)]["sim_pct"].iloc[0]
    r = cov[(cov["case"] == "sorghum 60 s -> millet 60 s") & (cov["t_s"] == 60.0)].iloc[0]
    assert r["pred_pct"] == pytest.approx(f * m60)
    # its interval: k u about the prediction, the discrepancy estimated without millet 60 s
    pts = coverage.held_out_points(rows, exp, parameters.joint_calibration())
    d = discrepancy.estimate(pts, without="millet 60 s")
    assert r["sigma_pp"] == pytest.approx(d.sigma_pp)
    u = math.sqrt(r["u_exp_pp"] ** 2 + r["u_pred_pp"] ** 2 + r["se_pp"] ** 2 + d.sigma_pp ** 2)
    assert r["half_width_pp"] == pytest.approx(r["k"] * u)
    assert r["covered"] == (abs(r["pred_pct"] - 2.68) <= r["half_width_pp"])
    # no case holds out sorghum's 240 s value (the calibration is fitted to its weighing)
    assert not ((cov["held_out"] == "sorghum 240 s") & (cov["t_s"] == 240.0)).any()


def test_the_kernel_state_model_s_error_joins_each_interval_as_a_known_term():
    pts = coverage.held_out_points(results.read_removal_rows(), experiments.load(PAPER_DATA).removal,
                                   parameters.joint_calibration())
    plain = coverage.coverage(pts)
    e = 0.3     # pp: as large as the discrepancy, so that the change shows
    more = coverage.coverage(pts, model_error=lambda grain, t: e)
    assert (more["u_model_pp"] == e).all()
    for a, b in zip(plain.itertuples(), more.itertuples()):
        rest = math.sqrt(a.u_exp_pp ** 2 + a.u_pred_pp ** 2 + a.se_pp ** 2 + e ** 2)
        k, _ = discrepancy.coverage_factor({"known": rest, "discrepancy": a.sigma_pp},
                                           {"discrepancy": a.dof})
        assert b.half_width_pp == pytest.approx(k * math.sqrt(rest ** 2 + a.sigma_pp ** 2))
        assert b.half_width_pp > a.half_width_pp
    # predict's own term, from the committed validation: far below every discrepancy
    err = coverage.kernel_state_error()
    assert 0 < err("millet", 240.0) < 0.05 and 0 < err("sorghum", 60.0) < 0.05


def test_the_committed_coverage_section_is_current():
    data = experiments.load(PAPER_DATA)
    text = "\n".join(coverage.markdown(coverage.build(), data.removal, data)) + "\n"
    assert (REPO / "validation" / "coverage.md").read_text() == text, \
        f"validation/coverage.md is stale: remake it with {coverage.COMMAND}"


def _section(text, head="## Coverage of the 95 % interval"):
    """The lines of the section whose heading starts with ``head``, up to the next one."""
    lines = text.splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith(head))
    j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("## ")), len(lines))
    while lines[j - 1] == "":
        j -= 1
    return lines[i:j]


def test_the_committed_validation_report_holds_its_coverage_section_current():
    data = experiments.load(PAPER_DATA)
    want = coverage.report_section(results.REPORT, data)
    assert "`make validate`" in want[2]    # says what remakes it
    assert _section(results.REPORT.read_text()) == want, \
        f"validation/REPORT.md's coverage section is stale: {coverage.REPORT_COMMAND} remakes it"


def test_compare_tests_a_single_value_by_the_interval_and_keeps_welch_for_replicates():
    removal = pd.DataFrame({"t_s": [60.0] * 3, "cup": [1, 2, 3], "grain": ["sorghum"] * 3,
                            "pct_removed": [2.5, 2.6, 2.7]})
    exp = pd.DataFrame({"grain": ["sorghum"] * 3, "series_s": [60.0] * 3,
                        "retention_s": [60.0] * 3, "pct_removed": [2.55, 2.0, 2.2],
                        "uncertainty_pct": [np.nan] * 3, "kind": ["fit", "measured", "measured"],
                        "source": ["x"] * 3})
    disc = discrepancy.Discrepancy(0.2, 4, 1, 1, 0.3, ("A",))
    iv = comparison.difference_interval(None, disc, {"sorghum": 8.3})
    got = analysis.compare(removal, exp, interval=iv).set_index("kind")
    one = got.loc["fit"]
    u = math.sqrt(experiment.line_value_u(60.0) ** 2 + 0.2 ** 2 + (0.1 / math.sqrt(3)) ** 2)
    k, _ = discrepancy.coverage_factor({"e": experiment.line_value_u(60.0), "discrepancy": 0.2,
                                        "se": 0.1 / math.sqrt(3)}, {"discrepancy": 4})
    assert one["test"] == "interval" and np.isnan(one["p"])
    assert one["half_width_pp"] == pytest.approx(k * u)
    assert one["inside"] == (abs(2.6 - 2.55) <= k * u)
    two = got.loc["measured"]
    assert two["test"] == "Welch"
    ref = stats.ttest_ind([2.5, 2.6, 2.7], [2.0, 2.2], equal_var=False)
    assert two["p"] == pytest.approx(ref.pvalue)


def test_the_compare_command_holds_each_single_value_to_its_interval(tmp_path, capsys):
    from pp_paths import RUN_SMALL
    from tadd_post import cli
    out = tmp_path / "cmp.csv"
    assert cli.main(["compare", str(RUN_SMALL), "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "note, sorghum 240 s at 240 s: the data disagree with themselves" in text
    got = pd.read_csv(out)
    assert set(got["test"]) == {"interval"}   # the paper's values carry no replicates
    # the run is not at the committed wear_scale: no parameters' term; the committed discrepancy
    _cal, disc = coverage.committed_discrepancy()
    r = got[(got["grain"] == "millet") & (got["series_s"] == 60) & (got["t_s"] == 60)].iloc[0]
    # the fixture's 4 millet kernels a cup: log2(63 / 4) doublings below the validated 63-120,
    # each one discrepancy more (tadd_post.uncertainty.flags)
    factor = 1.0 + math.log2(63.0 / 4.0)
    assert "FLAG, millet: kernels per cup 4 kernels" in text
    terms = {"experiment": experiment.line_value_u(60.0), "discrepancy": disc.sigma_pp * factor,
             "se": r["sim_std"] / math.sqrt(r["sim_n"])}
    k, _ = discrepancy.coverage_factor(terms, {"discrepancy": disc.dof})
    half = k * math.sqrt(sum(v * v for v in terms.values()))
    assert r["half_width_pp"] == pytest.approx(half)
    assert bool(r["inside"]) == (abs(r["diff_pp"]) <= half)
