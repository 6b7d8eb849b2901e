"""tadd-post predict (tadd_post.predict): the time to a target removal and its uncertainty on a
synthetic run whose curve is known in closed form, worked out here by hand; the extrapolation
warnings against what validation covers; bad options refused with the value named; a dry run;
a tiny real run that answers."""

import math
import re

import numpy as np
import pytest

from pp_helpers import write_synthetic_grain_run
from pp_paths import PAPER_DATA, REPO
from tadd_post import cli, experiments, frontend, launch, predict, validation
from tadd_post.uncertainty import discrepancy, flags, parameters
from tadd_post.runs import Run

# the synthetic TADD: six sorghum cups whose grains are asked for a demand growing linearly in
# time, at a rate C[k] per s (fraction of the grain's mass at wear_scale 1), all grains of a cup
# alike; made at wear_scale S, endosperm E, coat H, wear_speedup 4, sampled every 5 s to 240 s
S, U_S = 5.0, 0.25
E, U_E = 0.2, 0.04
H = 0.08
C = {1: 1.8e-4, 2: 2.0e-4, 3: 2.2e-4, 4: 1.9e-4, 5: 2.1e-4, 6: 2.0e-4}
CUPS = {k: "sorghum" for k in C}
TARGET = 10.0   # %: every cup is through its coat by then (all kinks before 100 s)


def _run(tmp_path):
    return Run(write_synthetic_grain_run(
        tmp_path / "seed1", CUPS, lambda k, i, t: C[k] * np.asarray(t, float),
        {k: [3e-5] * 4 for k in CUPS}, scale=S, hull={k: H for k in CUPS}, endosperm=E,
        t_end=240.0, dump_dt=5.0, speedup=4.0))


def _crossing(rate_sum, s, e, z=TARGET):
    """Past its coat a cup removes 100 (H + e (s c t - H)) %: it reaches z at this t."""
    return (z / 100.0 - H * (1.0 - e)) / (e * s * rate_sum)


def test_time_and_its_uncertainty_by_hand(tmp_path):
    run = _run(tmp_path)
    cal = {"wear_scale": {"value": S, "u": U_S}, "endosperm": {"value": E, "u": U_E}}
    a = predict.answer([run], "sorghum", TARGET, 4.0, cal)
    c_mean = np.mean(list(C.values()))
    # the mean of the cups is linear past every kink: it crosses at the mean rate's time
    t0 = _crossing(c_mean, S, E)
    assert a.reached and a.t_s == pytest.approx(t0, rel=1e-9)
    # each cup is a sample: its own crossing, their standard error
    t_cups = [_crossing(c, S, E) for c in C.values()]
    sd = np.std(t_cups, ddof=1)
    assert a.n_samples == 6 and a.sd_samples == pytest.approx(sd, rel=1e-9)
    assert a.u["seeds"] == pytest.approx(sd / math.sqrt(6), rel=1e-9)
    # wear_scale +- u: t = K / s, half the difference of K/(s - u) and K/(s + u)
    k_s = t0 * S
    u_s = (k_s / (S - U_S) - k_s / (S + U_S)) / 2
    # endosperm +- u: t = (z - H) / (e s c) + H / (s c)
    k_e = (TARGET / 100.0 - H) / (S * c_mean)
    u_e = (k_e / (E - U_E) - k_e / (E + U_E)) / 2
    shifts = a.shifts.set_index("parameter")["u_t"]
    assert shifts["wear_scale"] == pytest.approx(u_s, rel=1e-9)
    assert shifts["endosperm"] == pytest.approx(u_e, rel=1e-9)
    assert a.u["calibration"] == pytest.approx(math.hypot(u_s, u_e), rel=1e-9)
    # acceleration: the study's largest relative difference at s = 4 (sorghum 9.858 against
    # 9.829, millet 8.928 against 8.903), times the target, over the slope 100 e s c
    rel = max(abs(9.858 - 9.829) / 9.829, abs(8.928 - 8.903) / 8.903)
    slope = 100.0 * E * S * c_mean
    assert a.slope == pytest.approx(slope, rel=1e-9)
    assert a.u["acceleration"] == pytest.approx(rel * TARGET / slope, rel=1e-9)
    total = math.sqrt(u_s ** 2 + u_e ** 2 + (sd / math.sqrt(6)) ** 2 + (rel * TARGET / slope) ** 2)
    assert a.u["total"] == pytest.approx(total, rel=1e-9)


def test_the_parameters_jointly_and_the_named_terms(tmp_path):
    """The time's derivatives by the parameters (from the shifts) carried through their
    covariance, correlation rho: u^2 = (g_s u_s)^2 + (g_e u_e)^2 + 2 rho g_s g_e u_s u_e; and
    the discrepancy (pp) over the slope, times the flags' factor."""
    run = _run(tmp_path)
    rho = -0.9
    c = np.array([[U_S ** 2, rho * U_S * U_E], [rho * U_S * U_E, U_E ** 2]])
    cal = parameters.JointCalibration({"wear_scale": S, "endosperm": E}, c, np.zeros((2, 2)),
                                      True)
    disc = discrepancy.Discrepancy(0.3, 3, 5, 20, 0.35, ("a", "b", "c"))
    fl = [flags.Flag("kernels per cup 240 kernels", "63-120", 1.0, "rule")]
    a = predict.answer([run], "sorghum", TARGET, 4.0, cal, disc=disc, flags=fl)
    c_mean = np.mean(list(C.values()))
    g_s = (_crossing(c_mean, S + U_S, E) - _crossing(c_mean, S - U_S, E)) / (2 * U_S)
    g_e = (_crossing(c_mean, S, E + U_E) - _crossing(c_mean, S, E - U_E)) / (2 * U_E)
    assert g_s < 0 and g_e < 0
    want = math.sqrt((g_s * U_S) ** 2 + (g_e * U_E) ** 2 + 2 * rho * g_s * g_e * U_S * U_E)
    assert a.u["calibration"] == pytest.approx(want, rel=1e-9)
    slope = 100.0 * E * S * c_mean
    assert a.u["discrepancy"] == pytest.approx(0.3 * 2.0 / slope, rel=1e-9)
    names = [t.name for t in a.interval.terms]
    assert names[:5] == ["parameters, from the experiment's rounding",
                         "parameters, from the calibration's cups", "model's discrepancy",
                         "acceleration", "standard error of the mean"]
    lines = predict.answer_lines(predict.Question("sorghum", 1500.0, TARGET), a)
    assert lines[0].startswith(f"time to {TARGET:g} % removed: {a.t_s:.4g} s +- ")
    assert any(l.startswith("  FLAG: kernels per cup 240 kernels") for l in lines)
    assert any("not a lab's replicate scatter" in l for l in lines)


def test_a_target_beyond_the_run_is_not_reached(tmp_path):
    """Not by a straight line: the end's rate to the coat, the endosperm's share of it past."""
    run = Run(write_synthetic_grain_run(
        tmp_path / "short", CUPS, lambda k, i, t: C[k] * np.asarray(t, float),
        {k: [3e-5] * 4 for k in CUPS}, scale=S, hull={k: H for k in CUPS}, endosperm=E,
        t_end=60.0, dump_dt=5.0, speedup=4.0))
    a = predict.answer([run], "sorghum", 10.0, 4.0, {})
    assert not a.reached and math.isnan(a.t_s) and math.isnan(a.u["total"])
    c_mean = np.mean(list(C.values()))
    rate = 100.0 * S * c_mean                       # %/s while in the coat
    assert a.pct_end == pytest.approx(rate * 60.0, rel=1e-9)
    need = 60.0 + (100 * H - rate * 60.0) / rate + (10.0 - 100 * H) / (E * rate)
    assert predict.time_needed(a, 100 * H, E) == pytest.approx(need, rel=1e-9)
    cost = {"wall_setup_s": 30.0, "wall_per_sim_s": 5.0, "kernels": 24.0}
    line = predict.answer_lines(predict.Question("sorghum", 1500.0, 10.0), a, 100 * H, E,
                                cost)[0]
    assert line.startswith("time to 10 % removed: not reached in the simulated time")
    run_s = math.ceil(need * 1.2)
    assert f"--time {run_s:g} s" in line
    assert f"about {(30.0 + 5.0 * run_s / 4.0) / 60:.3g} min a seed" in line


def test_a_run_s_own_cost():
    from pp_paths import FIXTURES
    cost = predict.run_cost(Run(FIXTURES / "run_small"))
    # log.liggghts: 2000, 2000, 6000, 4000 steps before the dehulling (step 14000), 6000 in it
    assert cost["wall_setup_s"] == pytest.approx(0.00212487 + 0.0170702 + 0.037092 + 0.0341541)
    assert cost["wall_per_sim_s"] == pytest.approx(0.0606555 / 6000 / 1e-5)
    assert cost["kernels"] == 21


def test_the_lab_s_ahi():
    assert predict.parse_lab_ahi("30+-2") == (30.0, 2.0)
    assert predict.parse_lab_ahi("30") == (30.0, None)
    for bad in ("thirty", "30+-x", "-3+-1"):
        with pytest.raises(predict.PredictError, match="--lab-ahi"):
            predict.parse_lab_ahi(bad)
    rel, why = predict.lab_ahi_rel_u("sorghum", 30.0, 2.0)
    assert rel is None and "not fitted to it" in why   # sorghum's G is Table 1's


def test_acceleration_rows_are_the_study_s():
    """ACCELERATION_STUDY holds the rows of bench/RESULTS.md's acceleration table."""
    text = (REPO / "bench" / "RESULTS.md").read_text()
    section = text.split("## Wear acceleration", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\| (\d+) \| [0-9.]+ \| ([0-9.]+) \| ([0-9.]+) \|", line)
        if m:
            rows[float(m.group(1))] = (float(m.group(2)), float(m.group(3)))
    assert rows == {row[0]: row[1:] for row in predict.ACCELERATION_STUDY}
    assert predict.acceleration_error(1.0) == 0.0
    assert predict.acceleration_error(16.0) == pytest.approx((9.982 - 9.829) / 9.829)
    with pytest.raises(predict.PredictError, match="--speedup 32"):
        predict.acceleration_error(32.0)


def test_calibration_parameters_of_the_committed_file():
    path = REPO / "decks" / "calibration.in"
    got = predict.calibration_parameters(path)
    text = path.read_text()
    for name in ("wear_scale", "endosperm"):
        # the value LIGGGHTS reads, and the two uncertainties of the header, read another way
        value = float(re.search(rf"^variable {name} index (\S+)", text, re.M).group(1))
        u = re.search(rf"^# fitted {name}: \S+ \+- (\S+) \(replicate cups, jackknife\) \+- (\S+) ",
                      text, re.M).groups()
        assert got[name]["value"] == pytest.approx(value)
        assert got[name]["u"] == pytest.approx(math.hypot(*map(float, u)))


def test_extrapolation_warnings():
    cov = validation.covered(experiments.load(PAPER_DATA))
    # make validate: sorghum and millet at the deck's 1500 rpm (Table 1: G 1000 and 900 MPa),
    # the experiment's values compared from 0.75 % (sorghum at 15 s) to 8.5 % (weighed at 240 s)
    assert cov.rpm == (1500.0, 1500.0) and cov.shear_modulus_pa == (0.9e9, 1.0e9)
    assert cov.pct_removed == (0.75, 8.5) and cov.t_s == (15.0, 240.0)
    inside = predict.Question("sorghum", 1500.0, 8.5)
    assert predict.extrapolations(inside, cov, 1.0e9) == []
    slow = predict.extrapolations(predict.Question("sorghum", 1000.0, 8.5), cov, 1.0e9)
    assert len(slow) == 1 and slow[0].startswith("disk speed 1000 rpm: validation covers 1500")
    hard = predict.extrapolations(inside, cov, 2.0e9)
    assert len(hard) == 1 and "modulus of rigidity 2000 MPa" in hard[0]
    far = predict.extrapolations(predict.Question("millet", 1500.0, 12.0, time_s=400.0), cov,
                                 0.9e9, t_answer=310.0)
    assert [w.split()[0] for w in far] == ["removal", "310"]
    # the time simulated is not the question: the time found is
    assert predict.extrapolations(predict.Question("sorghum", 1500.0, 8.5, time_s=400.0), cov,
                                  1.0e9, t_answer=239.0) == []


@pytest.mark.parametrize("args, named", [
    (["--rpm", "-5"], "argument --rpm: a disk speed > 0 rpm, got -5"),
    (["--rpm", "fast"], "argument --rpm: not a number: 'fast'"),
    (["--speedup", "32"], "argument --speedup: a wear_speedup from 1 to 16"),
    (["--seeds", "0"], "argument --seeds: 1 to 20 replicate seeds"),
    (["--target", "150"], "argument --target: a % removed in (0, 100), got 150"),
    (["--time", "0"], "argument --time: an experiment time > 0 s, got 0"),
])
def test_bad_options_refused_with_their_value(args, named, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["predict", "sorghum"] + args)
    assert exc.value.code == 2
    assert named in capsys.readouterr().err


@pytest.mark.parametrize("args, named", [
    (["sorgum"], "grain 'sorgum': there is no preset grains/sorgum.in; did you mean sorghum?"),
    (["sorghum", "-var", "rpm", "1000"], "-var rpm 1000: predict sets rpm from --rpm"),
    (["sorghum", "-var", "cup2", "millet"], "-var cup2 millet: predict fills every cup"),
    (["sorghum", "-var", "wear_scale", "3"], "-var wear_scale 3: predict sets wear_scale from "
                                             "the committed calibration"),
    (["sorghum", "--reuse"], "--reuse needs --out DIR"),
    (["sorghum", "--rpm", "7000"], "disk speed 7000 rpm: more than a factor 4 beyond what "
                                   "validation checked (1500 rpm)"),
    (["sorghum", "--lab-ahi", "30+-two"], "--lab-ahi 30+-two: give SECONDS or SECONDS+-SD"),
])
def test_bad_questions_refused(args, named, capsys, tmp_path):
    assert cli.main(["predict"] + args + ["--runs-dir", str(tmp_path), "--dry-run"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("tadd-post predict: error: ") and named in err


needs_build = pytest.mark.skipif(not launch.LAUNCHER.is_file(), reason="needs make build")


def _dry_run(out, capsys, *args):
    """predict ... --out OUT --dry-run: what it printed and its run lines."""
    assert cli.main(["predict", *args, "--out", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    return text, [l for l in text.splitlines() if "liggghts-abrasion" in l]


@pytest.mark.liggghts
@needs_build
def test_dry_run_says_what_it_would_run(tmp_path, capsys):
    out = tmp_path / "p"
    text, runs = _dry_run(out, capsys, "millet", "--rpm", "1000", "--target", "3", "--seeds",
                          "2", "--speedup", "16", "--full-dem")
    assert "FLAG: disk speed 1000 rpm: outside the checked 1500 rpm" in text
    assert len(runs) == 2 and all("-var cup6 millet" in l and "-var rpm 1000" in l and
                                  "-var retention 18.75 -var wear_speedup 16" in l for l in runs)
    assert "-var seed 1 " in runs[0] and "-var seed 2 " in runs[1]
    assert "would then answer from 12 samples" in text
    assert "300 s of the experiment as 18.75 s simulated" in text
    assert not out.exists()


@pytest.mark.liggghts
@needs_build
def test_a_tiny_run_answers(tmp_path, capsys):
    """A few hundredths of a second at np 1: a time, or plainly not reached."""
    out = tmp_path / "tiny"
    rc = cli.main(["predict", "sorghum", "--full-dem", "--target", "0.05", "--time", "0.08",
                   "--seeds", "1",
                   "--out", str(out), "-var", "grains", "15", "-var", "min_consolidation",
                   "0.05", "-var", "max_consolidation", "0.1"])
    assert rc == 0
    text = (out / "answer.txt").read_text()
    # the answer first (the headline), then the same answer with the terms of its interval
    head, line = [l for l in text.splitlines() if l.startswith("time to 0.05 % removed: ")]
    assert re.match(r"time to 0\.05 % removed: ([0-9.e+-]+ s \+- |not reached \()", head), head
    assert re.match(r"time to 0\.05 % removed: ([0-9.e+-]+ s \+- |not reached in the "
                    r"simulated time: )", line), line
    assert text.index(head) < text.index("Each answer with the terms of its interval") < \
        text.index(line)
    assert "EXTRAPOLATION: removal 0.05 %" in text and "simulated at: sample" in text
    for name in ("curve.csv", "answers.csv", "removal_vs_time.png"):
        assert (out / name).is_file()


@pytest.mark.liggghts
@needs_build
def test_a_grain_of_a_deck_of_ones_own_predicts_with_that_deck(tmp_path, capsys):
    """predict GRAIN --deck PATH ran PATH's deck, then looked the preset up in the source
    tree's decks/grains and failed after the whole run; a grain made with grain new --deck
    PATH predicts with the same --deck, in a smaller run of one cup (--cups 1)."""
    import shutil
    from tadd_post import deck
    mine = tmp_path / "decks"
    shutil.copytree(deck.DECK.parent, mine, ignore=shutil.ignore_patterns("dehuller"))
    assert cli.main(["grain", "new", "hardgrain", "--tkw", "30", "--density", "1250",
                     "--seed-coat", "0.08", "--hardness", "1100", "--deck",
                     str(mine / "in.tadd")]) == 0
    assert not (deck.grains_dir() / "hardgrain.in").exists()
    told = capsys.readouterr().out
    assert f"tadd-post predict hardgrain --deck {mine / 'in.tadd'} --cups 3" in told
    assert f"tadd-post run --deck {mine / 'in.tadd'} cup1=hardgrain" in told
    # the source tree's deck has no such grain: refused before any run
    out = tmp_path / "p"
    assert cli.main(["predict", "hardgrain", "--out", str(out), "--dry-run"]) == 1
    assert "grain 'hardgrain': there is no preset grains/hardgrain.in" in capsys.readouterr().err
    rc = cli.main(["predict", "hardgrain", "--deck", str(mine / "in.tadd"), "--cups", "1",
                   "--target", "0.05", "--time", "0.08", "--seeds", "1", "--out", str(out),
                   "--full-dem",
                   "-var", "grains", "15", "-var", "min_consolidation", "0.05",
                   "-var", "max_consolidation", "0.1"])
    text = capsys.readouterr()
    assert rc == 0, text.err
    info = Run(out / "seed1").info
    assert info.cups[1] == "hardgrain" and all(info.cups[k] == "empty" for k in range(2, 7))
    answer = (out / "answer.txt").read_text()
    assert "hardgrain at 1500 rpm (1 seed(s) x 1 cups" in answer
    assert "cups 2-6 empty (--cups 1)" in text.out


@pytest.mark.liggghts
@needs_build
def test_dry_run_estimates_the_wall_time_from_the_kernels_and_steps(tmp_path, capsys):
    from tadd_post.commands import predict as command
    out = tmp_path / "p"
    text, runs = _dry_run(out, capsys, "sorghum", "--cups", "2", "--seeds", "3", "--time", "40",
                          "--speedup", "4", "--full-dem")
    assert len(runs) == 3 and all("-var cup2 sorghum" in l and "-var cup3 empty" in l
                                  and "-var cup6 empty" in l for l in runs)
    assert "would then answer from 6 samples" in text
    # 63 kernels a cup (Table 2), 2 cups; 40 s of the experiment at x4: 10 s at dt 3.125e-5
    steps = 10.0 / 3.125e-5
    wall = 3 * command.wall_estimate(126, steps)
    line = next(l for l in text.splitlines() if l.startswith("estimated wall time: "))
    assert line.startswith(f"estimated wall time: about {frontend._fmt_wall(wall)} (3 run(s) "
                           f"of 126 kernels, 2 cups x 63: the set-up stages, then {steps:.4g} "
                           "steps of dehulling"), line
    assert "two timed runs of 378 and 3528 kernels" in line
    # the estimate gives back the two timed runs (set-up + dehulling loop) ...
    for kernels, dehull_steps, loop_s, setup_s in command.WALL_MEASURED:
        assert command.wall_estimate(kernels, dehull_steps) == pytest.approx(loop_s + setup_s)
    # ... grows with the kernels and the steps, and np 2 is 1.9x as fast
    assert command.wall_estimate(126, 2 * steps) > command.wall_estimate(126, steps)
    assert command.wall_estimate(588, steps) > command.wall_estimate(378, steps)
    assert command.wall_estimate(378, steps, 2) == pytest.approx(
        command.wall_estimate(378, steps) / 1.9)
    with pytest.raises(SystemExit):
        cli.main(["predict", "sorghum", "--cups", "0", "--dry-run"])
    assert cli.main(["predict", "sorghum", "--cups", "7", "--out", str(out), "--dry-run"]) == 1
    assert "--cups 7: the mill has 6 cups" in capsys.readouterr().err


class _BrokenRun:
    """A run's breakage table only: two cups, broken % and fines % at two outputs."""

    def __init__(self, last_broken, last_fines):
        import pandas as pd
        rows = [(100, 1, 0.0, 0.0), (100, 2, 0.0, 0.0)]
        rows += [(200, k, b, f) for k, b, f in zip((1, 2), last_broken, last_fines)]
        self._df = pd.DataFrame(rows, columns=["step", "cup", "broken_pct", "fines_pct"])

    def breakage(self):
        return self._df


def test_breakage_is_told_for_the_simulated_window_only():
    from tadd_post.commands import predict as command
    runs = [_BrokenRun([1.0, 3.0], [0.1, 0.3]), _BrokenRun([2.0, 6.0], [0.2, 0.2])]
    q = predict.Question(grain="sorghum", rpm=1500, target_pct=8.5, time_s=300, speedup=4,
                         extra={"breakage": "1"})
    (line,) = command.breakage_lines(runs, q)
    # the last output of every cup of every run: (1 + 3 + 2 + 6) / 4 broken, (0.8) / 4 fines
    assert line.startswith("breakage in the simulated window only: broken kernels 3 %, fines "
                           "0.2 % of the sample after 75 s simulated (mean over 4 cups)")
    assert "not accelerated by wear_speedup 4: the kernels bore the loads of 75 s, not of the " \
           "experiment's 300 s" in line and "--speedup 1" in line
    q1 = predict.Question(grain="sorghum", rpm=1500, target_pct=8.5, time_s=60, speedup=1,
                          extra={"breakage": "1"})
    assert command.breakage_lines(runs, q1)[0].startswith(
        "breakage at the end (60 s simulated, not accelerated): broken kernels 3 %")
    assert command.breakage_lines(runs, predict.Question("sorghum", 1500, 8.5)) == []


def test_the_modulus_used_is_the_fitted_one_and_flagged(tmp_path):
    """After calibrate --ahi the preset holds grain_G_fitted: predict flags that modulus, not
    the lab's starting grain_G, and refuses one more than a factor 4 beyond the checked."""
    grains = tmp_path / "grains"
    grains.mkdir()
    deck_path = tmp_path / "in.tadd"
    deck_path.write_text((REPO / "decks" / "in.tadd").read_text())
    text = (REPO / "decks" / "grains" / "sorghum.in").read_text()
    fitted = text.replace("variable grain_G_fitted      equal 0 ",
                          "variable grain_G_fitted      equal 1.426e9 ")
    assert fitted != text
    (grains / "labsorg.in").write_text(fitted.replace("string sorghum", "string labsorg"))
    q = predict.Question("labsorg", 1500.0, 8.5)
    assert predict.hardness_pa(q, deck_path) == pytest.approx(1.426e9)
    cov = validation.covered(experiments.load(PAPER_DATA))
    fl = predict.question_flags(q, cov, predict.hardness_pa(q, deck_path),
                                predict.kernels_per_cup(q, deck_path))
    g = next(f for f in fl if f.quantity.startswith("modulus"))
    assert g.quantity == "modulus of rigidity used 1426 MPa"
    assert g.doublings == pytest.approx(math.log2(1.426e9 / cov.shear_modulus_pa[1]))
    with pytest.raises(predict.PredictError, match="modulus of rigidity used 5000 MPa"):
        predict.question_flags(q, cov, 5.0e9, 63)
    # the kernels a cup: -var grains, else the preset's count
    q588 = predict.Question("labsorg", 1500.0, 8.5, extra={"grains": "588"})
    k = next(f for f in predict.question_flags(q588, cov, 1e9, predict.kernels_per_cup(q588))
             if f.quantity.startswith("kernels"))
    assert k.doublings == pytest.approx(math.log2(588 / 120))


def test_the_lab_s_ahi_beside_the_model_s(tmp_path):
    a = predict.answer([_run(tmp_path)], "sorghum", 1.0, 4.0, {})
    line = predict.lab_ahi_line(a, 20.0, 2.0, fitted=False)
    half = a.interval.half_width
    terms = a.interval.sizes()
    k, _ = discrepancy.coverage_factor({**terms, "lab": 2.0}, {})
    want = k * math.sqrt(sum(v * v for v in terms.values()) + 4.0)
    assert f"+- {want:.3g} s" in line and want > half
    assert f"minus the lab's {a.t_s - 20.0:+.3g} s" in line
    assert ("inside" in line) == (abs(a.t_s - 20.0) <= want)
    assert "given back" in predict.lab_ahi_line(a, 20.0, 2.0, fitted=True)
