"""validation/kernel_state/size_form.py's arithmetic: the size term's straight line and parabola
in log-log against data made from known ones, and the DEM's intervals of a synthetic long run
whose kernels gain at a known curved rate."""
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = ROOT / "validation" / "kernel_state"
sys.path.insert(0, str(HERE))
spec = importlib.util.spec_from_file_location("size_form", HERE / "size_form.py")
size_form = importlib.util.module_from_spec(spec)
spec.loader.exec_module(size_form)


def test_a_parabola_and_a_line_recovered():
    lr = np.linspace(-0.2, 0.2, 41)
    slope, b2, c2, c2_se = size_form.size_fit(lr, 0.1 - 1.3 * lr + 1.6 * lr ** 2)
    assert (b2, c2) == pytest.approx((-1.3, 1.6), abs=1e-9) and c2_se < 1e-6
    # the straight line through a symmetric parabola has the parabola's slope
    assert slope == pytest.approx(-1.3, abs=1e-9)
    slope, b2, c2, _ = size_form.size_fit(lr, -1.4 * lr)
    assert slope == pytest.approx(-1.4) and c2 == pytest.approx(0.0, abs=1e-9)


def test_the_intervals_of_a_long_run_with_a_known_size_term():
    # two cups of kernels gaining demand at mu p_i, p_i = exp(b lr + c lr^2) / mean: every
    # interval gives the same b and c, its smallest and largest tenths over the straight line
    rng = np.random.default_rng(3)
    b, c, mu = -1.3, 1.5, 1e-4
    rows = []
    for cup in (1, 2):
        r0 = 1e-3 * np.exp(rng.normal(0.0, 0.08, 300))
        lr = np.log(r0) - np.log(r0).mean()
        p = np.exp(b * lr + c * lr ** 2)
        p /= p.mean()
        for t in (0.0, 15.0, 60.0, 120.0):
            rows.append(pd.DataFrame({"cup": cup, "grain": "millet", "id": np.arange(300),
                                      "t_s": t, "r0": r0, "demand": mu * p * t}))
    got = size_form.intervals(pd.concat(rows, ignore_index=True), "millet")
    assert list(got["to_s"]) == [15.0, 60.0, 120.0]
    # (one intercept for the pooled cups, each normalised to its own mean: a bias of ~0.1 %)
    assert got["curvature"].to_numpy() == pytest.approx(c, rel=5e-3)
    assert got["curved_slope"].to_numpy() == pytest.approx(b, rel=5e-3)
    assert np.ptp(got["curvature"]) < 1e-9      # the same in every interval
    # a convex size term: both ends above the straight line
    assert (got["smallest_tenth_over_line"] > 1).all() and (got["largest_tenth_over_line"] > 1).all()
    # nothing beyond the size term: the residuals are zero, their correlation undefined or 0
    assert np.isnan(got["residual_corr_previous"].iloc[0])
