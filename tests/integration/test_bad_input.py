"""Every malformed fix abrasive/wear line stops LIGGGHTS with an error naming the fix and the word."""
import pytest

from liggghts_runner import HEADER, MATERIALS

#: every test here runs LIGGGHTS (make test-fast leaves them out)
pytestmark = pytest.mark.liggghts

def base(store="store_force_contact_stress yes"):
    return (HEADER + "region box block -0.05 0.05 -0.05 0.05 -0.01 0.02 units box\ncreate_box 2 box\n"
        + MATERIALS
        + "fix disk all mesh/surface file plate.stl type 2 surface_ang_vel origin 0 0 0 axis 0 0 1 omega 157\n"
        + "fix lid all mesh/surface file plate.stl type 2\n"      # a mesh outside the walls
        + "fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes disk "
        + store + "\n"
        + "fix gravi all gravity 9.81 vector 0 0 -1\n"
        + "create_atoms 1 single 0.02 0 0.00178 units box\nset atom 1 diameter 0.00358 density 1265\n")


BASE = base()

GOOD = "fix wear all abrasive/wear wall walls shear_modulus 1e9 1e9"

CASES = [
    ("fix wear all abrasive/wear", "wall"),
    ("fix wear all abrasive/wear wall shear_modulus 1e9 1e9", "wall"),
    ("fix wear all abrasive/wear wall nowall shear_modulus 1e9 1e9", "nowall"),
    ("fix wear all abrasive/wear wall gravi shear_modulus 1e9 1e9", "gravi"),
    ("fix wear all abrasive/wear wall walls", "shear_modulus"),
    ("fix wear all abrasive/wear wall walls shear_modulus", "shear_modulus"),
    ("fix wear all abrasive/wear wall walls shear_modulus 1e9", "2 values"),
    ("fix wear all abrasive/wear wall walls shear_modulus 1e9 1e9 1e9", "3"),
    ("fix wear all abrasive/wear wall walls shear_modulus 0 1e9", "'0'"),
    ("fix wear all abrasive/wear wall walls shear_modulus -1e9 1e9", "-1e9"),
    ("fix wear all abrasive/wear wall walls shear_modulus soft 1e9", "soft"),
    (GOOD + " colour red", "colour"),
    (GOOD + " model", "model"),
    (GOOD + " model hertz", "hertz"),
    (GOOD + " model archard", "archard"),
    (GOOD + " model archard 1e-3", "archard"),
    (GOOD + " model archard 0 1e8", "'0'"),
    (GOOD + " model archard 1e-3 -5", "-5"),
    (GOOD + " per", "per"),
    (GOOD + " model archard 1e-3 1e8 per step", "step"),
    (GOOD + " per minute", "minute"),
    (GOOD + " curvature cups -0.025", "cups"),
    (GOOD + " curvature lid -0.025", "lid"),
    (GOOD + " curvature disk", "curvature"),
    (GOOD + " curvature disk 0", "'0'"),
    (GOOD + " pair maybe", "maybe"),
    (GOOD + " hull 0", "hull"),
    (GOOD + " hull 1.5", "1.5"),
    (GOOD + " hull", "hull"),
    (GOOD + " endosperm -1", "-1"),
    (GOOD + " scale -0.1", "-0.1"),
    (GOOD + " scale lots", "lots"),
    (GOOD + " min_radius 0", "min_radius"),
    (GOOD + " min_radius 1", "min_radius"),
    (GOOD + " every 0", "every"),
    (GOOD + " every 2.5", "2.5"),
    (GOOD + " wall walls", "wall"),
    (GOOD + " cup_groups", "cup_groups"),
    (GOOD + " cup_groups all cup_nowhere", "cup_nowhere"),
]


@pytest.mark.parametrize("line,word", CASES)
def test_bad_fix_line_is_refused(run_deck, line, word):
    run = run_deck(BASE + line + "\nrun 10\n", expect_ok=False)
    text = run.log + run.output
    assert run.returncode != 0, f"accepted: {line}"
    errors = [l for l in text.splitlines() if "ERROR" in l]
    assert errors, f"no ERROR line for: {line}\n{text[-1500:]}"
    assert "abrasive/wear" in errors[0], errors[0]
    assert word in errors[0], errors[0]
    assert "Signal" not in text and "Segmentation" not in text


def test_a_cup_group_deleted_before_the_run_is_refused_by_name(run_deck):
    # the cups' bitmasks are taken at each run's start: a group gone by then is named
    run = run_deck(BASE + "group cup_a type 1\n" + GOOD + " cup_groups cup_a\ngroup cup_a delete\nrun 10\n",
                   expect_ok=False)
    assert run.returncode != 0
    error = [l for l in (run.log + run.output).splitlines() if "ERROR" in l][0]
    assert "abrasive/wear" in error and "no longer defined" in error and "'cup_a'" in error, error


def test_wall_without_stored_contacts_is_refused(run_deck):
    run = run_deck(base(store="") + GOOD + "\nrun 10\n", expect_ok=False)
    assert run.returncode != 0
    error = [l for l in run.log.splitlines() if "ERROR" in l][0]
    assert "abrasive/wear" in error and "store_force_contact_stress" in error and "'walls'" in error


def test_good_line_runs(run_deck):
    # the base of all cases above is sound: only the fix line makes them fail
    run = run_deck(BASE + GOOD + " model archard 1e-3 1e8 per distance curvature disk -0.5 pair no "
                   "hull 0.1 endosperm 0.5 scale 2 min_radius 0.8 every 3\nrun 10\n")
    assert run.returncode == 0


def test_grain_larger_than_concave_wall_is_refused(run_deck):
    run = run_deck(BASE + GOOD + " curvature disk -0.001\nrun 10\n", expect_ok=False)
    assert run.returncode != 0
    assert "abrasive/wear" in run.log and "smaller than a grain" in run.log


def test_pair_yes_needs_granular_pair_style(run_deck):
    text = BASE.replace("pair_style gran model hertz tangential history\npair_coeff * *\n", "")
    run = run_deck(text + GOOD + "\nrun 10\n", expect_ok=False)
    assert run.returncode != 0
    assert "abrasive/wear" in run.log and "pair" in run.log


def test_pair_yes_without_an_atom_map_is_refused(run_deck):
    # contacts are stored by partner ID; without a map every partner would be unknown and
    # grain-grain removal would silently be zero
    text = BASE.replace("atom_modify map array\n", "")
    assert "atom_modify" not in text
    run = run_deck(text + GOOD + "\nrun 10\n", expect_ok=False)
    assert run.returncode != 0
    error = [l for l in run.log.splitlines() if "ERROR" in l][0]
    assert "abrasive/wear" in error and "atom_modify map" in error
    # pair no needs no map
    assert run_deck(text + GOOD + " pair no\nrun 10\n").returncode == 0


MATERIAL_G = ("fix mG all property/global shearModulusWear peratomtype 1e9 0\n"
              "fix mT all property/global capTimeWear peratomtype 1e-5 0\n")
NO_MODULUS = "fix wear all abrasive/wear wall walls"

MORE_CASES = [
    (BASE + NO_MODULUS, "shearModulusWear"),                                  # no modulus at all
    (BASE + "fix mG all property/global shearModulusWear peratomtype -1e9 0\n" + NO_MODULUS, "-1e+09"),
    (BASE + "fix mG all property/global shearModulusWear peratomtype 0 1e9\n" + NO_MODULUS, "type 1"),
    (BASE + GOOD + " per time", "capTimeWear"),
    (BASE + "fix mT all property/global capTimeWear peratomtype -1 0\n" + GOOD + " per time", "capTimeWear"),
    (BASE + GOOD + " per time 0", "'0'"),
    (BASE + GOOD + " per time fast", "fast"),
    (BASE + GOOD + " per time 1e-5 1e-5 1e-5", "3"),
    (BASE + GOOD + " per time 0 1e-5", "type 1"),
    (BASE + GOOD + " per time -1e-5 1e-5", "-1e-5"),
    (BASE + GOOD + " model archard 1e-3 1e8 per time 1e-5", "time"),
    (BASE + GOOD + " curvature disk cylinder", "cylinder"),
    (BASE + GOOD + " curvature disk cylinder 0", "'0'"),
    (BASE + GOOD + " hull 0.1 0.2 0.3", "3"),
    (BASE + GOOD + " hull 0.1 2", "'2'"),
]


@pytest.mark.parametrize("text,word", MORE_CASES)
def test_bad_materials_and_modes_are_refused(run_deck, text, word):
    run = run_deck(text + "\nrun 10\n", expect_ok=False)
    assert run.returncode != 0
    errors = [l for l in (run.log + run.output).splitlines() if "ERROR" in l]
    assert errors and "abrasive/wear" in errors[0] and word in errors[0], errors[:1]


def test_modulus_and_cap_time_from_the_material_equal_the_fix_line(run_deck):
    deck = ("thermo_style custom step f_wear[1]\nthermo_modify format float %.17g\nrun 200\n")
    line = run_deck(BASE + GOOD + " curvature disk cylinder -0.5 hull 0.5 0.5 per time 1e-5\n" + deck).last("wear[1]")
    material = run_deck(BASE + MATERIAL_G + NO_MODULUS + " curvature disk cylinder -0.5 hull 0.5 0.5 per time\n"
                        + deck).last("wear[1]")
    assert line > 0
    assert material == line
