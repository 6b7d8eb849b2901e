"""The subcommands of ``tadd-post``: one module each, with ``get_parser()`` and ``main(argv)``."""

#: subcommand -> one-line summary (shown by ``tadd-post --help``)
SUBCOMMANDS = {
    "run": "run decks/in.tadd: check the options, fresh folder, progress bar, then the report",
    "report": "write RUN_DIR/report.md: tables, t-tests and plots",
    "calibrate": "fit the abrasive scale (and endosperm) to experiment series, write decks/calibration.in",
    "validate-report": "the validation table of make validate: every observable, fitted or predicted",
    "removal": "% material removed per grain and per cup at chosen times",
    "grains": "spread of % removed and hull left between the grains: percentiles, every grain",
    "fit": "eq 20 (Y = a t + b) over a time window, or in Table 3 layout",
    "compare": "simulated vs experiment at each experiment time, with t-tests",
    "plot": "the PNG plots alone",
    "experiments": "validate and print experiment data (the paper's or your own CSV)",
    "log": "thermo output of every run of a LIGGGHTS log as one table",
    "sweep": "parameter sweeps (figures 4-6): run a sweep file, resume it, report rates and fits",
    "grain": "a grain of your own from a lab's values: grain new NAME writes decks/grains/NAME.in",
    "predict": "grain X at disk speed Y: how long to remove Z %, with its uncertainty and the curve",
    "kernel-state": "each kernel's demand from a short window, carried by Monte Carlo to any time",
}


def module_name(command: str) -> str:
    """The module of a subcommand: ``tadd_post.commands.<name>``, dashes as underscores."""
    return f"tadd_post.commands.{command.replace('-', '_')}"
