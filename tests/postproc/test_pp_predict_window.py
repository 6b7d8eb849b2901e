"""tadd-post predict from a short window and the kernel-state model (tadd_post.predict.
kernel_model): a synthetic window of constant-rate kernels carried to a target against the
time worked out here in closed form, the model's error term held to the committed validation
(the curved size term's rows of validation/kernel_state/size_form.csv, read here on its own),
% dehulled past the window only where the validation holds, and the window lengths and options
it refuses, named. No LIGGGHTS."""

import csv
import math

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

from pp_helpers import write_synthetic_grain_run
from pp_paths import REPO
from tadd_post import cli, launch, predict
from tadd_post.runs import Run

# six sorghum cups of 8 equal kernels, each cup's kernels asked for a demand growing at its own
# constant rate C[k] per s (fraction of the mass at wear_scale 1): a 10 s unaccelerated window,
# dumps every 0.1 s, made at wear_scale S, endosperm E, coat H
S, E, H, T = 5.0, 0.2, 0.08, 10.0
C = {1: 0.9e-4, 2: 1.0e-4, 3: 1.1e-4, 4: 0.95e-4, 5: 1.05e-4, 6: 1.0e-4}
TARGET = 5.0      # %: inside every cup's coat (8 %)
RESULTS = REPO / "validation" / "kernel_state" / "size_form.csv"
# equal kernels at equal rates: the estimator's autocorrelation is 0 / 0 (no spread to correlate)
pytestmark = pytest.mark.filterwarnings("ignore:invalid value encountered in divide")


def _window(tmp_path, name="seed1"):
    run = write_synthetic_grain_run(
        tmp_path / name, {k: "sorghum" for k in C}, lambda k, i, t: C[k] * np.asarray(t, float),
        {k: [2e-5] * 8 for k in C}, scale=S, hull={k: H for k in C}, endosperm=E, t_end=T,
        dump_dt=0.1)
    # a finished run (predict --reuse keeps it): its stages, the dehulling from step 1000
    (run / "stages.txt").write_text("generation 0\nconsolidation 200\nspinup 500\n"
                                    "dehulling 1000\nend 1001000\n")
    return Run(run)


def _cup_pct(c, t):
    """A cup of equal kernels at rate c, carried past the window: each kernel's load goes as
    the bed's mass (equal sizes: the window's size exponent is 0, the bed's 1), so in the coat
    d f / dt = s c (1 - f) / (1 - f_T), f_T = s c T: 1 - f = (1 - f_T) exp(-s c (t - T) /
    (1 - f_T)); the DEM's own (f = s c t) inside the window."""
    fT = S * c * T
    f = S * c * t if t <= T else 1.0 - (1.0 - fT) * math.exp(-S * c * (t - T) / (1.0 - fT))
    assert f < H
    return 100.0 * f


def _time_to(target):
    """The mean curve of the six cups reaches the target at this time (its root)."""
    return brentq(lambda t: np.mean([_cup_pct(c, t) for c in C.values()]) - target, 0.0, 150.0)


def test_a_synthetic_window_carried_to_the_target_against_the_closed_form(tmp_path):
    wm = predict.WindowModel([_window(tmp_path)], "sorghum", T, bootstrap=8)
    a = wm.answer(TARGET)
    want = _time_to(TARGET)
    assert 60.0 < want < 240.0                 # past the window: the model's answer
    assert a.reached and a.t_s == pytest.approx(want, rel=2e-3)
    # inside the window the curve is the DEM's own, through the hull rule
    assert wm.answer(0.3).t_s == pytest.approx(_time_to(0.3), rel=1e-3)
    assert wm.answer(0.3).u["kernel_state"] != wm.answer(0.3).u["kernel_state"]   # NaN: none
    # the model's error: the validation's largest |diff| at or below the answer's time (the
    # 60 s row only, sorghum, a 10 s window) over the curve's slope; the kernels per cup (8)
    # widen it as they widen the discrepancy, by the flags' factor
    err = _largest_diff("sorghum", 10.0, want)
    assert a.u["kernel_state"] == pytest.approx(err / a.slope, rel=1e-9)
    term = next(t for t in a.interval.terms if t.name == "kernel-state model's error")
    assert "validation/kernel_state/size_form.csv" in term.what
    # the sampling: the bootstrap of the window's cups and kernels, in the named term
    se = next(t for t in a.interval.terms if t.name == "standard error of the mean")
    assert "a bootstrap over its 6 cups" in se.what and se.size > 0
    assert "from a 10 s unaccelerated window of dehulling" in a.notes[-1]
    assert "the kernel-state model carried the window" in a.notes[-1]


def test_the_constant_rate_kernel_beside_the_shrinking_one(tmp_path):
    # no shrinking were the model's (every rate held): the time would be target / (s c);
    # the model's is longer, by the closed form's log
    wm = predict.WindowModel([_window(tmp_path)], "sorghum", T, bootstrap=0)
    straight = TARGET / 100.0 / (S * np.mean(list(C.values())))
    assert wm.answer(TARGET).t_s > straight * 1.02


def _largest_diff(grain, window, horizon):
    with open(RESULTS) as fh:
        rows = [r for r in csv.DictReader(fh) if r["grain"] == grain and r["against"] in ("full", "long")
                and r["size_form"] == "curved" and float(r["window_s"]) == window]
    first = min(float(r["t_s"]) for r in rows)
    return max(abs(float(r["diff_removed"])) for r in rows
               if float(r["t_s"]) <= max(horizon, first))


@pytest.mark.parametrize("grain, window, horizon", [
    ("sorghum", 10.0, 100.0), ("sorghum", 10.0, 240.0), ("millet", 5.0, 240.0),
    ("millet", 15.0, 500.0), ("sorghum", 15.0, 30.0)])
def test_the_model_s_error_is_the_committed_validation_s(grain, window, horizon):
    got, what = predict.model_error_pp(grain, horizon, window)
    assert got == pytest.approx(_largest_diff(grain, window, horizon), rel=1e-12)
    assert got < 0.02      # the README's verdict: 0.018 pp at most
    assert "validation/kernel_state/size_form.csv" in what


def test_a_grain_the_validation_did_not_check_takes_every_grain_s_error():
    got, what = predict.model_error_pp("variety", 240.0, 10.0)
    both = max(_largest_diff(g, 10.0, 240.0) for g in ("sorghum", "millet"))
    assert got == pytest.approx(both) and "variety not validated" in what


def test_dehulled_past_the_window_only_where_the_validation_holds(tmp_path):
    # the curved size term met the 2 pp target for both grains at every window
    assert predict.dehulled_holds("sorghum", 10.0) == (True, "")
    assert predict.dehulled_holds("millet", 10.0) == (True, "")
    holds, why = predict.dehulled_holds("variety", 10.0)
    assert not holds and why == ("not answered beyond the window: the kernel-state model's % "
                                 "dehulled was checked against the DEM for millet and sorghum "
                                 "only (met for millet and sorghum), not variety "
                                 "(validation/kernel_state/README.md)")
    # a grain whose validation missed is told by how much, from the table's own rows: the
    # power law's millet rows relabelled as the model's form
    d = pd.read_csv(RESULTS)
    power = d[d["size_form"] == "power"].assign(size_form="curved")
    path = tmp_path / "size_form.csv"
    power.to_csv(path, index=False)
    miss = power[(power["grain"] == "millet") & (power["window_s"] == 10.0)]
    holds, why = predict.dehulled_holds("millet", 10.0, path)
    assert not holds and why == ("not answered beyond the window: the kernel-state model "
                                 f"misses millet's % dehulled by "
                                 f"~{miss['diff_dehulled'].abs().max():.0f} pp "
                                 "(validation/kernel_state/README.md)")


def test_a_window_shorter_than_asked_or_accelerated_is_refused(tmp_path):
    with pytest.raises(predict.PredictError, match=r"--window 15: the runs hold 10 s of "
                                                   r"dehulling"):
        predict.WindowModel([_window(tmp_path)], "sorghum", 15.0)
    x4 = Run(write_synthetic_grain_run(
        tmp_path / "x4", {1: "sorghum"}, lambda k, i, t: 1e-4 * np.asarray(t, float),
        {1: [2e-5] * 8}, scale=S, hull={1: H}, endosperm=E, t_end=40.0, dump_dt=0.4,
        speedup=4.0))
    with pytest.raises(predict.PredictError, match=r"wear_speedup 4: the kernel-state model is "
                                                   r"fitted on an unaccelerated window"):
        predict.WindowModel([x4], "sorghum", 10.0)


@pytest.mark.parametrize("window", [4.9, 15.5, 0.5])
def test_window_lengths_outside_the_validated_refused(window):
    with pytest.raises(predict.PredictError, match=rf"--window {window:g}: the kernel-state "
                                                   r"model was validated from windows of 5 to "
                                                   r"15 s"):
        predict.check_window(window)
    assert predict.check_window(5.0) == 5.0 and predict.check_window(15.0) == 15.0


@pytest.mark.parametrize("args, named", [
    (["--window", "20"], "--window 20: the kernel-state model was validated from windows of 5 "
                         "to 15 s"),
    (["--window", "10", "--full-dem"], "--window 10: not with --full-dem"),
    (["--speedup", "4"], "--speedup 4: the kernel-state model runs an unaccelerated window"),
    (["--time", "240"], "--time 240: the kernel-state model runs an unaccelerated window"),
    (["--window", "10", "--rpm", "1000"], "--window 10: disk speed 1000 rpm: the kernel-state "
                                          "model was validated at 1500 rpm only"),
    (["--window", "10", "-var", "breakage", "1"], "--window 10: breakage on: the kernel-state "
                                                  "model has no breakage"),
])
def test_the_model_s_options_refused_named(args, named, capsys, tmp_path):
    assert cli.main(["predict", "sorghum", *args, "--runs-dir", str(tmp_path), "--dry-run"]) == 1
    assert named in capsys.readouterr().err


needs_build = pytest.mark.skipif(not launch.LAUNCHER.is_file(), reason="needs make build")


@pytest.mark.liggghts      # the dry run checks the deck with the launcher (check_only)
@needs_build
def test_outside_the_validated_the_full_dem_answers(capsys, tmp_path):
    assert cli.main(["predict", "sorghum", "--rpm", "1000", "--out", str(tmp_path / "p"),
                     "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert "the full DEM answers, not the kernel-state model: disk speed 1000 rpm" in text
    assert "-var retention 75 -var wear_speedup 4" in text


@pytest.mark.liggghts
@needs_build
def test_the_window_run_s_options(tmp_path, capsys):
    assert cli.main(["predict", "sorghum", "--window", "5", "--out", str(tmp_path / "p"),
                     "--dry-run"]) == 0
    text = capsys.readouterr().out
    run = [l for l in text.splitlines() if "liggghts-abrasion" in l]
    assert len(run) == 1 and "-var retention 5 -var wear_speedup 1" in run[0]
    assert "-var dump_every 0.1" in run[0] and "-var output_every 0.5" in run[0]
    assert "a window of 5 s of dehulling unaccelerated" in text


def test_predict_answers_from_a_window_through_the_command(tmp_path, capsys):
    out = tmp_path / "p"
    _window(out)
    assert cli.main(["predict", "sorghum", "--target", str(TARGET), "--reuse", "--out",
                     str(out)]) == 0
    text = (out / "answer.txt").read_text()
    assert "answered by: from a 10 s unaccelerated window of dehulling (1 seed(s), 6 cups, " \
           "48 kernels" in text
    line = next(l for l in text.splitlines() if l.startswith(f"time to {TARGET:g} % removed"))
    assert float(line.split(": ")[1].split(" s")[0]) == pytest.approx(_time_to(TARGET),
                                                                       rel=2e-3)
    assert "kernel-state model's error: " in text
    # sorghum's % dehulled is the model's past the window (here no kernel through its coat)
    assert f"kernels dehulled at " in text and "validated within 2 pp for sorghum" in text
    assert "FLAG: kernels per cup 8 kernels" in text
    for name in ("curve.csv", "answers.csv", "removal_vs_time.png"):
        assert (out / name).is_file()
