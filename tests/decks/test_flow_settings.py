"""decks/in.tadd: the flow settings of validation/flow (rolling resistance, damping reading,
wall friction) run on np 1 and np 2 and are in effect; the disk_cup<k>.txt counts hold together."""
import math
import subprocess

import pytest
from tadd_post.deck import defaults as deck_defaults
from tadd_post import model
from tadd_post.model import flat

from tadd_runner import LAUNCHER, QUICK, ROOT

#: every test here runs LIGGGHTS (make test-fast leaves them out)
pytestmark = pytest.mark.liggghts

# long enough after the spin-up for grains to spin up on the disk (the spin-up takes 0.1 s)
FLOW = dict(QUICK, cup2="empty", cup3="empty", cup5="empty", cup6="empty",
            retention=0.02, output_every=0.01, spinup=0.02)
COLUMNS = ["TimeStep", "c_ondisk_cup{k}", "c_near01_cup{k}", "c_near02_cup{k}", "c_touched_cup{k}",
           "c_bed_cup{k}[1]", "c_bed_cup{k}[2]", "c_bed_cup{k}[3]", "c_top_cup{k}"]


def flow_rows(run, k):
    header, rows = run.table(f"disk_cup{k}.txt")
    assert header == [c.format(k=k) for c in COLUMNS]
    return [dict(zip(header, r)) for r in rows]


def info(run):
    return dict(l.split(None, 1) for l in run.file("run_info.txt").splitlines()
                if l and not l.startswith("#"))


@pytest.mark.parametrize("np", [1, 2])
def test_flow_settings_run_and_counts_hold_together(tadd, np):
    run = tadd(f"flow_np{np}", np=np, damping_reading="energy", wall_friction=0.2, **FLOW)
    i = info(run)
    # the deck's default rolling resistance (validation/flow/README.md)
    assert (i["rolling_friction"], float(i["rolling_mu"])) == ("epsd2", 0.1)
    assert (i["damping_reading"], float(i["wall_friction"])) == ("energy", 0.2)
    assert not (run.out / "disk_cup2.txt").exists()            # empty cups write no table
    # rows on output times, whatever dt: at the deck's dt 1e-4 s is not a whole number of steps
    # (decks/in.tadd)
    out_steps = round(FLOW["output_every"] / float(i["dt"]))
    for k in (1, 4):
        rows = flow_rows(run, k)
        assert len(rows) >= 3
        assert all(r["TimeStep"] % out_steps == 0 for r in rows), [r["TimeStep"] for r in rows]
        for r in rows:
            on, n1, n2, touched = (r[c.format(k=k)] for c in COLUMNS[1:5])
            # a grain overlapping the disk is within 0.1 mm of it, and has touched it in the window
            assert 0 <= on <= n1 <= n2 <= 15 and on <= touched <= 15
            assert r[f"c_bed_cup{k}[1]"] >= 0 and r[f"c_bed_cup{k}[2]"] >= 0
            assert 0 < r[f"c_bed_cup{k}[3]"] <= r[f"c_top_cup{k}"] < 0.0005 + 0.035
        assert max(r[f"c_touched_cup{k}"] for r in rows) > 0     # the bed is on the disk


def test_rolling_friction_is_in_effect(tadd):
    """The same bed with and without rolling resistance: with it, the grains spin less."""
    free = tadd("roll_free", rolling_mu=0, **FLOW)
    held = tadd("roll_cdt", rolling_mu=0.3, rolling_friction="cdt", **FLOW)
    assert info(free)["rolling_friction"] == "off" and info(held)["rolling_friction"] == "cdt"
    for k in (1, 4):
        spin_free = flow_rows(free, k)[-1][f"c_bed_cup{k}[2]"]
        spin_held = flow_rows(held, k)[-1][f"c_bed_cup{k}[2]"]
        assert spin_free > 10                                      # the disk spins the grains
        assert spin_held < 0.9 * spin_free, (k, spin_free, spin_held)


def _restitution(reading, tmp_path):
    """e grain/grain and grain/wall of cup 1 (sorghum) as cup 1's block of decks/in.tadd computes
    them (its text, from the model's generator)."""
    deck = tmp_path / f"in.e_{reading}"
    out = tmp_path / f"e_{reading}.txt"
    # every option of the deck at its default (the deck contract), then this cup's reading
    options = "".join(f"variable {name} index {value}\n" for name, value in deck_defaults().items()
                      if name not in ("deck_dir", "damping_reading"))
    cup_block = "\n".join(flat._cup_grain(model.default(), 1))
    deck.write_text(f"""
variable deck_dir string decks
{options}variable cup1 index sorghum
variable reading_critical equal 0
variable reading_energy equal 0
variable reading_complement equal 0
variable reading_{reading} equal 1
{cup_block}
print "${{egg_cup1}} ${{egw_cup1}}" file {out}
""")
    proc = subprocess.run([str(LAUNCHER), "-in", str(deck), "-log", "none", "-echo", "none"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return [float(v) for v in out.read_text().split()]


@pytest.mark.parametrize("reading", ["critical", "energy", "complement"])
def test_damping_reading_gives_the_restitution_worked_out_by_hand(reading, tmp_path):
    z_gg, z_gw = 0.33, 0.30                                          # sorghum, Table 2
    e = {"critical": lambda z: math.exp(-math.pi * z / math.sqrt(1 - z * z)),
         "energy": lambda z: math.sqrt(1 - z),
         "complement": lambda z: 1 - z}[reading]
    assert _restitution(reading, tmp_path) == pytest.approx([e(z_gg), e(z_gw)], rel=1e-9)


@pytest.mark.parametrize("variables,named", [
    ({"rolling_mu": -0.1}, "rolling_mu"),
    ({"rolling_mu": "some"}, "rolling_mu"),
    ({"rolling_friction": "sdt", "rolling_mu": 0.1}, "rolling_friction"),
    ({"damping_reading": "linear"}, "damping_reading"),
    ({"wall_friction": -0.3}, "wall_friction"),
])
def test_bad_flow_var_is_refused(tadd, variables, named):
    run = tadd("bad_" + "_".join(f"{k}{v}" for k, v in variables.items()), expect_ok=False,
               **variables)
    assert run.returncode != 0
    errors = [l for l in run.output.splitlines() if l.startswith("ERROR")]
    assert errors and f"-var {named}" in errors[0], run.output[-2000:]
    assert "Step" not in run.output
