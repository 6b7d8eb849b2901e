"""tadd-post predict GRAIN [--rpm RPM] [--target PCT]: how long must the TADD run to remove PCT %
of GRAIN at RPM, and how sure is that?

By default runs a --window s unaccelerated window of dehulling (5-15 s, default 10, grain dumps
every 0.1 s) and carries it to PCT % by the kernel-state model (docs/kernel_state.md), whose own
error (validation/kernel_state/size_form.csv) and bootstrap join the interval as named terms; % of
kernels dehulled past the window only where that validation holds (both grains from
10 and 15 s windows). A disk speed other
than the validated, breakage on or another -var than sample_mass, grains, shear_modulus go to the
whole DEM instead, as --full-dem does:

Runs decks/in.tadd with every cup of the mill filled with the grain, at the committed
calibration (decks/calibration.in), for --seeds replicate seeds, each --time s of the experiment
simulated in --time/--speedup s (wear_speedup: the acceleration study of bench/RESULTS.md says
how far it holds and its error). Answers with the time at which the mean curve of every cup of
every seed reaches PCT %, with its 95 % interval and each term named: the fitted parameters
(jointly, from the experiment's rounding and the calibration's cups), the model's discrepancy on
what the calibration did not see, the acceleration, the standard error of the mean, the lab's
AHI where the modulus was fitted to it; one sample's interval apart (the model's spread cup to
cup). The AHI (time to 1 %) with the lab's beside it and the simulated TADD's settings; the curve
as OUT/curve.csv and OUT/removal_vs_time.png. FLAG lines say where the question leaves what make
validate checked (modulus used, kernels a cup, disk speed, removal past the coat, breakage,
time) and by which rule each widens the interval; predict refuses a disk speed or modulus more
than a factor 4 beyond. A target the run does not reach is "not reached", with the time and the
wall time of a run that reaches it.
--cups N fills only cups 1..N (a smaller run); --dry-run estimates the runs' wall time. With
-var breakage 1 the broken kernels and fines are those of the simulated window only: kernel
breakage is not accelerated by --speedup."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from .. import analysis, answers, deck, experiments, frontend, headline, predict, validation
from ..errors import TaddPostError
from ..paths import CALIBRATION
from ..runs import Run, read_stages
from ._common import add_experiments_option, command_main, target_removal


def _number(kind: str, low: float, high: float = math.inf, low_open: bool = True):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        ok = (v > low if low_open else v >= low) and v <= high and math.isfinite(v)
        if not ok:
            raise argparse.ArgumentTypeError(f"{kind}, got {text}")
        return v
    return parse


def _seeds(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if not 1 <= n <= 20:
        raise argparse.ArgumentTypeError(f"1 to 20 replicate seeds (the deck's seeds), got {n}")
    return n


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tadd-post predict", description=__doc__)
    p.add_argument("grain", metavar="GRAIN", help="a grain preset (decks/grains/GRAIN.in)")
    p.add_argument("--rpm", type=_number("a disk speed > 0 rpm", 0.0), default=None,
                   help="disk speed, rpm (default: the deck's, the paper's 1500)")
    p.add_argument("--target", type=target_removal, default=answers.DEFAULT_TARGET_PCT,
                   metavar="PCT", help="the %% removed to reach (default "
                   f"{answers.DEFAULT_TARGET_PCT:g}: the experiment's weighed sorghum at 240 s)")
    lo_w, hi_w = predict.WINDOW_RANGE_S
    p.add_argument("--window", type=_number("a window > 0 s", 0.0), metavar="S",
                   default=None,
                   help=f"the kernel-state model's window: S s of unaccelerated dehulling, "
                        f"{lo_w:g} to {hi_w:g} (what its validation checked; default "
                        f"{predict.DEFAULT_WINDOW_S:g}), carried to the target by the model")
    p.add_argument("--full-dem", action="store_true",
                   help="simulate the whole --time by the DEM (accelerated by --speedup) "
                        "instead of a window and the kernel-state model; what predict does "
                        "where the model was not validated (disk speed, breakage, other -var)")
    p.add_argument("--time", type=_number("an experiment time > 0 s", 0.0), metavar="S",
                   default=None,
                   help=f"with --full-dem: seconds of the experiment to simulate (default "
                        f"{predict.DEFAULT_TIME_S:g}: make validate's longest series, 240 s, "
                        "and a quarter more)")
    p.add_argument("--seeds", type=_seeds, default=None, metavar="N",
                   help=f"replicate seeds 1..N, each filling every cup (default "
                        f"{predict.DEFAULT_SEEDS} with --full-dem, {MODEL_SEEDS} for the "
                        "window: its bootstrap term says what one seed's cups leave)")
    lo, hi = predict.ACCELERATION_STUDY[0][0], predict.ACCELERATION_STUDY[-1][0]
    p.add_argument("--speedup", type=_number(f"a wear_speedup from {lo:g} to {hi:g} (the "
                                             "acceleration study's range)", lo, hi,
                                             low_open=False),
                   default=None, metavar="S",
                   help=f"with --full-dem: wear acceleration, {lo:g} to {hi:g} (default "
                        f"{predict.DEFAULT_SPEEDUP:g}, make validate's; its error enters the "
                        "answer)")
    p.add_argument("-var", "--var", nargs=2, action="append", default=[],
                   metavar=("NAME", "VALUE"), dest="pairs",
                   help="another option of decks/in.tadd, e.g. -var shear_modulus 1.2e9 "
                        "(repeatable)")
    p.add_argument("--cups", type=_cups, default=None, metavar="N",
                   help="fill cups 1..N with the grain and leave the others empty: a smaller "
                        "run (fewer samples: N per seed); default every cup of the mill")
    p.add_argument("--lab-ahi", metavar="SECONDS[+-SD]", default=None,
                   help="the lab's measured AHI and its standard uncertainty, e.g. 30+-2 "
                        "(default: the AHI grain new noted in the preset, no uncertainty); "
                        "printed beside the model's, and where the modulus was fitted to it "
                        "(calibrate --ahi) its uncertainty enters every time")
    p.add_argument("--np", type=int, default=1, metavar="N", help="MPI processes per run "
                   "(default 1)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--out", type=Path, metavar="DIR",
                       help="output folder: a run per seed (seedK/), curve.csv, "
                            "removal_vs_time.png, answer.txt (default: a fresh "
                            "runs/predict-GRAIN-DATE-TIME)")
    where.add_argument("--name", default=None, help="name of the fresh output folder "
                       "(default predict-GRAIN)")
    p.add_argument("--runs-dir", type=Path, default=Path("runs"), metavar="DIR",
                   help="folder of the fresh output folders (default runs)")
    p.add_argument("--reuse", action="store_true",
                   help="keep the finished runs of --out DIR and answer from them")
    p.add_argument("--mpirun", metavar="CMD", help="launcher prefix instead of mpirun")
    p.add_argument("--deck", type=Path, default=deck.DECK, metavar="PATH",
                   help="the deck (default decks/in.tadd of the source tree)")
    add_experiments_option(p)
    p.add_argument("--dry-run", action="store_true",
                   help="check everything, say what would run and be answered, run nothing")
    return p


def _cups(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"at least 1 cup, got {n}")
    return n


#: the window's replicate seeds by default: one fills every cup (6 samples)
MODEL_SEEDS = 1


#: two runs timed, np 1: (kernels, dehulling steps, wall s of the dehulling loop, wall s of
#: the set-up stages before it: generation, consolidation, spin-up). Six cups of sorghum,
#: 0.5 s of dehulling, speed fast (dt 3.125e-5 s), measured on 2026-12-22 at commit 1432be6 on
#: a 2-core machine shared with other runs, by
#:   build/liggghts-abrasion -in decks/in.tadd -var grains N -var cup1 sorghum ... -var cup6
#:     sorghum -var retention 0.5 -var dump_every 0      (N = 63 and 588 a cup)
#: the dehulling loop's "Loop time" of log.liggghts, the set-up the rest of the run's wall time
WALL_MEASURED = ((378, 16000, 3.196, 4.65), (3528, 16000, 31.06, 112.9))
WALL_SOURCE = ("two timed runs of 378 and 3528 kernels at np 1, 2026-12-22, commit 1432be6, "
               "on a 2-core machine shared with other runs")
#: speed-up of np 2 on two cores (tadd-post run --help)
NP2_SPEEDUP = 1.9


def wall_estimate(kernels: int, steps: float, n_proc: int = 1) -> float:
    """Wall seconds of one run of ``kernels`` kernels with ``steps`` steps of dehulling: the
    set-up stages' wall time, linear in the kernels through :data:`WALL_MEASURED` (a larger
    sample is generated in more waves and settles longer), and the dehulling's cost per
    kernel-step, linear between the two runs and held beyond them; np 2 at
    :data:`NP2_SPEEDUP`."""
    (n1, s1, d1, u1), (n2, s2, d2, u2) = WALL_MEASURED
    setup = u1 * kernels / n1 if kernels < n1 else u1 + (u2 - u1) * (kernels - n1) / (n2 - n1)
    c1, c2 = d1 / (n1 * s1), d2 / (n2 * s2)
    cost = float(np.interp(kernels, [n1, n2], [c1, c2]))
    wall = setup + cost * kernels * steps
    return wall / (NP2_SPEEDUP * n_proc / 2.0) if n_proc > 1 else wall


def _finished(run_dir: Path) -> bool:
    try:
        read_stages(run_dir / "stages.txt")
        return True
    except TaddPostError:
        return False


#: what predict offers for an --out holding the runs of a previous prediction
REPLACE_HINT = "give another --out, or --reuse to answer from its finished runs"


def wall_line(q: "predict.Question", cups: int, per_cup: int, n_proc: int,
              deck_path: Path = deck.DECK) -> str:
    """The estimated wall time of the runs (:func:`wall_estimate`)."""
    plan = frontend.plan_of(deck.options(deck_path), q.extra, deck_path)
    steps = q.retention / plan["dt"]
    kernels = cups * per_cup
    wall = q.seeds * wall_estimate(kernels, steps, n_proc)
    return (f"estimated wall time: about {frontend._fmt_wall(wall)} ({q.seeds} run(s) of "
            f"{kernels} kernels, {cups} cups x {per_cup}: the set-up stages, then "
            f"{steps:.4g} steps of dehulling, {q.retention:.4g} s at dt {plan['dt']:g} s, np "
            f"{n_proc}; from {WALL_SOURCE}: a busier machine or a bed slow to settle takes "
            "longer; --cups N fills fewer cups)")


def breakage_lines(runs, q: "predict.Question") -> list:
    """With -var breakage 1: the broken kernels and fines at the end, for the simulated window
    only. fix kernel/breakage is not accelerated by wear_speedup: the kernels bore the loads
    of ``time / speedup`` s, not of the experiment's ``time`` s."""
    if str(q.extra.get("breakage", "0")).strip() not in ("1", "1.0"):
        return []
    frames = [r.breakage() for r in runs]
    last = [f[f["step"] == f["step"].max()] for f in frames]
    broken = float(np.mean([x for f in last for x in f["broken_pct"]]))
    fines = float(np.mean([x for f in last for x in f["fines_pct"]]))
    window = f"{q.retention:.4g} s simulated"
    if q.speedup == 1:
        return [f"breakage at the end ({window}, not accelerated): broken kernels {broken:.3g} %, "
                f"fines {fines:.3g} % of the sample (mean over {sum(len(f) for f in last)} cups)"]
    return [f"breakage in the simulated window only: broken kernels {broken:.3g} %, fines "
            f"{fines:.3g} % of the sample after {window} (mean over {sum(len(f) for f in last)} "
            f"cups). Breakage is not accelerated by wear_speedup {q.speedup:g}: the kernels bore "
            f"the loads of {q.retention:.4g} s, not of the experiment's {q.time_s:g} s, so this "
            f"is no breakage at {q.time_s:g} s; for that, --speedup 1"]


def _body(args: argparse.Namespace) -> int:
    if args.reuse and args.out is None:
        raise predict.PredictError("--reuse needs --out DIR, the folder of the runs to keep")
    predict.check_grain(args.grain, args.deck)
    deck.preset(args.grain, args.deck)      # read and checked before any run, in --deck's grains/
    extra = frontend.parse_assignments(args.pairs, [])
    predict.check_extra(extra)
    rpm = args.rpm if args.rpm is not None else float(deck.defaults(args.deck)["rpm"])
    model = _model_options(args)
    q = predict.Question(grain=args.grain, rpm=rpm, target_pct=args.target,
                         time_s=args.time if args.time is not None else predict.DEFAULT_TIME_S,
                         seeds=args.seeds or (MODEL_SEEDS if model else predict.DEFAULT_SEEDS),
                         speedup=args.speedup if args.speedup is not None
                         else predict.DEFAULT_SPEEDUP, extra=extra)
    acc = predict.acceleration_error(q.speedup)
    cov = validation.covered(experiments.load_any(args.experiments), args.deck)
    why_not = predict.model_refusal(q, cov, predict.breakage_on(q)) if model else None
    if why_not and args.window is not None:
        raise predict.PredictError(f"--window {args.window:g}: {why_not}; give --full-dem")
    window = None if (not model or why_not) else \
        predict.check_window(args.window if args.window is not None
                             else predict.DEFAULT_WINDOW_S)
    lab = predict.parse_lab_ahi(args.lab_ahi) if args.lab_ahi else \
        (predict.preset_lab_ahi(q.grain, args.deck), None)
    lab_rel, lab_why = predict.lab_ahi_rel_u(q.grain, lab[0], lab[1], args.deck)
    flags = predict.question_flags(q, cov, predict.hardness_pa(q, args.deck),
                                   predict.kernels_per_cup(q, args.deck))
    warnings = [w for w in predict.extrapolations(q, cov, predict.hardness_pa(q, args.deck))
                if w.startswith("removal")]
    out = args.out if args.out is not None else \
        frontend.fresh_out_dir(args.runs_dir, args.name or f"predict-{q.grain}")
    mill = predict.n_cups()
    if args.cups is not None and args.cups > mill:
        raise predict.PredictError(f"--cups {args.cups}: the mill has {mill} cups")
    cups = args.cups or mill
    print(f"predict: {q.grain} at {q.rpm:g} rpm, time to {q.target_pct:g} % removed")
    if cups < mill:
        print(f"  cups {cups + 1}-{mill} empty (--cups {cups})")
    if why_not:
        print(f"  the full DEM answers, not the kernel-state model: {why_not}")
    if window is None:
        print(f"  {q.seeds} seed(s) x {cups} cups of {q.grain}, {q.time_s:g} s of the "
              f"experiment as {q.retention:.4g} s simulated at wear_speedup {q.speedup:g} "
              f"(error {100 * acc:.2g} % of the removal, {predict.ACCELERATION_SOURCE}), the "
              f"calibration of {Path(CALIBRATION).name}, np {args.np}: {out}")
    else:
        print(f"  {q.seeds} seed(s) x {cups} cups of {q.grain}, a window of {window:g} s of "
              f"dehulling unaccelerated, grain dumps every {predict.WINDOW_DUMP_S:g} s, carried "
              f"to the target by the kernel-state model (docs/kernel_state.md), the calibration "
              f"of {Path(CALIBRATION).name}, np {args.np}: {out}")
    lo_k, hi_k = predict.validated_kernels(cov, args.deck)
    print(f"  validation covers {cov.rpm[0]:g} rpm, a modulus of rigidity of "
          f"{cov.shear_modulus_pa[0] / 1e6:g}-{cov.shear_modulus_pa[1] / 1e6:g} MPa, "
          f"{lo_k:g}-{hi_k:g} kernels a cup, breakage off, "
          f"{cov.pct_removed[0]:g}-{cov.pct_removed[1]:g} % removed, {cov.t_s[0]:g}-"
          f"{cov.t_s[1]:g} s ({cov.source})")
    print(f"  modulus of rigidity the runs will use: "
          f"{predict.hardness_pa(q, args.deck) / 1e6:g} MPa")
    for f in flags:
        print(f"  FLAG: {f.sentence()}")
    for w in warnings:
        print(f"  EXTRAPOLATION: {w}")
    if not flags and not warnings:
        print("  inside what validation covers: no flag")
    runs = []
    for seed in range(1, q.seeds + 1):
        run_dir = Path(out) / f"seed{seed}"
        if args.reuse and _finished(run_dir):
            print(f"seed {seed}: reusing {run_dir}")
        else:
            variables = predict.run_variables(q, seed, cups) if window is None else \
                predict.window_variables(q, seed, cups, window)
            variables.update({f"cup{k}": deck.EMPTY for k in range(cups + 1, mill + 1)})
            rc, _ = frontend.run(variables, out=run_dir, np=args.np,
                                 mpirun=args.mpirun, deck_path=args.deck, dry_run=args.dry_run,
                                 stream=sys.stdout, replace_hint=REPLACE_HINT)
            if rc != 0:
                raise predict.PredictError(f"the run of seed {seed} stopped (exit status {rc}): "
                                           f"{run_dir}")
        if not args.dry_run:
            runs.append(Run(run_dir))
    if args.dry_run:
        print(f"would then answer from {q.seeds * cups} samples: the time to {q.target_pct:g} % "
              f"and to {answers.AHI_PCT:g} % (the AHI), and write {Path(out) / 'answer.txt'}, "
              "curve.csv, answers.csv, removal_vs_time.png")
        asked = q if window is None else predict.Question(
            q.grain, q.rpm, q.target_pct, window, q.seeds, 1.0, dict(q.extra))
        print(wall_line(asked, cups, predict.kernels_per_cup(q, args.deck), args.np,
                        args.deck))
        return 0
    if window is not None:
        return _answer_window(args, q, runs, cups, cov, window, out, lab, lab_rel, warnings)
    from ..calibrate.own import run_modulus
    from ..uncertainty.coverage import committed_discrepancy
    cal, disc = committed_discrepancy(calibration=CALIBRATION)
    settings = predict.sample_settings(runs, q.grain, args.deck)
    modulus = run_modulus(runs[0], q.grain)
    hull = runs[0].info.coat_pct().get(q.grain)
    endosperm = predict.run_parameters(runs)["endosperm"]
    try:
        cost = predict.run_cost(runs[0])
    except TaddPostError:
        cost = None

    def ask(target, t_answer=None):
        fl = predict.question_flags(q, cov, modulus, settings["kernels_per_cup"], t_answer)
        return predict.answer(runs, q.grain, target, q.speedup, cal, disc=disc, flags=fl,
                              hull_pct=hull, lab_ahi_rel_u=lab_rel,
                              deck_path=args.deck)
    first = ask(q.target_pct)
    if first.reached:
        first = ask(q.target_pct, first.t_s)
    found = [(f"time to {q.target_pct:g} %", first)]
    ahi = ask(answers.AHI_PCT)
    found.append(("AHI", ahi))
    lines = [f"{q.grain} at {q.rpm:g} rpm ({q.seeds} seed(s) x {cups} cups; {Path(out)})"]
    # the answer first: what was asked, each value with its interval and its flags
    lab_line = predict.lab_ahi_line(ahi, lab[0], lab[1], lab_rel is not None).strip() \
        if lab[0] is not None else ""
    head = headline.headline_of(runs, q.grain, first, ahi,
                                experiments.load_any(args.experiments), cov, cal, disc,
                                lab=lab_line)
    lines += headline.text_lines(head, q.target_pct)
    lines += [f"EXTRAPOLATION: {w}" for w in warnings]
    lines += ["", "Each answer with the terms of its interval:"]
    lines += predict.answer_lines(q, first, hull, endosperm, cost)
    ahi_lines = predict.answer_lines(q, ahi, hull, endosperm, cost)
    ahi_lines[0] = ahi_lines[0].replace(f"time to {answers.AHI_PCT:g} % removed",
                                        f"AHI (time to {answers.AHI_PCT:g} %) of the model")
    lines += ahi_lines
    if lab_line:
        lines.append(f"  {lab_line}")
    lines.append(f"  modulus of rigidity used: {modulus / 1e6:g} MPa (the runs')")
    lines += predict.settings_line(settings, predict.lab_ahi(q.grain, args.deck))
    lines += breakage_lines(runs, q)
    removal = predict.grain_removal_of(runs, q.grain)
    curve = analysis.replicate_stats(removal).rename(columns={"n_cups": "n_samples"})
    curve.to_csv(Path(out) / "curve.csv", index=False)
    predict.answer_table(q, found).to_csv(Path(out) / "answers.csv", index=False)
    png = predict.plot_curve(removal, q, found, Path(out) / "removal_vs_time.png")
    (Path(out) / "answer.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {Path(out) / 'answer.txt'}, curve.csv, answers.csv, {png.name}")
    return 0




def _model_options(args: argparse.Namespace) -> bool:
    """True for the window and the kernel-state model; --time and --speedup belong to the
    full DEM."""
    if args.full_dem:
        if args.window is not None:
            raise predict.PredictError(f"--window {args.window:g}: not with --full-dem, which "
                                       "simulates the whole --time")
        return False
    for opt, v in (("--time", args.time), ("--speedup", args.speedup)):
        if v is not None:
            raise predict.PredictError(
                f"{opt} {v:g}: the kernel-state model runs an unaccelerated window of --window "
                f"s and carries it to the target; {opt} sets the run of --full-dem")
    return True


def _answer_window(args, q, runs, cups, cov, window, out, lab, lab_rel, warnings) -> int:
    """The answers from the window runs and the kernel-state model (predict.kernel_model)."""
    from ..calibrate.own import run_modulus
    from ..uncertainty.coverage import committed_discrepancy
    cal, disc = committed_discrepancy(calibration=CALIBRATION)
    settings = predict.sample_settings(runs, q.grain, args.deck)
    modulus = run_modulus(runs[0], q.grain)
    wm = predict.WindowModel(runs, q.grain, window)

    def ask(target, t_answer=None):
        fl = predict.question_flags(q, cov, modulus, settings["kernels_per_cup"], t_answer)
        return wm.answer(target, cal, disc, fl, lab_rel)
    first = ask(q.target_pct)
    if first.reached:
        first = ask(q.target_pct, first.t_s)
    ahi = ask(answers.AHI_PCT)
    found = [(f"time to {q.target_pct:g} %", first), ("AHI", ahi)]
    lines = [f"{q.grain} at {q.rpm:g} rpm ({q.seeds} seed(s) x {cups} cups; {Path(out)})",
             f"answered by: {wm.source_line(first)}"]
    lines += [f"EXTRAPOLATION: {w}" for w in warnings]
    lines += ["", "Each answer with the terms of its interval:"]
    lines += predict.answer_lines(q, first, None, 1.0, None)
    lines.append(f"  {wm.dehulled_line(first)}")
    ahi_lines = predict.answer_lines(q, ahi, None, 1.0, None)
    ahi_lines[0] = ahi_lines[0].replace(f"time to {answers.AHI_PCT:g} % removed",
                                        f"AHI (time to {answers.AHI_PCT:g} %) of the model")
    lines += ahi_lines
    if lab[0] is not None:
        lines.append("  " + predict.lab_ahi_line(ahi, lab[0], lab[1], lab_rel is not None)
                     .strip())
    lines.append(f"  modulus of rigidity used: {modulus / 1e6:g} MPa (the runs')")
    lines += predict.settings_line(settings, predict.lab_ahi(q.grain, args.deck))
    removal = wm.removal()
    curve = analysis.replicate_stats(removal).rename(columns={"n_cups": "n_samples"})
    sampling = wm.sampling()[["t_s", "se_removed", "pct_dehulled", "se_dehulled"]]
    curve = curve.merge(sampling, on="t_s", how="left")
    curve.to_csv(Path(out) / "curve.csv", index=False)
    table = predict.answer_table(q, found).assign(source="kernel-state model", window_s=window)
    table.to_csv(Path(out) / "answers.csv", index=False)
    png = predict.plot_curve(removal, q, found, Path(out) / "removal_vs_time.png")
    (Path(out) / "answer.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {Path(out) / 'answer.txt'}, curve.csv, answers.csv, {png.name}")
    return 0


main = command_main(get_parser, _body)


if __name__ == "__main__":
    raise SystemExit(main())
