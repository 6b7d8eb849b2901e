"""Flow study of the TADD deck: what sets the number of grains on the disk and the bed's motion.

Runs decks/in.tadd on a reduced mill (one sorghum cup, cup 1, and one millet cup, cup 4),
one factor at a time against the baseline, three replicate seeds per level, then the chosen
settings at 1000, 1500 and 2000 rpm; reads each run's disk_cup<k>.txt and removal.txt, and
writes results.csv (one row per run and cup), summary.csv (mean and spread over the seeds),
the PNG plots and the tables block of README.md.

    build/venv/bin/python validation/flow/flow_study.py            # run what is missing, report
    build/venv/bin/python validation/flow/flow_study.py --report   # report from finished runs
    build/venv/bin/python validation/flow/flow_study.py --only rolling_mu,baseline

Runs go to runs/flow/<case>/seed<N> (never committed), two np 1 processes at a time; a
finished run (its stages.txt ends with "end") is not run again. About 25 s of wall time per
run on this project's 2-core machine; the whole study (about 90 runs) about 20 minutes.

The cases and their running are in flow_cases.py, the reading of a run in flow_measure.py,
the plots and the README's tables in flow_plots.py; this script writes the report.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))     # the study's modules beside it
from flow_cases import HERE, LAUNCHER, ROOT, Case, StudyError, cases, finished, run_all, run_dir  # noqa: E402
from flow_measure import hovering, measure_run, summarise  # noqa: E402
from flow_plots import (paper_markdown, paper_table, plot_factors, plot_rpm,  # noqa: E402
                        plot_side_view, plot_steady, tables_markdown, write_tables)


def report(selected: List[Case], runs: Path) -> pd.DataFrame:
    rows, missing = [], []
    for c in selected:
        for s in c.seeds:
            if finished(run_dir(c, s, runs)):
                rows += measure_run(c, s, runs)
            else:
                missing.append(f"{c.name}/seed{s}")
    if missing:
        print(f"not run yet ({len(missing)}): {' '.join(missing)}", file=sys.stderr)
    if not rows:
        raise StudyError(f"no finished runs under {runs}")
    results = pd.DataFrame(rows)
    results.to_csv(HERE / "results.csv", index=False, float_format="%.6g")
    summary = summarise(results)
    summary.to_csv(HERE / "summary.csv", index=False, float_format="%.6g")
    paper = paper_table(summary)
    paper.to_csv(HERE / "against_paper.csv", index=False, float_format="%.4g")
    write_tables(HERE / "README.md", paper_markdown(paper) + "\n" + tables_markdown(summary))
    plot_factors(summary, HERE / "counts.png",
                 ["overlap", "within_0.1mm", "touched_10ms"], "Grains on the disk per cup, 1500 rpm")
    plot_factors(summary, HERE / "motion.png", ["speed", "spin", "top", "rate"],
                 "Bed motion and removal, 1500 rpm")
    done = set(summary["factor"])
    chosen_1500 = next(c for c in selected if c.factor == "chosen" and c.level == "1500")
    steady = next(c for c in selected if c.factor == "steady")
    if "steady" in done:
        plot_steady(runs, HERE / "steady.png")
    hover_cases = [c for c in selected if c.factor == "steady" or (c.factor == "chosen" and c.level == "1500")]
    hover = [hovering(c, runs) for c in hover_cases if finished(run_dir(c, c.seeds[0], runs))]
    if hover:
        pd.concat(hover).to_csv(HERE / "hovering.csv", index=False, float_format="%.4g")
    if {"chosen", "deck_rpm"} <= done:
        plot_rpm(summary, HERE / "rpm.png")
    for c, png in ((chosen_1500, "side_view.png"), (steady, "side_view_before.png")):
        if finished(run_dir(c, 1, runs)):
            plot_side_view(c, runs, HERE / png)
    return summary


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=Path, default=ROOT / "runs" / "flow",
                   help="folder of the study's runs [runs/flow]")
    p.add_argument("--only", default="", help="comma-separated factors to run (default: all)")
    p.add_argument("--jobs", type=int, default=2, help="LIGGGHTS processes at once (np 1 each) [2]")
    p.add_argument("--report", action="store_true", help="only report on finished runs")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    every = cases()
    known = list(dict.fromkeys(c.factor for c in every))
    only = [f for f in args.only.split(",") if f]
    unknown = [f for f in only if f not in known]
    if unknown:
        raise SystemExit(f"flow_study.py: --only: unknown factor(s) {unknown}; known: {known}")
    if args.jobs < 1:
        raise SystemExit(f"flow_study.py: --jobs must be >= 1, got {args.jobs}")
    if not LAUNCHER.exists():
        raise SystemExit(f"flow_study.py: {LAUNCHER} missing: run make first")
    selected = [c for c in every if not only or c.factor in only]
    if not args.report:
        run_all(selected, args.runs, args.jobs)
    report(every, args.runs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
