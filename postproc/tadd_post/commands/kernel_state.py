"""tadd-post kernel-state RUN_DIR... --to T: the kernel-state model (docs/kernel_state.md) fitted
on the runs' grain dumps (a short unaccelerated window, dumps every 0.1 s, the first --window s
of dehulling) and carried by Monte Carlo to T s: per grain the % removed and % dehulled
against time, with their bootstrap standard errors (over the cups and their kernels), and the
fitted rate model. validation/kernel_state/README.md says where it holds; tadd-post predict
answers from it past a short window there (docs/analysis.md)."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ..errors import TaddPostError
from ..runs import Run
from ._common import command_main, print_table


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tadd-post kernel-state", description=__doc__)
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR",
                   help="window runs of decks/in.tadd (same deck and grains; -var dump_every 0.1)")
    p.add_argument("--to", type=_positive, required=True, metavar="T",
                   help="the last retention time (s) of the answer")
    p.add_argument("--window", type=_positive, default=None, metavar="S",
                   help="use the first S s of dehulling of the runs (default: all of it)")
    p.add_argument("--every", type=_positive, default=10.0, metavar="S",
                   help="interval of the answer's times (s, default 10)")
    p.add_argument("--bootstrap", type=int, default=40, metavar="B",
                   help="bootstrap replicates of the standard errors (default 40; 0: none)")
    p.add_argument("--clones", type=int, default=16, metavar="N",
                   help="Monte Carlo clones of each kernel (default 16)")
    p.add_argument("--seed", type=int, default=1, help="the Monte Carlo's seed (default 1)")
    from ..kernel_state.estimate import SIZE_FORMS
    p.add_argument("--size-form", choices=SIZE_FORMS, default="curved",
                   help="how a kernel's persistent rate goes with its initial radius: curved (a "
                        "parabola in log-log, the default: validation/kernel_state/README.md) "
                        "or power (R0^(beta - 3))")
    p.add_argument("--parameters", action="store_true",
                   help="print the fitted rate model of each grain instead of the curve")
    p.add_argument("--hull-left", metavar="PATH",
                   help="also write each kernel clone's hull left at --to (run cup id "
                        "hull_left_pct grain) as CSV")
    p.add_argument("--csv", metavar="PATH", help="write the table as CSV instead of printing it")
    return p


def _body(args: argparse.Namespace) -> int:
    from .. import kernel_state as ks
    if args.bootstrap < 0:
        raise TaddPostError(f"--bootstrap {args.bootstrap}: must be >= 0")
    runs = [Run(d) for d in args.run_dirs]
    win = ks.window_demand(runs, t_max=args.window)
    info = runs[0].info
    from ..predict import run_parameters
    params = run_parameters(runs)
    tables, hulls = [], []
    for grain in info.grain_types:
        st = ks.estimate(win, grain, size_form=args.size_form)
        if args.parameters:
            tables.append(st.summary())
            continue
        if args.to <= st.window_s:
            raise TaddPostError(f"--to {args.to:g}: not past the window's end, {st.window_s:g} s")
        hull = float(info.extra.get(f"hull_cup{info.cups_of(grain)[0]}", "nan"))
        if not 0 < hull < 1:
            raise TaddPostError(f"{runs[0].run_dir}: run_info.txt gives no hull fraction of "
                                f"{grain}'s cups (hull_cup{info.cups_of(grain)[0]})")
        grid = [float(t) for t in np.arange(args.every, args.to, args.every)
                if t > st.window_s + 1e-9]
        times = [st.window_s] + grid + [args.to]
        res = ks.simulate(st, times, params, hull, clones=args.clones, seed=args.seed,
                          bootstrap=args.bootstrap)
        tables.append(res["mean"].assign(grain=grain, window_s=st.window_s))
        hulls.append(res["hull_left"].assign(grain=grain))
    if args.hull_left and hulls:
        pd.concat(hulls, ignore_index=True).to_csv(args.hull_left, index=False)
        print(f"wrote {args.hull_left}")
    print_table(pd.concat(tables, ignore_index=True), args.csv)
    return 0


main = command_main(get_parser, _body)
