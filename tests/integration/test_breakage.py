"""fix kernel/breakage: Tavares and King's damage model on the loadings fix abrasive/wear
measures, against the law worked out by hand. A kernel dropped on the disk above its fracture
energy breaks on that impact and keeps its largest fragment (mass and radius by hand); one
bouncing between the disk and a ceiling below it is weakened impact by impact and breaks at the
impact the law predicts; two kernels meeting head-on take half the contact's energy each (a
kernel against its plane of symmetry) and their fines are counted once; mass is conserved
through fractures and abrasion (kernels + bran + fines = initial); np 1 = np 2 and a restart
change nothing; the fix defined but never breaking leaves fix abrasive/wear's results to the
last digit; bad input is refused with the keyword named.

The decks are those of test_loads.py: no damping (restitution 1), so each impact's energy is
the kernel's kinetic energy 1/2 m v^2 (mass-specific 1/2 v^2) to well under 1 %."""
import importlib.util
import math
import re
from pathlib import Path

import pytest

from liggghts_runner import HEADER, POISSON, SORGHUM_DENSITY as RHO, SORGHUM_RADIUS as R
from test_loads import BOX, materials, disk

#: every test here runs LIGGGHTS (make test-fast leaves them out)
pytestmark = pytest.mark.liggghts

# the per-kernel columns of fix kernel/breakage (1-based in f_brk[]) and its vector entries
E_OWN, E_NOW, DAMAGE, MASS0, BROKEN, FRACTURES, FINES, PENDING, BROKENS, MEDIAN = range(1, 11)
(V_KERNELS, V_BROKEN, V_BROKEN_PCT, V_FINES, V_FINES_PCT, V_FRACTURES, V_MASS0, V_WHOLE, V_BROKENS,
 V_BRAN, V_LEFT, V_LEFT_KERNELS, V_CLOSURE) = range(1, 14)
NV = 13
# the fix's defaults of the breakage function (its doc page): t10 = A [1 - exp(-b' E / E50)]
FINES_A, FINES_B = 0.1, 1.0
WEAR_REMOVED, WEAR_EN_MAX, WEAR_LOADINGS = 1, 8, 11     # fix abrasive/wear's per-grain columns

MASS = RHO * 4.0 / 3.0 * math.pi * R ** 3
ROOT = Path(__file__).resolve().parents[2]


def t10(e, median, a=FINES_A, b=FINES_B):
    """The fines' mass fraction of a kernel broken by a loading of mass-specific energy e."""
    return a * (1.0 - math.exp(-b * e / median))


def size_factor(d, d0, phi):
    """1 + (d0/d)^phi of Tavares and King's E50 = E_inf [1 + (d0/d)^phi]."""
    return 1.0 + (d0 / d) ** phi


def breakage_fix(median, gamma=2.0, spread=0.0, fragment=0.6, sieve=0.75, seed=7, extra=""):
    return (f"fix brk all kernel/breakage median {median} spread {spread} gamma {gamma} "
            f"fragment {fragment} sieve {sieve} seed {seed}{extra}\n")


def outputs(steps, every=10, thermo_extra=""):
    """Thermo every `every` steps: sums over kernels of their mass, radius, bran, breakage state
    and fix abrasive/wear's loads, and the breakage fix's vector."""
    return ("compute pa all property/atom mass radius\n"
            "compute k all reduce sum c_pa[1] c_pa[2] f_wear[1] f_wear[8] f_wear[11] "
            "f_brk[1] f_brk[2] f_brk[3] f_brk[4] f_brk[5] f_brk[6] f_brk[7] f_brk[9] f_brk[10]\n"
            "thermo_style custom step atoms "
            + " ".join(f"c_k[{k}]" for k in range(1, 15)) + " "
            + " ".join(f"f_brk[{k}]" for k in range(1, NV + 1)) + thermo_extra + "\n"
            f"thermo_modify format float %.17g\nthermo {every}\nrun {steps}\n")


COLS = {"mass": "k[1]", "radius": "k[2]", "bran": "k[3]", "en_max": "k[4]", "loadings": "k[5]",
        "e_own": "k[6]", "e_now": "k[7]", "damage": "k[8]", "mass0": "k[9]", "broken": "k[10]",
        "fractures": "k[11]", "fines": "k[12]", "brokens": "k[13]", "median": "k[14]"}


def rows(run):
    """The thermo rows by name: COLS, step, atoms, v1 ... v13 (the vector) and any other column
    as named."""
    return [{name: row[col] for name, col in COLS.items()} | {"step": row["Step"], "atoms": row["Atoms"]}
            | {f"v{k}": row[f"brk[{k}]"] for k in range(1, NV + 1)}
            | {col: value for col, value in row.items() if "][" in col or re.search(r"c\dj\d+$", col)}
            for row in run.thermo()]


# Tavares and King's damage of one loading, D = [2 gamma / (2 gamma - 5 D + 5) e / strength]^(2 gamma / 5)
# by fixed point: the breakage gate's, tested by hand in tests/validation/test_breakage_gate.py
_spec = importlib.util.spec_from_file_location("gate", ROOT / "validation" / "breakage" / "gate.py")
gate = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gate)
damage_one_loading = gate.damage_one_loading


def impact_that_breaks(e, strength, gamma):
    """The 1-based impact, all of mass-specific energy e, that breaks a kernel of fracture energy
    strength (J/kg), by the law applied impact by impact."""
    for n in range(1, 1000):
        if e >= strength:
            return n
        d = damage_one_loading(e, strength, gamma)
        if d >= 1.0:
            return n
        strength *= 1.0 - d
    raise AssertionError("never breaks")


def drop_deck(v0, median, steps, fragment=0.6, with_fix=True, dt=1e-7, gap=1e-5):
    return (HEADER + BOX + materials(1.0, dt) + disk(0.0)
            + f"create_atoms 1 single 0.02 0 {R + gap} units box\n"
            + f"set atom 1 diameter {2 * R} density {RHO}\n"
            + f"velocity all set 0 0 {-v0} units box\n"
            + "fix integr all nve/sphere\n"
            + "fix wear all abrasive/wear wall walls scale 0\n"
            + (breakage_fix(median, fragment=fragment) if with_fix else "")
            + outputs(steps, every=50))


def test_a_kernel_above_its_fracture_energy_breaks_on_the_impact(run_deck):
    v0, fragment = 1.0, 0.6
    e = 0.5 * v0 ** 2                              # J/kg: 0.5 against a median of 0.4
    run = run_deck(drop_deck(v0, 0.8 * e, 2500, fragment))
    first, last = rows(run)[1], rows(run)[-1]      # step 50, before the impact (~100)
    assert first["fractures"] == 0 and first["e_own"] == pytest.approx(0.8 * e, rel=1e-15)   # spread 0
    assert last["loadings"] == 1 and last["fractures"] == 1
    m0 = last["mass0"]
    assert m0 == pytest.approx(MASS, rel=1e-12)
    assert last["mass"] == pytest.approx(fragment * m0, rel=1e-14)
    assert last["radius"] == pytest.approx(R * fragment ** (1.0 / 3.0), rel=1e-14)
    # the breakage function at the impact's energy (the whole of it: a rigid wall) by hand; the
    # rest of the pieces are the cup's brokens
    e_hit = last["en_max"] / m0
    assert e_hit == pytest.approx(e, rel=0.01)
    fines = t10(e_hit, 0.8 * e) * m0
    assert 0.05 * m0 < fines < FINES_A * m0
    assert last["fines"] == pytest.approx(fines, rel=1e-12)
    assert last["brokens"] == pytest.approx((1 - fragment) * m0 - fines, rel=1e-12)
    assert last["mass"] + last["fines"] + last["brokens"] + last["bran"] == pytest.approx(m0, rel=1e-12, abs=0)
    assert last["broken"] == 1                     # 0.6 of its mass: below the sieve's 0.75
    # the fragment starts undamaged at the kernel's own fracture energy
    assert last["e_now"] == last["e_own"] and last["damage"] == 0
    assert last["v1"] == 1 and last["v2"] == 1 and last["v3"] == 100.0
    assert last["v4"] == pytest.approx(last["fines"], rel=1e-15)
    assert last["v5"] == pytest.approx(100.0 * fines / m0, rel=1e-12)
    # the miller's balance: no whole kernel, the broken one and its pieces brokens, no bran, none left
    assert last["v8"] == 0 and last["v10"] == 0 and last["v11"] == 0 and last["v12"] == 0
    assert last["v9"] == pytest.approx(last["mass"] + last["brokens"], rel=1e-15)
    assert abs(last["v13"]) < 1e-12
    assert first["v8"] == pytest.approx(m0, rel=1e-15) and first["v9"] == 0
    # the same kernel a little stronger than the impact: damaged, not broken, by the law
    strong = run_deck(drop_deck(v0, 1.25 * e, 2500, fragment))
    s = rows(strong)[-1]
    assert s["fractures"] == 0 and s["mass"] == pytest.approx(MASS, rel=1e-12) and s["broken"] == 0
    d = damage_one_loading(s["en_max"] / s["mass"], 1.25 * e, 2.0)
    assert s["e_now"] == pytest.approx(1.25 * e * (1.0 - d), rel=1e-12)
    assert s["damage"] == pytest.approx(d, rel=1e-12)
    # per atom type: the kernels' type 1 given 0, a type that does not break
    per_type = rows(run_deck(drop_deck(v0, f"0 {0.8 * e}", 2500, fragment)))[-1]
    assert per_type["loadings"] == 1 and per_type["fractures"] == 0 and per_type["e_own"] == 0


def disk_and_ceiling(lift):
    """The disk at z = 0 and a ceiling lift above a kernel resting on it (test_loads.py's)."""
    return ("fix disk all mesh/surface/stress file plate.stl type 2\n"
            f"fix ceiling all mesh/surface/stress file plate.stl type 2 move 0 0 {2 * R + lift}\n"
            "fix walls all wall/gran model hertz tangential history mesh n_meshes 2 meshes disk ceiling "
            "store_force_contact_stress yes\n")


def bounce_deck(v0, median, gamma, steps, lift=0.001, dt=1e-6, gap=1e-5, scale=0, vx=0.0, extra=""):
    """A kernel between the disk and a ceiling, without gravity: it strikes one, then the
    other, always at v0 (restitution 1)."""
    return (HEADER + BOX + materials(1.0, dt) + disk_and_ceiling(lift)
            + f"create_atoms 1 single -0.0008 0 {R + gap} units box\n"
            + f"set atom 1 diameter {2 * R} density {RHO}\n"
            + f"velocity all set {vx} 0 {-v0} units box\n"
            + "fix integr all nve/sphere\n"
            + f"fix wear all abrasive/wear wall walls scale {scale}\n"
            + breakage_fix(median, gamma=gamma) + extra)


def test_repeated_impacts_below_strength_break_at_the_impact_the_law_predicts(run_deck):
    v0, gamma = 1.0, 2.0
    e = 0.5 * v0 ** 2
    median = e / 0.3                                # each impact 0.3 of the fresh strength
    n_break = impact_that_breaks(e, median, gamma)
    # the prediction does not hinge on the impacts' energies to better than 1 %
    assert impact_that_breaks(0.99 * e, median, gamma) == impact_that_breaks(1.01 * e, median, gamma) == n_break
    assert n_break == 5                             # several impacts: damage has accumulated
    run = run_deck(bounce_deck(v0, median, gamma, 8000) + outputs(8000))
    table = rows(run)
    broke = next(r for r in table if r["fractures"] > 0)
    assert broke["loadings"] == n_break
    assert broke["e_now"] == broke["e_own"] and broke["damage"] == 0    # the fragment undamaged
    before = [r for r in table if r["fractures"] == 0]
    assert max(r["loadings"] for r in before) == n_break        # the 5th loading was still open
    # after the first loading: the weakened fracture energy by hand, from the measured energy
    one = next(r for r in table if r["loadings"] == 2)          # the first has closed
    d = damage_one_loading(one["en_max"] / MASS, median, gamma)
    assert one["e_now"] == pytest.approx(median * (1.0 - d), rel=1e-9)
    assert table[-1]["fractures"] == 1
    assert table[-1]["mass"] == pytest.approx(0.6 * MASS, rel=1e-12)


def head_on_deck(v, median, steps, procs="", extra_atoms=0):
    """Two kernels in flight above the disk, meeting head-on at x = 0 at v each."""
    gap = 1e-5
    deck = (HEADER.replace("units si\n", f"units si\n{procs}") + BOX + materials(1.0, 1e-7) + disk(0.0)
            + f"create_atoms 1 single {-(R + gap)} 0 0.01 units box\n"
            + f"create_atoms 1 single {R + gap} 0 0.01 units box\n"
            + f"set atom * diameter {2 * R} density {RHO}\n"
            + "group left id 1\ngroup right id 2\n"
            + f"velocity left set {v} 0 0 units box\nvelocity right set {-v} 0 0 units box\n"
            + "fix integr all nve/sphere\n"
            + "fix wear all abrasive/wear wall walls scale 0\n"
            + breakage_fix(median, extra=" cup_groups left right"))
    return deck + outputs(steps, every=100, thermo_extra=" f_brk[1][4] f_brk[2][4] f_brk[1][7] f_brk[2][7]")


def test_head_on_kernels_take_half_the_energy_each_and_fines_count_once(run_deck):
    v = 1.0
    e_each = 0.5 * v ** 2             # each kernel against the plane of symmetry: 1/2 v^2
    broken = rows(run_deck(head_on_deck(v, 0.9 * e_each, 2500)))[-1]
    assert broken["fractures"] == 2 and broken["v6"] == 2
    # each kernel's fines by the breakage function at its share of the contact's energy
    fines_each = t10(0.5 * (broken["en_max"] / 2) / MASS, 0.9 * e_each) * MASS
    assert broken["fines"] == pytest.approx(2 * fines_each, rel=1e-12)
    assert broken["brokens"] == pytest.approx(2 * (0.4 * MASS - fines_each), rel=1e-12)
    assert broken["v4"] == pytest.approx(broken["fines"], rel=1e-15)     # once, not per side
    assert (broken["mass"] + broken["fines"] + broken["brokens"] + broken["bran"]
            == pytest.approx(broken["mass0"], rel=1e-12, abs=0))
    for cup in (1, 2):                    # each cup its own kernel's fines and initial mass
        # (LIGGGHTS cuts the header of f_brk[c][j] to brk[c][j without its bracket)
        assert broken[f"brk[{cup}][4"] == pytest.approx(fines_each, rel=1e-12)
        assert broken[f"brk[{cup}][7"] == pytest.approx(MASS, rel=1e-12)
    # the whole contact's energy (m v^2) on each kernel would break them at 1.1 x 1/2 v^2 too
    whole = rows(run_deck(head_on_deck(v, 1.1 * e_each, 2500)))[-1]
    assert whole["fractures"] == 0 and whole["loadings"] == 2
    # each kernel's share: the measured energy of the contact (its largest, m_eff v_n^2 / 2)
    # times 1/2, over its mass
    d = damage_one_loading(0.5 * (whole["en_max"] / 2) / MASS, 1.1 * e_each, 2.0)
    assert whole["e_now"] == pytest.approx(2 * 1.1 * e_each * (1.0 - d), rel=1e-9)


def test_np1_equals_np2_and_per_cup_outputs(run_deck):
    # the kernels meet across the processors' boundary (x = 0 at np 2): a ghost partner
    v = 1.0
    deck = head_on_deck(v, 0.9 * 0.5 * v ** 2, 2500)
    one = rows(run_deck(deck))[-1]
    two = rows(run_deck(head_on_deck(v, 0.9 * 0.5 * v ** 2, 2500, procs="processors 2 1 1\n"), np=2))[-1]
    for key in one:
        assert two[key] == pytest.approx(one[key], rel=1e-12, abs=0), key
    assert one["fractures"] == 2


def test_spread_draws_each_kernels_own_energy_whatever_the_processes(run_deck):
    def deck(procs=""):
        return (HEADER.replace("units si\n", f"units si\n{procs}") + BOX + materials(1.0, 1e-7) + disk(0.0)
                + "".join(f"create_atoms 1 single {x} 0 0.01 units box\n" for x in (-0.03, -0.01, 0.01, 0.03))
                + f"set atom * diameter {2 * R} density {RHO}\n"
                + "fix wear all abrasive/wear wall walls scale 0\n"
                + breakage_fix(242, spread=0.5, extra="")
                + "dump d all custom 1 kernels.txt id f_brk[1]\ndump_modify d sort id format \"%d %.17g\"\n"
                + "run 1\n")
    values = []
    for procs, np in (("", 1), ("processors 2 1 1\n", 2)):
        run = run_deck(deck(procs), np=np)
        lines = [line.strip() for line in (run.workdir / "kernels.txt").read_text().splitlines()]
        last = len(lines) - 1 - lines[::-1].index("ITEM: ATOMS id f_brk[1]")      # step 1's block
        values.append([float(line.split()[1]) for line in lines[last + 1:last + 5]])
    assert values[0] == values[1]
    assert len(set(values[0])) == 4                  # each its own
    assert all(v > 0 for v in values[0])


def test_restart_keeps_the_damage(run_deck):
    # written between the 2nd and 3rd impacts: the continued run breaks at the same impact
    v0, gamma, median = 1.0, 2.0, 0.5 / 0.3
    whole = rows(run_deck(bounce_deck(v0, median, gamma, 8000) + outputs(8000)))
    first = run_deck(bounce_deck(v0, median, gamma, 3000) + outputs(3000).replace("run 3000\n", "run 3000\nwrite_restart b.restart\n"))
    mid = rows(first)[-1]
    assert mid["damage"] > 0 and mid["fractures"] == 0
    again = run_deck(HEADER + f"read_restart {first.workdir / 'b.restart'}\n" + materials(1.0, 1e-6)
                     + disk_and_ceiling(0.001)
                     + "fix integr all nve/sphere\nfix wear all abrasive/wear wall walls scale 0\n"
                     + breakage_fix(median, gamma=gamma) + outputs(5000))
    cont = rows(again)
    assert cont[0]["e_now"] == mid["e_now"] and cont[0]["e_own"] == mid["e_own"]
    broke_whole = next(r for r in whole if r["fractures"] > 0)
    broke_cont = next(r for r in cont if r["fractures"] > 0)
    assert broke_cont["step"] == broke_whole["step"]
    assert broke_cont["loadings"] == broke_whole["loadings"]
    # the totals (kept in the restart's global record) go on from the first run's
    assert cont[0]["v1"] == 1 and cont[0]["v7"] == mid["v7"] > 0
    assert cont[-1]["v4"] == pytest.approx(whole[-1]["v4"], rel=1e-12) and cont[-1]["v6"] == whole[-1]["v6"] == 1


def test_mass_is_conserved_through_abrasion_and_fractures(run_deck):
    # sliding impacts on both walls abrade (scale 1e4: bran well above the balance's 1e-12) and break the kernel
    v0, gamma = 1.0, 2.0
    run = run_deck(bounce_deck(v0, 0.5 / 0.3, gamma, 12000, scale=1e4, vx=0.3) + outputs(12000, every=100))
    last = rows(run)[-1]
    assert last["fractures"] >= 1 and last["bran"] > 1e-5 * last["mass0"]
    assert last["fines"] > 0 and last["brokens"] > 0
    seen = [r for r in rows(run) if r["mass0"] > 0]     # all but step 0 (before the fixes' first update)
    assert len(seen) == len(rows(run)) - 1
    for r in seen:                         # at every output: whole + brokens + fines + bran = initial
        assert (r["mass"] + r["bran"] + r["fines"] + r["brokens"]
                == pytest.approx(r["mass0"], rel=1e-12, abs=0))
        assert r["v8"] + r["v9"] + r["v4"] + r["v10"] + r["v11"] == pytest.approx(r["v7"], rel=1e-12, abs=0)
        assert abs(r["v13"]) < 1e-12
    assert last["v10"] == pytest.approx(last["bran"], rel=1e-12)


def test_a_breakage_fix_that_never_breaks_changes_nothing(run_deck):
    # the loadings are handed over; a kernel far stronger than the impact is only damaged, and
    # fix abrasive/wear's removal, loads and the motion are those without the breakage fix
    def deck(with_fix):
        text = bounce_deck(1.0, 1e6, 2.0, 4000, scale=1e4, vx=0.3)
        if not with_fix:
            text = text.replace(breakage_fix(1e6, gamma=2.0), "")
        return text + ("compute pa all property/atom mass z\n"
                       "compute k all reduce sum c_pa[1] c_pa[2] f_wear[1] f_wear[8] f_wear[10] f_wear[11]\n"
                       "thermo_style custom step c_k[1] c_k[2] c_k[3] c_k[4] c_k[5] c_k[6] f_wear[1]\n"
                       "thermo_modify format float %.17g\nthermo 100\nrun 4000\n")
    with_fix, without = run_deck(deck(True)).thermo(), run_deck(deck(False)).thermo()
    assert with_fix == without
    assert with_fix[-1]["wear[1]"] > 0 and with_fix[-1]["k[6]"] >= 3


def test_a_fragment_breaks_again_only_as_its_size_effect_allows(run_deck):
    # a kernel between the disk and a ceiling, every impact at e = 1/2 v0^2 = 1.1 x its median:
    # the first impact breaks it to 0.8 of its mass (whole still: above the sieve's 0.75); Tavares
    # and King's size effect E50 = E_inf [1 + (d0/d)^phi] (d0 = 2 kernel diameters, phi 3: a
    # factor 9 at the kernel's size) raises the fragment's fracture energy by 11/9, above the
    # impacts, so the fragment is only damaged, and breaks at the impact the damage law predicts;
    # without the size effect it breaks on the very next impact
    v0, gamma, fragment = 1.0, 2.0, 0.8
    e = 0.5 * v0 ** 2
    median = e / 1.1
    d0, phi = 4 * R, 3.0
    rise1 = size_factor(2 * R * fragment ** (1 / 3), d0, phi) / size_factor(2 * R, d0, phi)
    rise2 = size_factor(2 * R * fragment ** (2 / 3), d0, phi) / size_factor(2 * R, d0, phi)
    assert rise1 == pytest.approx(11 / 9, rel=1e-12) and rise2 == pytest.approx(13.5 / 9, rel=1e-12)
    n2 = impact_that_breaks(e, median * rise1, gamma)
    assert n2 == impact_that_breaks(0.99 * e, median * rise1, gamma) == impact_that_breaks(1.01 * e, median * rise1, gamma)
    assert n2 >= 2                                  # the size effect saves it from the next impact
    steps = (n2 + 3) * 1100

    def deck(size_effect):
        text = bounce_deck(v0, median, gamma, steps)
        return text.replace(breakage_fix(median, gamma=gamma),
                            breakage_fix(median, gamma=gamma, fragment=fragment,
                                         extra=f" size_effect {size_effect}")) + outputs(steps)

    table = rows(run_deck(deck(f"{d0} {phi}")))
    once = next(r for r in table if r["fractures"] == 1)
    twice = next(r for r in table if r["fractures"] == 2)
    assert once["loadings"] == 1 and twice["loadings"] == 1 + n2
    assert once["broken"] == 0 and twice["broken"] == 1          # 0.8 whole, 0.64 broken
    assert once["e_own"] == pytest.approx(median * rise1, rel=1e-12)
    assert once["median"] == pytest.approx(median * rise1, rel=1e-12)
    assert twice["e_own"] == pytest.approx(median * rise2, rel=1e-12)
    assert twice["radius"] == pytest.approx(R * fragment ** (2 / 3), rel=1e-14)
    # the whole-kernel mass balance: whole -> 0.8 whole -> 0.64 broken; pieces: brokens and fines
    assert once["v8"] == pytest.approx(fragment * MASS, rel=1e-12) and twice["v8"] == 0
    pieces = (1 - fragment) * MASS + (1 - fragment) * fragment * MASS
    assert twice["fines"] + twice["brokens"] == pytest.approx(pieces, rel=1e-12)
    # the fines of each fracture by the breakage function at the median of the kernel's size
    fines = t10(e, median) * MASS + t10(e, median * rise1) * fragment * MASS
    assert twice["fines"] == pytest.approx(fines, rel=0.01)
    assert twice["v9"] == pytest.approx(twice["mass"] + twice["brokens"], rel=1e-15)
    assert abs(twice["v13"]) < 1e-12
    # without the size effect the fragment is as strong as the kernel: the next impact breaks it
    plain = rows(run_deck(deck("none")))
    assert next(r for r in plain if r["fractures"] == 2)["loadings"] == 2
    assert next(r for r in plain if r["fractures"] == 1)["e_own"] == median


CUP_COLUMNS = (V_WHOLE, V_BROKENS, V_LEFT, V_LEFT_KERNELS, V_MASS0)


def leaving_deck(steps, procs=""):
    """Three kernels, a cup each: the first breaks on the disk near the box's edge and its
    fragment slides out of the box; the second flies out whole; the third stays."""
    gap = 1e-5
    return (HEADER.replace("units si\n", f"units si\n{procs}") + BOX + materials(1.0, 1e-7) + disk(0.0)
            + f"create_atoms 1 single 0.0485 0 {R + gap} units box\n"
            + "create_atoms 1 single -0.0485 0 0.01 units box\n"
            + "create_atoms 1 single 0.0 0 0.01 units box\n"
            + f"set atom * diameter {2 * R} density {RHO}\n"
            + "group one id 1\ngroup two id 2\ngroup three id 3\n"
            + "velocity one set 6 0 -1 units box\nvelocity two set -6 0 0 units box\n"
            + "fix integr all nve/sphere\n"
            + "fix wear all abrasive/wear wall walls scale 0\n"
            + breakage_fix(0.4, extra=" cup_groups one two three")
            # the cups' columns through variables (LIGGGHTS cuts a thermo header to 8 characters)
            + "".join(f"variable c{c}j{j} equal f_brk[{c}][{j}]\n" for c in (1, 2, 3) for j in CUP_COLUMNS)
            + outputs(steps, every=100, thermo_extra=" " + " ".join(
                f"v_c{c}j{j}" for c in (1, 2, 3) for j in CUP_COLUMNS)).replace(
                    "thermo_modify format", "thermo_modify lost ignore format"))


def cup_values(row):
    """{cup: {column: value}} of leaving_deck's thermo row."""
    return {c: {j: next(v for k, v in row.items() if k.endswith(f"c{c}j{j}")) for j in CUP_COLUMNS}
            for c in (1, 2, 3)}


def test_a_fragment_and_a_kernel_leaving_the_mill_are_booked_as_left(run_deck):
    table = rows(run_deck(leaving_deck(6000)))
    first, last = table[1], table[-1]
    assert first["atoms"] == 3 and last["atoms"] == 1            # LIGGGHTS deleted two
    assert last["v6"] == 1 and last["v12"] == 2 and last["v1"] == 3
    # cup 1: its kernel broke (0.6 kept), its pieces stay its brokens and fines; the fragment
    # left with its last mass
    cup = cup_values(last)
    assert cup[1][V_LEFT] == pytest.approx(0.6 * MASS, rel=1e-12) and cup[1][V_LEFT_KERNELS] == 1
    assert cup[1][V_WHOLE] == 0
    assert cup[1][V_BROKENS] == pytest.approx(0.4 * MASS - last["v4"], rel=1e-12)
    # cup 2: whole, left; cup 3: whole, still in the mill
    assert cup[2][V_LEFT] == pytest.approx(MASS, rel=1e-12) and cup[2][V_LEFT_KERNELS] == 1
    assert cup[2][V_WHOLE] == 0 and cup[2][V_BROKENS] == 0
    assert cup[3][V_LEFT] == 0 and cup[3][V_WHOLE] == pytest.approx(MASS, rel=1e-12)
    for c in (1, 2, 3):
        assert cup[c][V_MASS0] == pytest.approx(MASS, rel=1e-12)
    # nothing unbooked, at every output, before and after the kernels left
    for r in table[1:]:
        booked = r["v8"] + r["v9"] + r["v4"] + r["v10"] + r["v11"]
        assert booked == pytest.approx(r["v7"], rel=1e-12, abs=0) and abs(r["v13"]) < 1e-12
    assert last["v11"] == pytest.approx(1.6 * MASS, rel=1e-12)


def test_a_kernel_that_migrates_is_not_booked_as_left(run_deck):
    # np 2 cuts the box at x = 0: kernel 2 starts 1 mm before the cut (beside kernel 3) and
    # flies across it at 6 m/s into the other process's half, staying in the box; only kernel
    # 1's fragment leaves
    deck = leaving_deck(6000, procs="processors 2 1 1\n").replace(
        "create_atoms 1 single -0.0485 0 0.01", "create_atoms 1 single -0.001 0.005 0.01").replace(
        "velocity two set -6 0 0", "velocity two set 6 0 0")
    deck = deck.replace("thermo_style custom step atoms", "variable x2 equal x[2]\nthermo_style custom step atoms v_x2")
    run = run_deck(deck, np=2)
    assert run.thermo()[0]["x2"] < 0 < run.thermo()[-1]["x2"]          # it crossed the cut
    last = rows(run)[-1]
    assert last["atoms"] == 2 and last["v12"] == 1
    assert last["v11"] == pytest.approx(0.6 * MASS, rel=1e-12)
    cup = cup_values(last)
    assert cup[2][V_LEFT] == 0 and cup[2][V_WHOLE] == pytest.approx(MASS, rel=1e-12)
    assert abs(last["v13"]) < 1e-12


def test_loadings_below_the_threshold_do_no_damage(run_deck):
    # impacts of 0.3 of the fresh strength: a threshold of 0.35 leaves the kernel undamaged,
    # one of 0.25 damages it by the law
    v0, gamma = 1.0, 2.0
    median = 0.5 / 0.3

    def last(threshold):
        deck = bounce_deck(v0, median, gamma, 3000).replace(
            breakage_fix(median, gamma=gamma), breakage_fix(median, gamma=gamma, extra=f" threshold {threshold}"))
        return rows(run_deck(deck + outputs(3000)))[-1]

    none = last(0.35)
    assert none["loadings"] >= 2 and none["damage"] == 0 and none["e_now"] == median
    some = last(0.25)
    assert some["damage"] > 0 and some["fractures"] == 0


@pytest.mark.parametrize("args, named", [
    ("median -1 spread 0 gamma 2 fragment 0.5 sieve 0.75 seed 1", "median"),
    ("median abc spread 0 gamma 2 fragment 0.5 sieve 0.75 seed 1", "'abc'"),
    ("median 242 spread -0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1", "spread"),
    ("median 242 spread 0.5 gamma 0 fragment 0.5 sieve 0.75 seed 1", "gamma"),
    ("median 242 spread 0.5 gamma 2 fragment 1 sieve 0.75 seed 1", "fragment"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 1.5 seed 1", "sieve"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 0", "seed"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 upper 100", "upper"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75", "seed"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 cup_groups nosuch", "nosuch"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 colour red", "colour"),
    ("median 242 100 7 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1", "median needs one value, or one per atom type (2)"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 fines 0.6 1", "1 - fragment"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 fines 0.1 0", "fines: b'"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 size_effect 0.002 0", "size_effect: phi"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 size_effect -1 1", "size_effect: d0"),
    ("median 242 spread 0.5 gamma 2 fragment 0.5 sieve 0.75 seed 1 threshold 1", "threshold"),
])
def test_bad_input_is_refused_with_the_keyword_named(run_deck, args, named):
    deck = (HEADER + BOX + materials(1.0, 1e-6) + disk(0.0)
            + "fix wear all abrasive/wear wall walls scale 0\n"
            + f"fix brk all kernel/breakage {args}\nrun 0\n")
    run = run_deck(deck, expect_ok=False)
    assert run.returncode != 0 or "ERROR" in run.output
    error = next(line for line in (run.output + run.log).splitlines() if "ERROR" in line)
    assert "kernel/breakage" in error and named in error, error


def test_a_cup_group_deleted_before_the_run_is_refused_by_name(run_deck):
    deck = (HEADER + BOX + materials(1.0, 1e-6) + disk(0.0) + "group cup_a type 1\n"
            + "fix wear all abrasive/wear wall walls scale 0\n"
            + breakage_fix(242, extra=" cup_groups cup_a") + "group cup_a delete\nrun 0\n")
    run = run_deck(deck, expect_ok=False)
    error = next(line for line in (run.output + run.log).splitlines() if "ERROR" in line)
    assert "kernel/breakage" in error and "no longer defined" in error and "'cup_a'" in error, error


def test_without_fix_abrasive_wear_the_breakage_fix_is_refused(run_deck):
    deck = HEADER + BOX + materials(1.0, 1e-6) + disk(0.0) + breakage_fix(242) + "run 0\n"
    run = run_deck(deck, expect_ok=False)
    assert "needs exactly one fix abrasive/wear" in run.output + run.log


def test_a_breakage_fix_defined_before_the_wear_fix_is_refused(run_deck):
    # its end_of_step must run after the wear fix's, whose update ends the loadings it reads
    deck = (HEADER + BOX + materials(1.0, 1e-6) + disk(0.0) + breakage_fix(242)
            + "fix wear all abrasive/wear wall walls scale 0\nrun 0\n")
    run = run_deck(deck, expect_ok=False)
    error = next(line for line in (run.output + run.log).splitlines() if "ERROR" in line)
    assert "kernel/breakage" in error and "must be defined after fix abrasive/wear wear" in error, error
