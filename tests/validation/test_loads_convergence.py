"""validation/loads/convergence.py: the verdicts against synthetic seeds worked out by hand, the
time steps at the same fraction of the Rayleigh time, and the deck copy's second fix."""
import importlib.util
import math
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("convergence", ROOT / "validation" / "loads" / "convergence.py")
convergence = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(convergence)


def seeds(values_by_modulus):
    rows = [{"youngs": y, "seed": s, "every": 10, "grain": "sorghum", "kind": "disk", "quantity": "q", "value": v}
            for y, vs in values_by_modulus.items() for s, v in enumerate(vs, start=1)]
    return pd.DataFrame(rows)


@pytest.mark.parametrize("values, verdict", [
    ({5e6: [1.0, 1.1, 0.9], 2e7: [1.2, 1.1, 1.3]}, "converged (within 25 %)"),          # means 1.0, 1.2
    ({5e6: [1.0, 0.2, 1.8], 2e7: [2.0, 0.5, 3.5]}, "converged (within the seeds' spread)"),
    ({5e6: [1.0, 1.01, 0.99], 2e7: [2.0, 2.01, 1.99]}, "not converged"),
    ({5e6: [0.0, 0.0, 0.0], 2e7: [0.0, 0.0, 0.0]}, "none at any modulus"),
])
def test_verdicts(values, verdict):
    table = convergence.verdicts(seeds(values))
    assert len(table) == 1
    row = table.iloc[0]
    assert row["verdict"] == verdict
    means = [sum(v) / len(v) for v in values.values()]
    if max(means) > 0:
        assert row["max/min"] == pytest.approx(max(means) / min(means), rel=1e-12)
    # the spread: twice the standard error of the difference of the means, sd of n - 1
    if verdict == "converged (within the seeds' spread)":
        sd = [pd.Series(v).std() for v in values.values()]
        assert means[1] - means[0] <= 2 * math.sqrt(sd[0] ** 2 / 3 + sd[1] ** 2 / 3)


def test_time_steps_at_the_same_fraction_of_the_rayleigh_time():
    for youngs in (5e6, 2e7, 1e8):
        dt = convergence.dt_of(youngs)
        assert dt == pytest.approx(3.125e-5 * math.sqrt(5e6 / youngs), rel=1e-3)
        assert (1e-3 / dt) == pytest.approx(round(1e-3 / dt), abs=1e-9)   # whole steps a millisecond


def test_the_deck_copy_adds_an_every_1_fix_that_removes_nothing(tmp_path):
    copy = convergence.deck_copy(tmp_path)
    deck = (copy / "in.tadd").read_text()
    assert deck.count("fix wear1 all abrasive/wear") == 1
    second = deck[deck.index("fix wear1 all"):]
    assert "scale 0" in second.split("every 1")[0] and "every 1" in second
    assert deck.index("fix wear all abrasive/wear") < deck.index("fix wear1 all abrasive/wear")
    assert "forces_every1.txt" in deck and deck.index("forces_every1.txt") < deck.index('print "=== Done')
    assert (ROOT / "decks" / "in.tadd").read_text().count("wear1") == 0   # the deck itself untouched
