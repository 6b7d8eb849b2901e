"""The studies of bench.py, one module each: ``run(args, work)`` makes its runs (runner.py) and
returns its section of RESULTS.md (title first) and the runs, for results.py to write."""

from studies import (acceleration, beds, dehuller, growth, loads, overhead, parallel, predict,  # noqa: F401
                     profile, speed, stiffness, triangles, whole)

# --only's names, in the order a full invocation runs them
STUDIES = {"speed": speed, "overhead": overhead, "profile": profile, "parallel": parallel, "whole": whole,
           "acceleration": acceleration, "growth": growth, "triangles": triangles, "stiffness": stiffness,
           "dehuller": dehuller, "loads": loads, "predict": predict}
