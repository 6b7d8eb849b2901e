"""tadd_post.deck: the deck's options (the model's), presets and geometry, read from the deck's
own files."""
import re
import shutil

import pytest

from tadd_post import deck, model
from tadd_post.errors import FileFormatError, MissingFileError

from pp_paths import REPO as ROOT

DECK = ROOT / "decks" / "in.tadd"


def _number_or_word(text):
    try:
        return float(text)
    except ValueError:
        return text


def test_every_option_of_the_deck_is_documented_with_its_true_default():
    opts = deck.options(DECK)
    # every 'variable NAME index VALUE' of the deck and its includes is an option, but for the
    # flags the deck derives from an option by the name of its value (plate_is_${plate} ...)
    # and where the deck says where it lies (deck_file)
    index_names = set()
    for f in [DECK, ROOT / "decks" / "calibration.in"] + sorted((ROOT / "decks" / "lib").glob("*.in")):
        index_names |= set(re.findall(r"^[ \t]*variable[ \t]+(\w+)[ \t]+index[ \t]+\S+[ \t]*(?:#.*)?$", f.read_text(), re.M))
    flags = {n for n in index_names if re.fullmatch(r"(reading|plate_is|speed_is)_\w+", n)}
    assert flags == {"reading_critical", "reading_energy", "reading_complement", "plate_is_mesh",
                     "plate_is_plane", "speed_is_reference"}
    cups = [f"cup{k}" for k in range(1, model.default().max_cups + 1)]
    assert set(opts) == index_names - flags - {"deck_file"}
    assert cups == list(opts)[:len(cups)]
    assert [opts[c].default for c in cups] == ["sorghum"] * 3 + ["millet"] * 3 + ["empty"] * 6
    # the [default] of each option's meaning is the default the deck really has
    skip = set(cups) | {n for n, o in model.default().options.items() if o.default_from}
    assert {"wear_scale", "hull_preset", "endosperm", "size_spread", "cup_circle_radius", "cup_gap",
            "cup_radius", "cup_height", "n_cups"} == skip - set(cups)
    reference = deck.speed_preset("reference", DECK)
    for name, o in opts.items():
        if name in skip:
            continue
        if name in reference:   # a setting of the speed presets: [fast X, reference Y]
            m = re.fullmatch(r"fast (\S+), reference (\S+)", o.documented_default)
            assert m, (name, o.documented_default)
            assert _number_or_word(m.group(1)) == _number_or_word(o.default), name
            assert _number_or_word(m.group(2)) == _number_or_word(reference[name]), name
        else:
            assert _number_or_word(o.documented_default) == _number_or_word(o.default), name
    assert set(reference) == {"dt", "youngs", "plate", "cut_x", "cup_mesh", "disk_mesh"}
    assert deck.effective_defaults({"speed": "reference"}, DECK)["dt"] == reference["dt"]
    assert deck.effective_defaults({}, DECK)["dt"] == opts["dt"].default
    with pytest.raises(deck.DeckError, match="-var speed turbo: no preset of that name .*known: fast, reference"):
        deck.speed_preset("turbo", DECK)
    assert opts["rpm"].default == "1500" and "rev/min" in opts["rpm"].doc
    assert opts["wear_scale"].source == "calibration.in"
    assert opts["wear_scale"].documented_default == "decks/calibration.in"
    for name in ("hull_preset", "endosperm", "size_spread"):
        assert opts[name].source == "calibration.in"
        assert opts[name].documented_default == "decks/calibration.in"
    # the geometry's defaults are the meshes' (meshes/geometry.in)
    assert float(opts["cup_gap"].default) == deck.geometry().cup_gap
    assert opts["cup_gap"].source == "geometry.in"
    # an option described over two lines keeps both
    assert "stands for T s of the experiment" in opts["wear_speedup"].doc


def _deck_copy(tmp_path):
    shutil.copytree(ROOT / "decks", tmp_path / "decks")
    return tmp_path / "decks" / "in.tadd"


def test_a_default_the_calibration_lacks_is_its_fallback_or_an_error(tmp_path):
    d = _deck_copy(tmp_path)
    cal = d.parent / "calibration.in"
    text = cal.read_text()
    cal.write_text(re.sub(r"^variable size_spread .*$", "", text, flags=re.M))
    opts = deck.options(d)
    assert opts["size_spread"].default == "0"          # the deck's, after calibration.in
    assert opts["size_spread"].source == "in.tadd"
    cal.write_text(re.sub(r"^variable endosperm .*$", "", text, flags=re.M))
    with pytest.raises(deck.DeckError, match="calibration.in does not set endosperm"):
        deck.options(d)


def test_the_geometry_options_take_the_meshes_values(tmp_path):
    other = tmp_path / "geometry.in"
    other.write_text((ROOT / "meshes" / "geometry.in").read_text().replace("equal 0.0005", "equal 0.001"))
    assert deck.defaults(DECK, other)["cup_gap"] == "0.001"
    other.write_text("variable mesh_cup_gap equal 0.001\n")
    with pytest.raises(deck.DeckError, match="mesh_cup_circle_radius, which .*geometry.in does not define"):
        deck.defaults(DECK, other)


def test_grains_are_the_presets_and_a_users_own_preset_is_one(tmp_path):
    assert deck.grains(DECK) == ["millet", "sorghum"]
    d = _deck_copy(tmp_path)
    teff = (d.parent / "grains" / "sorghum.in").read_text().replace("string sorghum", "string teff")
    (d.parent / "grains" / "teff.in").write_text(teff.replace("equal 0.00179", "equal 0.0008"))
    assert deck.grains(d) == ["millet", "sorghum", "teff"]
    p = deck.preset("teff", d)
    assert p["grain_radius"] == 0.0008 and p["grain_name"] == "teff" and p["grain_G"] == 1.0e9
    (d.parent / "grains" / "Teff2.in").write_text(teff)
    with pytest.raises(deck.DeckError, match="Teff2: a grain's name is lower-case"):
        deck.grains(d)


def test_preset_values_are_those_of_the_file():
    p = deck.preset("millet", DECK)
    text = (ROOT / "decks" / "grains" / "millet.in").read_text()
    for key in deck.PRESET_KEYS[1:]:
        m = re.search(rf"^variable\s+{key}\s+equal\s+(\S+)", text, re.M)
        assert p[key] == float(m.group(1)), key
    assert deck.PRESET_KEYS == tuple(k for k, g in model.default().grain_keys.items() if g.required)


def test_a_preset_without_an_optional_key_has_the_decks_default(tmp_path):
    d = _deck_copy(tmp_path)
    g = d.parent / "grains" / "millet.in"
    g.write_text(re.sub(r"^variable grain_tau .*$", "", g.read_text(), flags=re.M))
    assert deck.preset("millet", d)["grain_tau"] == 0.0
    # the deck's default is the same: decks/lib/grain_defaults.in, included before the preset
    assert re.search(r"^variable grain_tau equal 0$", (d.parent / "lib" / "grain_defaults.in")
                     .read_text(), re.M)


def test_a_preset_value_out_of_its_range_is_refused(tmp_path):
    d = _deck_copy(tmp_path)
    g = d.parent / "grains" / "millet.in"
    g.write_text(g.read_text().replace("equal 0.00125", "equal 0.125"))
    with pytest.raises(FileFormatError, match=r"grain_radius 0.125 m is outside 1e-4 to 0.01"):
        deck.preset("millet", d)


def test_a_bad_preset_is_refused_by_name(tmp_path):
    d = _deck_copy(tmp_path)
    with pytest.raises(deck.DeckError, match=r"no preset .*rice\.in for grain 'rice'; known grains: millet, sorghum"):
        deck.preset("rice", d)
    g = d.parent / "grains" / "millet.in"
    g.write_text(g.read_text().replace("equal 1035", "equal heavy"))
    with pytest.raises(FileFormatError, match=r"millet\.in, line \d+: grain_density should be a number, found 'heavy'"):
        deck.preset("millet", d)
    g.write_text("variable grain_name string millet\n")
    with pytest.raises(FileFormatError, match="missing grain_radius, grain_density"):
        deck.preset("millet", d)


def test_geometry_is_read_from_the_geometry_file(tmp_path):
    g = deck.geometry()
    text = (ROOT / "meshes" / "geometry.in").read_text()
    assert g.cup_circle_radius == float(re.search(r"mesh_cup_circle_radius\s+equal\s+(\S+)", text).group(1))
    assert g.n_cups == 6 and g.cup_radius == 0.025 and g.cup_height == 0.035
    # the built meshes carry the geometry they were made with
    assert deck.geometry(ROOT / "build" / "meshes") == g
    other = tmp_path / "geometry.in"
    other.write_text(text.replace("equal 0.0005", "equal 0.001"))
    assert deck.geometry(other).cup_gap == 0.001
    other.write_text(text.replace("variable mesh_cup_gap", "# variable mesh_cup_gap"))
    with pytest.raises(FileFormatError, match="no 'variable mesh_cup_gap equal VALUE' line"):
        deck.geometry(other)
    with pytest.raises(MissingFileError):
        deck.geometry(tmp_path / "nowhere")


def test_the_mass_spread_range_is_the_models_in_python_and_in_the_deck(tmp_path, monkeypatch):
    """grain_mass_cv's range [0, 0.5) is declared once: tadd_post.deck.preset refuses 0.5 as the
    deck does, and the decks' checks (decks/lib/preset_checks.in, and each cup's block of
    decks/in.tadd) are generated from it."""
    from tadd_post.model import generate
    d = _deck_copy(tmp_path)
    g = d.parent / "grains" / "millet.in"
    text = g.read_text()
    assert "grain_mass_cv       equal 0.21" in text
    g.write_text(text.replace("grain_mass_cv       equal 0.21", "grain_mass_cv       equal 0.5"))
    with pytest.raises(FileFormatError, match=re.escape("grain_mass_cv 0.5 is outside [0, 0.5)")):
        deck.preset("millet", d)
    g.write_text(text.replace("grain_mass_cv       equal 0.21", "grain_mass_cv       equal 0.49"))
    assert deck.preset("millet", d)["grain_mass_cv"] == 0.49
    key = model.default().grain_keys["grain_mass_cv"]
    checks = (ROOT / "decks" / "lib" / "preset_checks.in").read_text()
    assert "${grain_mass_cv} >= 0 && ${grain_mass_cv} < 0.5" in checks
    assert checks == generate.preset_checks_in(model.default())
    # the slice checks a preset by that file, the TADD's deck each cup by its lines
    source = (ROOT / "decks" / "dehuller" / "in.slice").read_text()
    assert "include ${deck_dir}/lib/preset_checks.in" in source
    assert "grain_mass_cv} <" not in source
    tadd = (ROOT / "decks" / "in.tadd").read_text()
    check = next(ln for ln in checks.splitlines() if ln.startswith("require"))
    for k in range(1, model.default().n_cups + 1):
        assert check.replace("${grain}", f"${{cup{k}}}") in tadd
    # another range in the model: another check, and Python holds presets to it
    changed = tmp_path / "experiment.toml"
    changed.write_text(model.MODEL.read_text().replace(
        'range = ["0", "0.5"]\nupper_open = true', 'range = ["0", "0.4"]\nupper_open = true', 1))
    assert "${grain_mass_cv} < 0.4" in generate.preset_checks_in(model.load(changed))
    monkeypatch.setenv(model.ENV, str(changed))
    g.write_text(text.replace("grain_mass_cv       equal 0.21", "grain_mass_cv       equal 0.45"))
    with pytest.raises(FileFormatError, match=re.escape("outside [0, 0.4)")):
        deck.preset("millet", d)
    assert key.in_range(0.45) and not key.in_range(0.5)
