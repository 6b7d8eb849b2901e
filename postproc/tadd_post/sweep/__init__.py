"""Parameter sweeps of ``decks/in.tadd``: the paper's numerical experiments (its figures 4-6,
eqs 21-26) made routine.

A sweep is one small TOML file (YAML too, when PyYAML is installed)::

    deck = "../decks/in.tadd"        # paths are relative to the sweep file
    grains = ["sorghum", "millet"]   # or grain = "sorghum"
    cups = 6                         # cups 1..6 hold the grain (replicate cups); or [1, 2, 3]
    replicates = 1                   # seeds 1..N of the deck (or seeds = [3, 7])
    retention = 2.0                  # s of dehulling per run
    np = 1                           # MPI ranks per run

    [vary]                           # each parameter varied alone, the others at their defaults
    shear_modulus_mpa = [500, 1250, 2000]
    rpm = [500, 1000, 1500, 2000]
    disk_friction = { from = 0.4, to = 0.9, count = 3 }

    [fixed]                          # any other option of the deck, the same in every run
    output_every = 0.25
    dump_every = 0

A *case* is one grain and one value of one parameter; a *replicate* is one seed of that case.
Each replicate runs in its own folder ``DIR/case_<name>/rep_<seed>/`` (the deck's ``out``);
``done.json`` is written there only after LIGGGHTS exited 0 and removal.txt reaches the
retention time, so a resumed sweep skips exactly the finished replicates and wipes the others
before running them again. A case whose options are exactly those of an earlier case (e.g.
1500 rpm in the speed series and the grain's Table 1 friction in the friction series) is not
run again: it uses that case's folder (``same_as``). Every run uses the sweep's own copy of
the deck folder, ``DIR/deck``, made when the sweep first runs.

The package, one job per module:

- :mod:`.spec`: the sweep file, its cases and their options; :mod:`.parameters`: the
  parameters a sweep may vary, their value lists and units; :mod:`.folders`: the folders of a
  sweep (:func:`.folders.rep_dir`); :mod:`.errors`: the errors they raise;
- :mod:`.runner`: scheduling, lock, signals, resume (no pandas, no matplotlib);
- :mod:`.results`: the runs' rates as a tidy table (rate of material removal = slope ``a`` of
  eq 20, ``Y = a t + b``, over the dehulling), the state of every run;
- :mod:`.fits`: the paper's forms (ln S linear in G and in mu, S cubic in the disk speed in
  rad/s) fitted to the rates, beside the paper's coefficients of
  ``data/experiments/sweep_fits.csv`` in consistent units;
- :mod:`.report`: ``DIR/sweep_report.md``, its tables and plots.
"""

