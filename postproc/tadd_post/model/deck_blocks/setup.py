"""The flat deck's first stages: the options, the checks, each cup's grains and material
values, the run folder, the run's record (run_info, manifest) and its own deck's copy.
Written out by :mod:`tadd_post.model.flat`."""

from __future__ import annotations

from typing import List

from .. import Model
from ... import seeds
from ..generate.checks import _require
from ..generate.grains import preset_checks_in
from ..generate.options import _doc, _variable, speed_presets
from ..generate.outputs import (MANIFEST_TITLE, manifest_grain_rows, manifest_txt, out_clean_in,
                               out_refuse_in)
from ..generate.text import _comment
from .common import _block, _cups_default, _q
from .resume import resume_checks


def _options(model: Model, n: int) -> List[str]:
    opts = list(model.options.values())
    lines = _block("0. Options", "-var NAME VALUE on the command line wins over each default "
                   "here (LIGGGHTS skips an index variable that is already defined); "
                   "docs/options.md has them all, `tadd-post run --list` lists them.")
    cups = [o for o in opts if o.name.startswith("cup") and o.name[3:].isdigit()]
    grains = _cups_default(model, n)
    lines += _comment(f"cup1 .. cup{n}: {cups[0].meaning}")
    lines += [_variable(f"cup{k}", grains[k - 1]) for k in range(1, n + 1)]
    if n < model.max_cups:
        extra = range(n + 1, model.max_cups + 1)
        lines += [f"# this mill has {n} cups: cup{n + 1} .. cup{model.max_cups} stay empty"]
        lines += [_variable(f"cup{k}", "empty") for k in extra]
        lines.append(f"require one_of {''.join(f'${{cup{k}}}' for k in extra)} "
                     f"{'empty' * len(extra)} \"-var cup{n + 1} .. cup{model.max_cups} must stay "
                     f"empty: this deck is that of a mill of {n} cups; make meshes N_CUPS=... "
                     "writes the deck of a mill of more beside its meshes, MESH_DIR/in.tadd\"")
    plain = [o for o in opts if o not in cups and not o.default_from and not o.speed
             and o.name not in ("speed", "deck_dir")]
    for o in plain:
        lines += [*_comment(_doc(o)), _variable(o.name, o.default)]
    speed = model.options.get("speed")
    if speed is not None:
        presets = speed_presets(model)
        lines += [*_comment(_doc(speed)), _variable("speed", speed.default),
                  _require(speed)[0],
                  "# the preset's values go first, so that a -var of one setting still wins",
                  f"variable speed_is_${{speed}} index 1"]
        for p in presets:
            if p == speed.default:
                continue
            lines.append(f"variable speed_is_{p} index 0")
            sets = [_variable(o.name, o.speed[p]).replace("  ", " ") for o in opts
                    if p in o.speed]
            sets = [" ".join(s.split()) for s in sets]
            lines.append(f'if "${{speed_is_{p}}} == 1" then &')
            lines += [f'  "{s}" &' for s in sets[:-1]] + [f'  "{sets[-1]}"']
        for o in opts:
            if o.speed:
                lines += [*_comment(_doc(o) + f" [{o.default_text()}]"),
                          _variable(o.name, o.default)]
    calibrated = [o for o in opts if o.default_from == "calibration"]
    if calibrated:
        lines += _comment("the abrasive's calibration (tadd-post calibrate rewrites it): "
                            + ", ".join(o.name for o in calibrated) + "; -var on the command "
                            "line overrides each; the defaults of a calibration that lacks one:")
        lines.append("include ${deck_dir}/calibration.in")
        lines += [_variable(o.name, o.fallback) for o in calibrated if o.fallback is not None]
    return lines


def _checks(model: Model, n: int, manifest: str = "${deck_dir}/manifest.txt") -> List[str]:
    lines = _block("1. Checks: a bad option stops the run before anything is written",
                   "(decks/lib/checks.in, generated from the model: '-var NAME must be ..., "
                   "got VALUE')")
    lines += [
        "include ${deck_dir}/lib/checks.in",
        "# fix kernel/breakage takes the loadings as they are: wear_speedup accelerates the "
        "removal only",
        'require "${breakage} == 0 || ${wear_speedup} == 1" "-var breakage 1 needs -var '
        'wear_speedup 1, got ${wear_speedup}: the loadings that break the kernels are not '
        'accelerated with the wear"',
        "# what the options imply",
        'if "${rolling_mu} == 0" then "variable rolling_model string off" '
        'else "variable rolling_model string ${rolling_friction}"',
        "variable reading_${damping_reading} index 1",
        "variable reading_critical   index 0",
        "variable reading_energy     index 0",
        "variable reading_complement index 0",
        "variable scale_run equal ${wear_scale}*${wear_speedup}",
        "variable plate_is_${plate} index 1",
        "variable plate_is_mesh  index 0",
        "variable plate_is_plane index 0",
        "# the wall fix keeps each contact's force only for fix abrasive/wear",
        'if "${plate_is_plane} == 1" then "variable wall_meshes string \'disk cups\'" '
        '"variable n_wall_meshes equal 2" else "variable wall_meshes string \'disk cups plate\'" '
        '"variable n_wall_meshes equal 3"',
        'if "${abrasion} == 0" then "variable store_contacts string no" '
        'else "variable store_contacts string yes"',
        'require file ${mesh_dir}/${disk_mesh} "-var disk_mesh ${disk_mesh}: no mesh '
        '${mesh_dir}/${disk_mesh}: run make meshes, or set -var mesh_dir"',
        'require file ${mesh_dir}/${cup_mesh} "-var cup_mesh ${cup_mesh}: no mesh '
        '${mesh_dir}/${cup_mesh}: run make meshes, or set -var mesh_dir"',
        "# the mill's geometry is that of its meshes (make meshes writes it beside them); a "
        "-var cup_... is only checked against it",
        'require file ${mesh_dir}/geometry.in "no ${mesh_dir}/geometry.in: run make meshes, or '
        'set -var mesh_dir to a folder that make meshes built"',
        "include ${mesh_dir}/geometry.in",
        f'require "${{mesh_n_cups}} == {n}" "this deck is that of a mill of {n} cups; the meshes '
        'in ${mesh_dir} have ${mesh_n_cups}: run the deck that make meshes wrote beside them, '
        '${mesh_dir}/in.tadd"',
        f'require file {manifest} "no {manifest} (the files and columns of a run folder of '
        'this mill, from the model): run make model, or make meshes for a deck beside meshes"']
    for o in model.options.values():
        if o.default_from == "meshes":
            m, name = o.mesh, o.name
            lines.append(_variable(name, f"${{{m}}}"))
            flag = name.upper()
            lines.append(f'require "${{{name}}} == ${{{m}}}" "-var {name} ${{{name}}}'
                         f'{" m" if o.unit == "m" else ""}: the meshes in ${{mesh_dir}} have '
                         f'${{{m}}}{" m" if o.unit == "m" else " cups"}; build others with make '
                         f'meshes {flag}=${{{name}}}"')
    rule = model.mill["cup_angle"]["angle"]
    lines += ["# cup 1's angle from +x, rad, that of the meshes; cup k's: "
              + rule.text(phase="v_cup_phase", k="k", n_cups="n_cups"),
              "variable cup_phase equal ${mesh_cup_phase_deg}*PI/180",
              "variable z_plate equal ${cup_gap}+${cup_height}",
              "# the random seeds of generation: one prime per cup for each replicate -var seed "
              "(postproc/tadd_post/seeds.py)",
              f'require "${{seed}} >= 1 && ${{seed}} <= {seeds.REPLICATES}" "-var seed must be '
              f'a replicate number 1..{seeds.REPLICATES}, got ${{seed}}"']
    table = seeds.insertion_seeds(model.max_cups)
    for k in range(1, n + 1):
        terms = "+".join(f"(${{seed}}=={r})*{table[r][k - 1]}" for r in sorted(table))
        lines.append(f"variable seed_cup{k} equal {terms}")
    return lines


def _cup_grain(model: Model, k: int) -> List[str]:
    """Cup k's preset, material values, grain count and whether it is its grain's first."""
    c = f"cup{k}"
    grain = f"${{{c}}}"
    preset = f"${{deck_dir}}/grains/{grain}.in"
    # the ranges of a preset's keys (the model's, as tadd_post.deck.preset holds them)
    checks = [ln.replace("${grain}", grain) for ln in preset_checks_in(model).splitlines()
              if ln.startswith("require")]
    return [
        f"# cup {k}",
        f'require file {preset} "-var {c}: unknown grain {grain}: there is no preset {preset} '
        '(sorghum, millet, empty, or a preset of your own)"',
        "include ${deck_dir}/lib/grain_defaults.in",
        f"include {preset}",
        f"variable r_{c}      equal ${{grain_radius}}",
        f"variable rho_{c}    equal ${{grain_density}}",
        f"variable nu_{c}     equal ${{grain_poisson}}",
        f"variable mugg_{c}   equal ${{grain_mu_grain}}",
        f'if "${{wall_friction}} > 0" then "variable mugw_{c} equal ${{wall_friction}}" '
        f'else "variable mugw_{c} equal ${{grain_mu_wall}}"',
        f'if "${{disk_friction}} > 0" then "variable mugd_{c} equal ${{disk_friction}}" '
        f'else "variable mugd_{c} equal ${{grain_mu_disk}}"',
        f'require "${{hull_preset}} == 0 || ${{grain_count}} == 0 || (${{grain_hull}} > 0 && '
        f'${{grain_hull}} <= 1)" "-var hull_preset 1 (the default of decks/calibration.in): the '
        f'preset {preset} of {c} gives no grain_hull in (0, 1] (got ${{grain_hull}}); add its '
        'hull fraction, or run with -var hull_preset 0"',
        f'if "${{hull_preset}} == 1 && ${{grain_count}} > 0" then "variable hull_{c} equal '
        f'${{grain_hull}}" else "variable hull_{c} equal ${{hull}}"',
        f"variable tau_{c}    equal ${{grain_tau}}",
        f"variable cv_{c}     equal ${{grain_mass_cv}}*${{size_spread}}",
        *checks,
        f'require "${{breakage}} == 0 || ${{grain_count}} == 0 || ${{fracture_energy}} > 0 || '
        f'${{grain_fracture_energy}} > 0" "-var breakage 1: grain {grain} of {c} has no fracture '
        f'energy (grain_fracture_energy ${{grain_fracture_energy}} in {preset}); give its preset '
        'one, or -var fracture_energy E (J/kg)"',
        f'require "${{breakage}} == 0 || ${{grain_count}} == 0 || ${{grain_damage_gamma}} > 0" '
        f'"-var breakage 1: grain {grain} of {c} has no damage coefficient (grain_damage_gamma '
        f'${{grain_damage_gamma}} in {preset}); give its preset one '
        '(data/grains/kernel_damage.csv)"',
        f'if "${{fracture_energy}} > 0" then "variable E50_{c} equal ${{fracture_energy}}" '
        f'else "variable E50_{c} equal ${{grain_fracture_energy}}"',
        f"variable sigmaE_{c} equal ${{grain_fracture_sigma}}",
        f"variable gamma_{c}  equal ${{grain_damage_gamma}}",
        f'if "${{shear_modulus}} > 0" then "variable G_{c} equal ${{shear_modulus}}" '
        f'elif "${{grain_G_fitted}} > 0" "variable G_{c} equal ${{grain_G_fitted}}" '
        f'else "variable G_{c} equal ${{grain_G}}"',
        *[f'require "${{{key}}} >= 0 && ${{{key}}} < 1" "the preset {preset} of {c} gives {key} '
          f'${{{key}}}; it must be in [0, 1) (standard deviation / mean of the {what} between '
          'kernels; 0 = all equal)"'
          for key, what in (("grain_G_cv", "modulus of rigidity"),
                            ("grain_hull_cv", "hull fraction"))],
        f"variable G_cv_{c}    equal ${{grain_G_cv}}",
        f"variable hull_cv_{c} equal ${{grain_hull_cv}}*${{hull_preset}}",
        f"variable spread_{c}  equal (${{grain_count}}>0)*((${{grain_G_cv}}>0)+"
        f"(${{grain_hull_cv}}*${{hull_preset}}>0)>0)",
        f"variable egg_{c}    equal ${{reading_critical}}*exp(-PI*${{grain_zeta_grain}}/"
        f"sqrt(1-${{grain_zeta_grain}}^2))+${{reading_energy}}*sqrt(1-${{grain_zeta_grain}})+"
        f"${{reading_complement}}*(1-${{grain_zeta_grain}})",
        f"variable egw_{c}    equal ${{reading_critical}}*exp(-PI*${{grain_zeta_wall}}/"
        f"sqrt(1-${{grain_zeta_wall}}^2))+${{reading_energy}}*sqrt(1-${{grain_zeta_wall}})+"
        f"${{reading_complement}}*(1-${{grain_zeta_wall}})",
        f"variable grain_mass_{c} equal ${{grain_density}}*4/3*PI*${{grain_radius}}^3",
        f'if "${{grain_count}} > 0 && ${{sample_mass}} > 0" then "variable n_{c} equal '
        f'round(${{sample_mass}}*1e-3/v_grain_mass_{c})" elif "${{grain_count}} > 0 && '
        f'${{grains}} > 0" "variable n_{c} equal ${{grains}}" else "variable n_{c} equal '
        '${grain_count}"',
        "# the first cup of each grain makes the grain's pooled outputs",
        f"variable first_cup_of_{grain} index {k}",
        f"variable first_of_grain_{c} equal (v_first_cup_of_{grain}=={k})*(${{grain_count}}>0)",
        f"variable filled_{c} equal ${{grain_count}}>0"]


def _grains(model: Model, n: int) -> List[str]:
    lines = _block("2. The grains of each cup: its preset (decks/grains), its material values",
                   "Each cup is an atom type of its own (cup k k+1, between the disk's and "
                   "the walls'): a preset's keys the preset lacks take the defaults of "
                   "decks/lib/grain_defaults.in, so that no other cup's value lingers.")
    for k in range(1, n + 1):
        lines += _cup_grain(model, k)
    cups = range(1, n + 1)
    lines += [
        "# the grains of all cups, and whether a cup spreads G or the hull between kernels",
        "variable n_total equal " + "+".join(f"v_n_cup{k}" for k in cups),
        "variable kernel_spread equal (" + "+".join(f"v_spread_cup{k}" for k in cups) + ")>0",
        f'require "${{n_total}} > 0" "all {n} cups are empty: set -var cupK sorghum or millet"']
    return lines


def _out_folder(model: Model) -> List[str]:
    lines = _block("3. The run folder -var out: never over a previous run, nor mixed with one",
                   "-var overwrite 1 replaces it: its outputs are deleted first.")
    refuse = [ln for ln in out_refuse_in(model).splitlines() if ln.startswith("require")]
    clean = [ln for ln in out_clean_in(model).splitlines() if ln.startswith("shell")]
    lines.append('if "${overwrite} == 0 && ${resume} == 0" then &')
    lines += [f'  "{_q(ln)}" &' for ln in refuse[:-1]] + [f'  "{_q(refuse[-1])}"']
    lines.append('if "${overwrite} == 1 && ${check_only} == 0" then &')
    lines += [f'  "{ln}" &' for ln in clean[:-1]] + [f'  "{clean[-1]}"']
    lines += resume_checks()
    lines += ["# -var check_only 1 (tadd-post run, before it starts a run): every option is good; "
              "nothing is run or written",
              'if "${check_only} == 1" then "print \'${deck_file}: every option checked; nothing '
              'run, nothing written (-var check_only 1)\'" "jump SELF deck_end"',
              "# LIGGGHTS handles 'shell mkdir' itself, without -p; /bin/mkdir goes to the "
              "system shell",
              "shell /bin/mkdir -p ${out}/dump ${out}/deck",
              "# a resumed run's log goes on from the stopped run's",
              'if "${resume} == 1" then "log ${out}/log.liggghts append" else '
              '"log ${out}/log.liggghts"']
    return lines


def _info_prints(model: Model, n: int) -> List[str]:
    out = ['print "# TADD run: options of decks/in.tadd" file ${out}/run_info.txt']
    for k in range(1, n + 1):
        for d in model.outputs["run_info.txt"].per_cup_keys:
            key = d["key"].replace("{k}", str(k))
            if "equal" in d:
                value = "${" + d["equal"].replace("${k}", str(k))[2:] + "}"
            else:
                value = d["value"].replace("${grain}", f"${{cup{k}}}")
            out.append(f'print "{key} {value}" append ${{out}}/run_info.txt')
    for o in model.options.values():
        if o.run_info:
            out.append(f'print "{o.info_key} {o.info_value}" append ${{out}}/run_info.txt')
    return out


def manifest_file(deck_file: str) -> str:
    """Where a deck finds its mill's manifest.txt (the model's, :func:`manifest_txt`): beside
    the deck, ``${deck_dir}/manifest.txt`` for decks/in.tadd, ``${mesh_dir}/manifest.txt`` for the
    deck make meshes writes beside its meshes."""
    folder = deck_file.rpartition("/")[0]
    return f"{folder}/manifest.txt" if folder else "manifest.txt"


def _manifest(model: Model, n: int, manifest: str) -> List[str]:
    """The run folder's manifest.txt: its first line, the mill's rows (known before the run,
    beside the deck under a head of comments), then a row for each grain's pooled columns,
    written by the grain's first cup (the cups' grains vary)."""
    head = next(i for i, ln in enumerate(manifest_txt(model, n).splitlines())
                if not ln.startswith("#"))
    out = [*_comment("manifest.txt: its first line, the mill's files and columns (the model's, "
                     "beside this deck, after its head), then the columns of each grain in the "
                     "cups"),
           f'print "{MANIFEST_TITLE}" file ${{out}}/manifest.txt screen no',
           f"shell tail -n +{head + 1} {manifest} >> ${{out}}/manifest.txt"]
    rows = manifest_grain_rows(model)
    for k in range(1, n + 1):
        grain = f"${{cup{k}}}"
        prints = [f"print '{r.replace('{grain}', grain)}' append ${{out}}/manifest.txt screen no"
                  for r in rows]
        out.append(f'if "${{first_of_grain_cup{k}}} == 1" then '
                   + " ".join(f'"{p}"' for p in prints))
    return out


def _run_deck_line(model: Model) -> str:
    """The shell line that writes OUT/deck/in.tadd: this deck with the run's options as its
    defaults, beside copies of the files it includes (decks/lib/run_deck.py)."""
    names = [o.name for o in model.options.values()
             if o.name not in ("overwrite", "check_only", "deck_dir")]
    pairs = " ".join(f"{name}=${{{name}}}" for name in names)
    return (f"shell python3 ${{deck_dir}}/lib/run_deck.py ${{deck_file}} ${{out}} ${{deck_dir}} "
            f"{pairs}")
