"""The flat deck of a mill: ``decks/in.tadd`` (the default mill's) and ``MESH_DIR/in.tadd``
(``make meshes N_CUPS=N`` writes the deck of its meshes beside them).

The deck is plain LIGGGHTS, top to bottom one commented block per stage, each cup's block
written out for the mill's cups; what varies between runs stays a ``-var`` (an ``index``
default). At run time it includes only the grain presets (``grains/${cupK}.in``, after the
presets' defaults), the sample's placements (``OUT/deck/sample_cupK.in``, written by
``lib/sample.py``), the calibration, the meshes' ``geometry.in`` and the option checks
(``lib/checks.in``). Its loops are where run-time data decide: the generation waves, the
consolidation until the bed rests, the flow tables' sampling window (a divisor of the output
interval's steps) and the 24 bits of a kernel's ID when a preset spreads the kernels.

One atom type per cup (the disk 1, cup k k+1, the walls and plate n_cups+2): the
material lists are written out for the mill, each cup's values from its grain's preset. A
type's values are its grain's, so the numbers equal those of a deck with one type per grain.

:func:`deck` returns the text; :mod:`tadd_post.model.generate` writes it with the other files.
"""

from __future__ import annotations

from typing import List

from . import Model
from .. import seeds
from .generate.checks import _require
from .generate.grains import preset_checks_in
from .generate.options import _doc, _variable, speed_presets
from .generate.outputs import (_split, _tables, manifest_cup_in, manifest_grain_in, manifest_in,
                               out_clean_in, out_refuse_in)
from .generate.text import HEADER, WIDTH, _comment

#: MINSTD's modulus, 2^31 - 1: the kernels' random stream (kernel_draw)
M = 2147483647


def _block(title: str, why: str = "") -> List[str]:
    head = f"# ---- {title} "
    lines = ["", head + "-" * max(4, WIDTH - len(head))]
    return lines + (_comment(why) if why else [])


def _cups_default(model: Model, n: int) -> List[str]:
    first, second = model.cup_grains
    return [first if k <= n / 2 else second for k in range(1, n + 1)]


def _q(text: str) -> str:
    """A command put inside an ``if``: its double quotes become single ones."""
    return text.replace('"', "'")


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


def _checks(model: Model, n: int) -> List[str]:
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
        '${mesh_dir}/in.tadd"']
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
    lines.append('if "${overwrite} == 0" then &')
    lines += [f'  "{_q(ln)}" &' for ln in refuse[:-1]] + [f'  "{_q(refuse[-1])}"']
    lines.append('if "${overwrite} == 1 && ${check_only} == 0" then &')
    lines += [f'  "{ln}" &' for ln in clean[:-1]] + [f'  "{clean[-1]}"']
    lines += ["# -var check_only 1 (tadd-post run, before it starts a run): every option is good; "
              "nothing is run or written",
              'if "${check_only} == 1" then "print \'${deck_file}: every option checked; nothing '
              'run, nothing written (-var check_only 1)\'" "jump SELF deck_end"',
              "# LIGGGHTS handles 'shell mkdir' itself, without -p; /bin/mkdir goes to the "
              "system shell",
              "shell /bin/mkdir -p ${out}/dump ${out}/deck",
              "log ${out}/log.liggghts"]
    return lines


def _pair_matrix(n: int, fix: str, prop: str, gg: str, gd: str, gw: str, other: str,
                 walls: str) -> List[str]:
    """The matrix of a pair property: the disk's row, each cup's, then the walls'."""
    cups = range(1, n + 1)
    rows = [" ".join([walls] + [gd.format(j) for j in cups] + [walls])]
    for i in cups:
        rows.append(" ".join([gd.format(i)] + [gg.format(i) if i == j else other for j in cups]
                             + [gw.format(i)]))
    rows.append(" ".join([walls] + [gw.format(j) for j in cups] + [walls]))
    return ([f"fix {fix} all property/global {prop} peratomtypepair {n + 2} &"]
            + [f"  {r} &" for r in rows[:-1]] + [f"  {rows[-1]}"])


def _per_type(n: int, fix: str, prop: str, grain: str, walls: str) -> str:
    values = [walls] + [grain.format(k) for k in range(1, n + 1)] + [walls]
    return f"fix {fix} all property/global {prop} peratomtype {' '.join(values)}"


def _walls(omega: str) -> List[str]:
    return [f"fix disk  all mesh/surface file ${{mesh_dir}}/${{disk_mesh}} type ${{type_disk}} "
            f"surface_ang_vel origin 0 0 0 axis 0 0 1 omega {omega}",
            "fix walls all wall/gran model hertz tangential history rolling_friction "
            "${rolling_model} mesh n_meshes ${n_wall_meshes} meshes ${wall_meshes} "
            "store_force_contact_stress ${store_contacts}"]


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


def _manifest(model: Model, n: int) -> List[str]:
    out = [ln for ln in manifest_in(model).splitlines() if ln.startswith("print")]
    for k in range(1, n + 1):
        out += [ln.replace("${k}", str(k)) for ln in manifest_cup_in(model).splitlines()
                if ln.startswith("print")]
    grain_rows = [ln for ln in manifest_grain_in(model).splitlines() if ln.startswith("print")]
    for k in range(1, n + 1):
        rows = [_q(r.replace("${grain}", f"${{cup{k}}}")) for r in grain_rows]
        out.append(f'if "${{first_of_grain_cup{k}}} == 1" then '
                   + " ".join(f'"{r}"' for r in rows))
    return out


def _run_deck_line(model: Model) -> str:
    """The shell line that writes OUT/deck/in.tadd: this deck with the run's options as its
    defaults, beside copies of the files it includes (decks/lib/run_deck.py)."""
    names = [o.name for o in model.options.values()
             if o.name not in ("overwrite", "check_only", "deck_dir")]
    pairs = " ".join(f"{name}=${{{name}}}" for name in names)
    return (f"shell python3 ${{deck_dir}}/lib/run_deck.py ${{deck_file}} ${{out}} ${{deck_dir}} "
            f"{pairs}")


def _mill(model: Model, n: int) -> List[str]:
    cups = range(1, n + 1)
    lines = _block("4. The mill: domain, materials of the atom types, walls, per-grain values")
    lines += [
        "atom_style    granular",
        "atom_modify   map array",
        "boundary      f f f",
        "newton        off",
        "communicate   single vel yes",
        "units         si",
        "# x a little longer than y: two processes then split the mill at x = cut_x, between "
        "the cups",
        "processors    * * 1",
        "variable box_half_x equal 0.132+abs(${cut_x})",
        "variable box_xlo    equal ${cut_x}-v_box_half_x",
        "variable box_xhi    equal ${cut_x}+v_box_half_x",
        "region        mill block ${box_xlo} ${box_xhi} -0.13 0.13 -0.002 0.040 units box",
        f"# atom types: the disk 1, the grains of cup k k+1, the cup walls and the cover plate "
        f"{n + 2} (the",
        "# meshes' types bound those in use, as LIGGGHTS wants, whichever cups are empty)",
        "variable type_disk equal 1",
        f"variable type_wall equal {n + 2}",
        f"create_box    {n + 2} mill",
        "neighbor      ${skin} bin",
        "neigh_modify  delay 0",
        "timestep      ${dt}",
        "hard_particles yes    # lets -var youngs go above 1e9 Pa (true stiffness, with a "
        "smaller dt)",
        "soft_particles yes    # and below 5e6 Pa (the speed study, bench/RESULTS.md)",
        "",
        "# Materials. Dynamics take the softened Young's modulus -var youngs, the walls 10x "
        "stiffer;",
        "# the wear law the true modulus of rigidity (shearModulusWear) and, with -var wear_per "
        "time,",
        "# each grain's cap time (capTimeWear); the walls do not wear (0). Grains of two cups "
        "never",
        "# meet (the plate closes the cups): their pair entries are only valid and symmetric "
        "(e 0.5,",
        "# mu 0.4); between walls e 0.5, mu 0.5.",
        "variable E_wall equal 10*${youngs}",
        _per_type(n, "m_E", "youngsModulus", "${{youngs}}", "${E_wall}"),
        _per_type(n, "m_G", "shearModulusWear", "${{G_cup{0}}}", "0"),
        _per_type(n, "m_tau", "capTimeWear", "${{tau_cup{0}}}", "0"),
        _per_type(n, "m_nu", "poissonsRatio", "${{nu_cup{0}}}", "0.3"),
        "# restitution: grain/grain of its cup, grain/disk and grain/cup wall (both the grain's "
        "grain/wall value)"]
    lines += _pair_matrix(n, "m_e", "coefficientRestitution", "${{egg_cup{0}}}",
                          "${{egw_cup{0}}}", "${{egw_cup{0}}}", "0.5", "0.5")
    lines += ["# friction: grain/grain, grain/disk, grain/cup wall of each cup's grain"]
    lines += _pair_matrix(n, "m_mu", "coefficientFriction", "${{mugg_cup{0}}}",
                          "${{mugd_cup{0}}}", "${{mugw_cup{0}}}", "0.4", "0.5")
    lines += ["# rolling resistance, -var rolling_mu for every pair (read when rolling_friction "
              "is cdt or epsd2)"]
    lines += _pair_matrix(n, "m_rf", "coefficientRollingFriction", "${{rolling_mu}}",
                          "${{rolling_mu}}", "${{rolling_mu}}", "${rolling_mu}", "${rolling_mu}")
    lines += [
        "# Rolling resistance: the grains are spheres standing in for kernels that are not; DEM",
        "# practice gives seeds a coefficient of 0.01-0.1, the deck the top of that range",
        "# (validation/flow/README.md: 0.02-0.1 leave the bed circulating, 0.2 jams it); EPSD2",
        "# (Ai et al., Powder Technol. 206:269, 2011) behaves in static and dynamic beds.",
        "pair_style gran model hertz tangential history rolling_friction ${rolling_model}",
        "pair_coeff * *",
        "",
        "# the walls: LIGGGHTS allows one mesh wall fix, so disk, cups and plate share it; it "
        "keeps",
        "# each contact's force for fix abrasive/wear (not in benchmark runs, -var abrasion 0)",
        "fix cups  all mesh/surface file ${mesh_dir}/${cup_mesh} type ${type_wall}",
        "fix plate all mesh/surface file ${mesh_dir}/plate.stl type ${type_wall}"]
    lines += _walls("0")
    lines += [
        "# -var plate plane: the cover plate as LIGGGHTS's analytic plane at the cups' rim, same "
        "material",
        'if "${plate_is_plane} == 1" then &',
        '  "fix plate_plane all wall/gran model hertz tangential history rolling_friction '
        '${rolling_model} primitive type ${type_wall} zplane ${z_plate}"',
        'print "Speed settings (-var speed ${speed}): E ${youngs} Pa, dt ${dt} s, cover plate as '
        'a ${plate}, two-process cut at x = ${cut_x} m, cups ${cup_mesh}, disk ${disk_mesh}"',
        "fix gravity all gravity 9.81 vector 0 0 -1",
        "fix integrate all nve/sphere",
        "",
        "# per-grain quantities of the outputs; a grain's cup is the group its cup's placement "
        "put it in",
        "compute grain_radius all property/atom radius",
        "compute grain_mass   all property/atom mass",
        "variable grain_speed atom sqrt(vx*vx+vy*vy+vz*vz)",
        "variable on_disk atom (z-c_grain_radius)<0",
        "variable near_disk_01mm atom (z-c_grain_radius)<1e-4",
        "variable near_disk_02mm atom (z-c_grain_radius)<2e-4",
        "region nowhere block 1 2 1 2 1 2 units box",
        "variable cup atom 0" + "".join(f"+{k}*gmask(cup{k})" for k in cups)]
    rule = model.mill["cup_angle"]["angle"]
    angle = rule.text(phase="v_cup_phase", k="v_cup", n_cups="${n_cups}")
    lines += [
        f"variable outside atom ((x-${{cup_circle_radius}}*cos({angle}))^2+(y-"
        f"${{cup_circle_radius}}*sin({angle}))^2>${{cup_radius}}^2)||(z>${{cup_gap}}+"
        "${cup_height})",
        "compute vmax      all reduce max v_grain_speed",
        "compute n_outside all reduce sum v_outside",
        "variable lost equal v_n_total-atoms+c_n_outside",
        "variable dump_steps equal round(${dump_every}/${dt})",
        "variable step_now equal step",
        "variable vmax_now equal c_vmax",
        "variable lost_now equal v_lost",
        "",
        "# the run folder: its stages, options (run_info.txt), files and columns (manifest.txt)",
        'print "generation 0" file ${out}/stages.txt']
    lines += _info_prints(model, n)
    lines.append('print "cup_phase_deg ${mesh_cup_phase_deg}" append ${out}/run_info.txt')
    lines += _manifest(model, n)
    return lines


def _cup_fill(model: Model, k: int, n: int) -> List[str]:
    c = f"cup{k}"
    rule = model.mill["cup_angle"]["angle"]
    angle = rule.text(phase="v_cup_phase", k=str(k), n_cups="${n_cups}")
    return [
        f"# cup {k}: its grains in group {c}, at random positions without contacts, from its "
        "seed",
        f"variable cx_{c}   equal ${{cup_circle_radius}}*cos({angle})",
        f"variable cy_{c}   equal ${{cup_circle_radius}}*sin({angle})",
        f"variable rbig_{c} equal v_r_{c}*(1+sqrt(3)*v_cv_{c})^(1/3)",
        f"variable rins_{c} equal ${{cup_radius}}-v_rbig_{c}-0.0005",
        f"variable zlo_{c}  equal ${{cup_gap}}+v_rbig_{c}+0.0005",
        f"variable zhi_{c}  equal ${{cup_gap}}+${{cup_height}}-v_rbig_{c}-0.0005",
        f"group {c} region nowhere",
        f"variable nwave_{c} equal floor(0.3*PI*v_rins_{c}^2*(v_zhi_{c}-v_zlo_{c})/"
        f"(4/3*PI*v_r_{c}^3))",
        f"variable nmax_{c}  equal floor(0.45*PI*${{cup_radius}}^2*${{cup_height}}/"
        f"(4/3*PI*v_r_{c}^3))",
        f'require "${{n_{c}}} <= ${{nmax_{c}}}" "-var {c}: ${{n_{c}}} grains do not fit in a cup '
        f'(at most ${{nmax_{c}}}); lower -var grains or -var sample_mass"',
        f"variable n_first_{c} equal ${{n_{c}}}-(${{n_{c}}}-${{nwave_{c}}})*(${{n_{c}}}>"
        f"${{nwave_{c}}})",
        f"region cup_all{k} cylinder z ${{cx_{c}}} ${{cy_{c}}} ${{cup_radius}} -0.001 "
        "${z_plate} units box",
        f'if "${{n_{c}}} == 0" then "jump SELF placed_{c}"',
        f"region ins_{c} cylinder z ${{cx_{c}}} ${{cy_{c}}} ${{rins_{c}}} ${{zlo_{c}}} "
        f"${{zhi_{c}}} units box",
        *_sample(k, "1", f"${{n_first_{c}}}", "$(atoms+1)", "none"),
        f"label placed_{c}"]


def _sample(k: int, wave: str, count: str, first_id: str, existing: str) -> List[str]:
    c = f"cup{k}"
    f = f"${{out}}/deck/sample_{c}.in"
    return [
        f"shell /bin/rm -f {f}",
        f"shell python3 ${{deck_dir}}/lib/sample.py {f} --cup {k} --wave {wave} --n {count} "
        f"--type {k + 1} --density ${{rho_{c}}} --radius ${{r_{c}}} --spread ${{cv_{c}}} --seed "
        f"${{seed_{c}}} --centre ${{cx_{c}}} ${{cy_{c}}} --radial ${{rins_{c}}} --z ${{zlo_{c}}} "
        f"${{zhi_{c}}} --first-id {first_id} --existing {existing}",
        f'require file {f} "generation: decks/lib/sample.py placed no grains in cup {k} (wave '
        f'{wave}; its ERROR line above says why; it needs python3)"',
        f"include {f}"]


def _generation(model: Model, n: int) -> List[str]:
    cups = range(1, n + 1)
    lines = _block("5. Stage 1: generation of each cup's grains, in waves when a sample is "
                   "larger than one",
                   "decks/lib/sample.py places them (random sequential addition from a stream "
                   "keyed by the cup's seed, on process 0), as single atoms: one seed is one "
                   "sample at any np. A wave fills about 30 % of the insertion volume; 45 % of "
                   "the cup keeps the bed below the plate.")
    lines.append('print "=== Stage 1/4: generation of ${n_total} grains in the cups ==="')
    for k in cups:
        lines += _cup_fill(model, k, n)
    lines += [
        *kernel_values(),
        "dump meshes all mesh/vtk 1 ${out}/dump/mesh_*.vtk vel area disk cups plate",
        'if "${dump_steps} > 0" then &',
        '  "dump grains_vtk all custom/vtk ${dump_steps} ${out}/dump/grains_*.vtk id type v_cup '
        'x y z vx vy vz radius mass" &',
        '  "dump grains_txt all custom ${dump_steps} ${out}/dump/grains_*.txt id type v_cup x y '
        'z vx vy vz radius mass"',
        "thermo_style custom step time atoms c_vmax v_lost",
        "thermo_modify lost ignore norm no",
        "thermo 1000",
        "run 1",
        "undump meshes",
        "# samples larger than one wave: let the grains fall 0.1 s, then top each cup up around "
        "the bed",
        "# (a write_dump of it), numbered after the largest ID",
        "variable n_have equal atoms",
        "variable wave_steps equal round(0.1/${dt})",
        *[f"variable missing_cup{k} equal v_n_cup{k}-count(all,cup_all{k})" for k in cups],
        "variable wave loop 30",
        "variable wave_next equal v_wave+1",
        "label generation_wave",
        '  if "${n_have} >= ${n_total}" then "jump SELF generated"',
        '  print "Generation wave ${wave}: ${n_have} of ${n_total} grains; the next wave after '
        '0.1 s of fall"',
        "  run ${wave_steps}"]
    for k in cups:
        bed = "${out}/deck/bed_wave${wave}.txt"
        lines += [f'  if "${{missing_cup{k}}} <= 0" then "jump SELF refilled_cup{k}"',
                  f'  write_dump all custom {bed} id x y z radius modify format "%d %.17g %.17g '
                  '%.17g %.17g"',
                  *["  " + ln for ln in _sample(k, "${wave_next}", f"${{missing_cup{k}}}", "0",
                                                bed)],
                  f"  label refilled_cup{k}"]
    lines += [
        "  run 1",
        "  next wave",
        "jump SELF generation_wave",
        "label generated",
        'require "${n_have} == ${n_total}" "generation: only ${n_have} of ${n_total} grains '
        'found room in the cups after 30 waves; lower -var grains or -var sample_mass"']
    lines += kernel_draw(n)
    lines += [
        "# every grain as generated: the dumps may fall before the last wave (the generation "
        "panel)",
        'write_dump all custom ${out}/grains_generated.txt id type v_cup x y z radius mass '
        'modify format "%d %d %g %.10g %.10g %.10g %.10g %.10g"',
        "# what the run ran: its deck with its options (OUT/deck/in.tadd, beside the files it "
        "includes)",
        "# and their sha256, with the meshes' and the samples' (provenance.txt)",
        _run_deck_line(model),
        "shell /bin/sh ${deck_dir}/lib/provenance.sh ${out} ${deck_dir} ${deck_file} "
        "${mesh_dir} ${disk_mesh} ${cup_mesh} plate.stl"]
    return lines


def kernel_values() -> List[str]:
    """The per-kernel values' fixes, defined before the first run (tests/decks/test_kernel_draw.py
    runs these lines and those of :func:`kernel_draw`)."""
    return [
        "# the per-kernel modulus and hull fraction fix abrasive/wear reads (0: its type's "
        "value), when a",
        "# cup spreads them; kernelDraw is the scratch of their draw (LIGGGHTS sets a per-atom "
        "value",
        "# only after a run has followed its definition: the generation's run is that)",
        'if "${kernel_spread} == 1" then &',
        '  "fix kernel_G    all property/atom kernelShearModulus scalar yes yes no 0" &',
        '  "fix kernel_hull all property/atom kernelHullFraction scalar yes no no 0" &',
        '  "fix kernel_draw all property/atom kernelDraw scalar no no no 1"']


def kernel_draw(n: int) -> List[str]:
    """Each kernel's modulus and hull fraction drawn, for the cups 1 .. n whose preset spreads
    them."""
    cups = range(1, n + 1)
    lines = [
        "# Each kernel's modulus of rigidity and hull fraction, for the cups whose preset "
        "spreads them:",
        "# lognormal about the cup's value, m exp(s z - s^2/2), s^2 = ln(1 + cv^2), z a "
        "standard normal,",
        "# the hull cut at 1. z from one stream keyed by the run's seed and the kernel's ID, "
        "never by the",
        "# processes: MINSTD (x -> 16807 x mod 2^31 - 1), element 4 id + j of the stream from "
        "x_0 = seed_cup1",
        "# (j = 0, 1 the modulus's Box-Muller pair, 2, 3 the hull's), jumped to by the 24 bits "
        "of the ID",
        "# in exact integer arithmetic in doubles: a kernel has the same values at any np.",
        'if "${kernel_spread} == 0" then "jump SELF kernel_draw_done"',
        "variable kernel_M    equal 2147483647",
        "# the stream's start of each number j: s_j = x_0 16807^j mod M (a b mod M for a, b < M "
        "as",
        "# (a floor(b/2^16) mod M) 2^16 + a (b mod 2^16), each term below 2^48)",
        "variable kernel_s0   equal ${seed_cup1}",
        *[f"variable kernel_s{j}   equal ((${{seed_cup1}}*floor({c}/65536))%${{kernel_M}}*65536+"
          f"${{seed_cup1}}*({c}%65536))%${{kernel_M}}"
          for j, c in ((1, 16807), (2, pow(16807, 2, M)), (3, pow(16807, 3, M)))],
        'require "$(count(all)) < 16777216" "the stream of the kernels takes IDs below 16777216 '
        '(24 bits); this run has $(count(all)) grains"',
        "# y = (16807^4)^id mod M for every kernel, bit b of its ID at a time (16807^(4 2^b) mod M, "
        "worked",
        "# out by the model's generator), in the scratch per-atom value kernelDraw (1 to start "
        "with)",
        "variable kernel_2b index " + " ".join(str(2 ** b) for b in range(24)),
        "variable kernel_pb index " + " ".join(str(pow(16807, 4 * 2 ** b, M)) for b in range(24)),
        "label kernel_bit_step",
        "  variable kernel_factor atom 1+(floor(id/${kernel_2b})%2)*(${kernel_pb}-1)",
        "  variable kernel_step   atom ((f_kernel_draw*floor(v_kernel_factor/65536))%"
        "${kernel_M}*65536+f_kernel_draw*(v_kernel_factor%65536))%${kernel_M}",
        "  set group all property/atom kernelDraw v_kernel_step",
        "  next kernel_2b kernel_pb",
        "jump SELF kernel_bit_step"]
    for j in range(4):
        lines.append(f"variable kernel_u{j}  atom ((${{kernel_s{j}}}*floor(f_kernel_draw/65536))"
                     f"%${{kernel_M}}*65536+${{kernel_s{j}}}*(f_kernel_draw%65536))%${{kernel_M}}"
                     "/${kernel_M}")
    lines += [
        "variable kernel_zG    atom sqrt(-2*ln(v_kernel_u0))*cos(2*PI*v_kernel_u1)",
        "variable kernel_zhull atom sqrt(-2*ln(v_kernel_u2))*cos(2*PI*v_kernel_u3)",
        "# each cup's kernels about its values (a cup of no spread keeps 0, its type's value)"]
    for k in cups:
        c = f"cup{k}"
        lines += [
            f"variable kernel_sG_{c}    equal sqrt(ln(1+v_G_cv_{c}^2))",
            f"variable kernel_shull_{c} equal sqrt(ln(1+v_hull_cv_{c}^2))",
            f"variable kernel_G_{c}     atom v_G_{c}*exp(v_kernel_sG_{c}*v_kernel_zG-"
            f"v_kernel_sG_{c}^2/2)",
            f"variable kernel_hraw_{c}  atom v_hull_{c}*exp(v_kernel_shull_{c}*v_kernel_zhull-"
            f"v_kernel_shull_{c}^2/2)",
            f"variable kernel_hull_{c}  atom v_kernel_hraw_{c}*(v_kernel_hraw_{c}<=1)+"
            f"(v_kernel_hraw_{c}>1)",
            f'if "${{G_cv_{c}}} > 0" then "set group {c} property/atom kernelShearModulus '
            f'v_kernel_G_{c}"',
            f'if "${{hull_cv_{c}}} > 0" then "set group {c} property/atom kernelHullFraction '
            f'v_kernel_hull_{c}"']
    lines += ["unfix kernel_draw", "label kernel_draw_done"]
    return lines


def _consolidation() -> List[str]:
    lines = _block("6. Stage 2: consolidation under gravity on the still disk, until the bed "
                   "rests",
                   "in chunks of 0.05 s, at least min_consolidation, at most max_consolidation; "
                   "spheres on a flat disk would roll on for ever: a light drag (N s/m; time "
                   "constant m/gamma 0.3 s sorghum, 0.07 s millet) settles the bed, removed "
                   "before the spin-up")
    return lines + [
        'print "consolidation ${step_now}" append ${out}/stages.txt',
        'print "=== Stage 2/4: consolidation on the still disk (until every grain is slower '
        'than ${rest_speed} m/s) ==="',
        "variable settle_chunk equal round(0.05/${dt})",
        "variable settle_min   equal round(${min_consolidation}/0.05)",
        "variable settle_max   equal round(${max_consolidation}/0.05)",
        "variable settle loop ${settle_max}",
        "fix settle_drag all viscous ${settle_drag}",
        "thermo_style custom step time atoms c_vmax v_lost",
        "thermo_modify lost ignore norm no",
        "label consolidate",
        "  run ${settle_chunk}",
        '  if "${settle} >= ${settle_min} && ${vmax_now} < ${rest_speed}" then "jump SELF '
        'consolidated"',
        "  next settle",
        "jump SELF consolidate",
        "label consolidated",
        "unfix settle_drag",
        'if "${vmax_now} >= ${rest_speed}" then "print \'WARNING: the bed did not come to rest '
        'in ${max_consolidation} s (fastest grain ${vmax_now} m/s)\'"',
        'print "Consolidated: fastest grain ${vmax_now} m/s, grains lost from cups: ${lost_now}"',
        'write_dump all custom ${out}/grains_consolidated.txt id type v_cup x y z radius mass '
        'modify format "%d %d %g %.10g %.10g %.10g %.10g %.10g"']


def _flow_sampling() -> List[str]:
    return [
        "# when the flow tables (disk_cupK.txt) sample the bed: every touch_every steps (a "
        "third of a",
        "# grain-disk contact or less) over windows of touch_steps (about 10 ms), the largest "
        "divisors of",
        "# the output interval's steps (and of the window) not above 10 ms (1.25e-4 s), so that "
        "every row",
        "# falls on an output time whatever dt is",
        "variable out_full    equal round(${output_every}/${dt})",
        "variable touch_full  equal round(0.01/${dt})",
        "variable window_start equal ${touch_full}*(${touch_full}<=${out_full})+${out_full}*"
        "(${out_full}<${touch_full})",
        "variable window_d loop ${window_start}",
        "label window_divisor",
        "  variable window_try  equal ${window_start}-${window_d}+1",
        "  variable window_rest equal ${out_full}%${window_try}",
        '  if "${window_rest} == 0" then "jump SELF window_found"',
        "  next window_d",
        "jump SELF window_divisor",
        "label window_found",
        "variable touch_steps equal ${window_try}",
        "variable every_start equal floor(1.25e-4/${dt}+1e-9)+(floor(1.25e-4/${dt}+1e-9)<1)",
        "variable every_d loop ${every_start}",
        "label every_divisor",
        "  variable every_try  equal ${every_start}-${every_d}+1",
        "  variable every_rest equal ${touch_steps}%${every_try}",
        '  if "${every_rest} == 0" then "jump SELF every_found"',
        "  next every_d",
        "jump SELF every_divisor",
        "label every_found",
        "variable touch_every  equal ${every_try}",
        "variable touch_repeat equal ${touch_steps}/${touch_every}",
        "variable flow_repeat  equal ${out_full}/${touch_steps}",
        "# fix ave/atom gives its first window's result at the end of the first window that "
        "starts after",
        "# it is defined; the tables start then, so that no row counts a window not sampled",
        "variable touch_m1    equal (floor(step/${touch_steps})+1)*${touch_steps}",
        "variable touch_first equal v_touch_m1+${touch_steps}*((v_touch_m1-${touch_steps}+"
        "${touch_every})<step)",
        "variable flow_start  equal ${touch_first}+(${flow_repeat}-1)*${touch_steps}"]


def _cup_outputs(model: Model, k: int) -> List[str]:
    c = f"cup{k}"
    grain = f"${{{c}}}"
    table = next(o for o in _tables(model) if o.per_cup)
    cols = " ".join(col.name.replace("{k}", str(k)) for col in table.columns
                    if col.name != "TimeStep")
    return [
        f"# cup {k}: % removed (eq 19), grains on the disk, the bed near the disk "
        f"({table.of_cup(k)})",
        f'if "${{first_of_grain_{c}}} == 1" then "group {grain} region nowhere" &',
        f'  "compute removed_{grain} {grain} reduce sum f_wear[1]" &',
        f'  "compute mass_{grain} {grain} reduce sum c_grain_mass" &',
        f'  "variable pct_{grain} equal 100*c_removed_{grain}/(c_mass_{grain}+c_removed_{grain}+'
        '1e-300)"',
        f'if "${{filled_{c}}} == 1" then "group {grain} union {grain} {c}"',
        f"compute removed_{c} {c} reduce sum f_wear[1]",
        f"compute mass_{c}    {c} reduce sum c_grain_mass",
        f"variable pct_{c}    equal 100*c_removed_{c}/(c_mass_{c}+c_removed_{c}+1e-300)",
        f"compute ondisk_{c}  {c} reduce sum v_on_disk",
        f"variable disk_contacts_{c} equal c_ondisk_{c}",
        f"fix touch_{c} {c} ave/atom ${{touch_every}} ${{touch_repeat}} ${{touch_steps}} v_on_disk",
        f"variable touched_{c} atom f_touch_{c}>0",
        f"compute near01_{c}  {c} reduce sum v_near_disk_01mm",
        f"compute near02_{c}  {c} reduce sum v_near_disk_02mm",
        f"compute touched_{c} {c} reduce sum v_touched_{c}",
        f"compute spin_{c}    {c} property/atom omegax omegay omegaz",
        f"variable spin_{c}   atom sqrt(c_spin_{c}[1]^2+c_spin_{c}[2]^2+c_spin_{c}[3]^2)",
        f"compute bed_{c}     {c} reduce ave v_grain_speed v_spin_{c} z",
        f"compute top_{c}     {c} reduce max z",
        f'if "${{n_{c}}} > 0" then "fix flow_{c} all ave/time ${{touch_steps}} ${{flow_repeat}} '
        f'${{flow_steps}} {cols} start ${{flow_start}} file ${{out}}/{table.of_cup(k)}"',
        f'if "${{first_of_grain_{c}}} == 1" then "variable pct_column_{c} string v_pct_{grain}" '
        f'else "variable pct_column_{c} string \'\'"']


def _spin_up(n: int) -> List[str]:
    lines = [
        "# the disk spins up in four equal steps over -var spinup s; the clock starts on a "
        "multiple of",
        "# the output interval: the wait for that is spent first, on the still disk, where the "
        "bed rests",
        "# (a new disk speed needs new wall fixes; a blank run keeps the still disk and its "
        "walls)",
        "label spin_up",
        "variable omega_full equal (1-${blank})*${rpm}*2*PI/60",
        "variable out_steps  equal round(${output_every}/${dt})",
        "variable ramp_steps equal round(${spinup}/${dt}/4)",
        "variable pad equal v_out_steps*ceil((step+4*v_ramp_steps)/v_out_steps)-(step+4*"
        "v_ramp_steps)",
        "run ${pad}"]
    for r in range(1, 5):
        walls = _walls(f"${{omega_ramp{r}}}")
        lines += [f"variable omega_ramp{r} equal v_omega_full*{r}/4",
                  'if "${blank} == 0" then "unfix walls" "unfix disk" &',
                  f'  "{walls[0]}" &', f'  "{walls[1]}"',
                  "run ${ramp_steps}"]
    return lines


def _dehulling(model: Model, n: int) -> List[str]:
    cups = range(1, n + 1)
    tables = {o.file: o for o in _tables(model)}

    def names(file, cup_cols=True, after=True):
        before, block, rest = _split(tables[file])
        words = [c.name for c in before]
        if cup_cols:
            words += [c.name.replace("{k}", str(k)) for k in cups for c in block]
        if after:
            words += [c.name for c in rest]
        return " ".join(words)

    grain_cols = " ".join(f"${{pct_column_cup{k}}}" for k in cups)
    lines = _block("7. Stage 3: fix abrasive/wear, the outputs of the dehulling, the spin-up",
                   "-var abrasion 0 (benchmarks only: bench/bench.py) skips to the spin-up: "
                   "LIGGGHTS alone on the same flow, no wear and no tables; a block of its own "
                   "then ends the run after the dehulling time.")
    lines += [
        'print "spinup ${step_now}" append ${out}/stages.txt',
        'print "=== Stage 3/4: the disk spins up to ${rpm} rpm in ${spinup} s ==="',
        'if "${abrasion} == 0" then "jump SELF spin_up"',
        "# Bran removal on every sliding contact from here on (a real sample is poured in "
        "unharmed); the",
        "# cup wall is a cylinder of radius cup_radius around the grain, the disk and the plate "
        "flat;",
        "# the hull fraction of each atom type: 1 for the disk, each cup's, 1 for the walls; the "
        "cups' groups",
        "# give the loads' histograms per cup",
        "fix wear all abrasive/wear wall walls curvature cups cylinder -${cup_radius} per "
        "${wear_per} scale ${scale_run} &",
        "  cup_groups " + " ".join(f"cup{k}" for k in cups) + " &",
        "  hull 1 " + " ".join(f"${{hull_cup{k}}}" for k in cups) + " 1 &",
        "  endosperm ${endosperm} pair ${wear_pair} every ${wear_every}",
        "# -var breakage 1: fix kernel/breakage on the loadings of fix abrasive/wear, per cup "
        "the grain's",
        "# median fracture energy, its spread and damage coefficient (0: the disk and walls do "
        "not",
        "# break); fragment 0.5: a kernel splits across in two (Srinivas, J Sci Food Agric 26, "
        "1975);",
        "# sieve 0.75: a kernel under three-fourths of a whole one is broken (United States "
        "Standards",
        "# for Rice); upper none: the untruncated lognormal; the seed the run's first cup seed",
        'if "${breakage} == 1" then "fix breakage all kernel/breakage median 0 '
        + " ".join(f"${{E50_cup{k}}}" for k in cups) + " 0 spread 0 "
        + " ".join(f"${{sigmaE_cup{k}}}" for k in cups) + " 0 gamma 0 "
        + " ".join(f"${{gamma_cup{k}}}" for k in cups) + " 0 upper none fragment 0.5 sieve "
        "0.75 seed ${seed_cup1} cup_groups " + " ".join(f"cup{k}" for k in cups) + '"']
    lines += _flow_sampling()
    lines.append("variable flow_steps   equal ${out_full}")
    for k in cups:
        lines += _cup_outputs(model, k)
    lines += [
        "# from here on the grain dumps carry each grain's % of its initial mass removed "
        "(f_wear[4], a",
        "# scalar ParaView colours by: examples/paraview/README.md), removed mass, initial "
        "radius, hull left",
        'if "${dump_steps} > 0" then &',
        '  "undump grains_vtk" "undump grains_txt" &',
        '  "dump grains_vtk all custom/vtk ${dump_steps} ${out}/dump/grains_*.vtk id type v_cup '
        'x y z vx vy vz f_wear[4] radius mass f_wear[1] f_wear[2] f_wear[3]" &',
        '  "dump grains_txt all custom ${dump_steps} ${out}/dump/grains_*.txt id type v_cup x y '
        'z vx vy vz f_wear[4] radius mass f_wear[1] f_wear[2] f_wear[3] f_wear[5]"']
    lines += _spin_up(n)
    lines += _block("8. Stage 4: dehulling at speed for the retention time, with its tables",
                    "the clock starts here (stages.txt, run_info.txt); the tables' columns are "
                    "the model's (docs/options.md, Outputs)")
    lines += [
        "variable dehull_start equal ${step_now}",
        'print "dehulling ${dehull_start}" append ${out}/stages.txt',
        'print "dehull_start_step ${dehull_start}" append ${out}/run_info.txt',
        "variable t_dehull equal (step-${dehull_start})*dt",
        "variable dehull_steps equal round(${retention}/${dt})",
        "thermo_modify lost ignore norm no",
        "thermo ${out_steps}",
        'if "${abrasion} == 0" then "jump SELF benchmark"',
        'print "=== Stage 4/4: dehulling at ${rpm} rpm for ${retention} s ==="',
        "variable retention_experiment equal ${retention}*${wear_speedup}",
        'if "${wear_speedup} > 1" then "print \'    wear accelerated ${wear_speedup}x: '
        '${retention} s simulated stand for ${retention_experiment} s of the experiment (times '
        'in removal.txt, contacts.txt and on screen are simulated; tadd-post reports experiment '
        'time)\'"',
        f"fix removal all ave/time 1 1 ${{out_steps}} {names('removal.txt')} {grain_cols} "
        "file ${out}/removal.txt",
        "variable contact_every equal round(0.001/${dt})",
        "variable contact_repeat equal ${out_steps}/${contact_every}",
        f"fix contacts all ave/time ${{contact_every}} ${{contact_repeat}} ${{out_steps}} "
        f"{names('contacts.txt')} file ${{out}}/contacts.txt",
        "# where the bran goes (kg, all grains, since the spin-up): removed by the disk, the cup "
        "walls",
        "# and the cover plate (f_wear[8], [9], [10]: the walls' meshes in their order) and by "
        "grain-grain",
        "# contacts (f_wear[4]), with the grains' initial mass (with breakage fix "
        "kernel/breakage books it)",
        "compute mass_all all reduce sum c_grain_mass",
        "variable removed_disk   equal f_wear[8]",
        "variable removed_cups   equal f_wear[9]",
        'if "${plate_is_plane} == 0" then "variable removed_plate equal f_wear[10]" else '
        '"variable removed_plate equal 0"',
        "variable removed_grains equal f_wear[4]",
        'if "${breakage} == 1" then "variable mass0_all equal f_breakage[7]" else '
        '"variable mass0_all equal c_mass_all+f_wear[1]"',
        f"fix wear_split all ave/time 1 1 ${{out_steps}} {names('wear_split.txt')} "
        "file ${out}/wear_split.txt"]
    lines += _breakage_outputs(model, n, names("breakage.txt"))
    lines += [
        "# sliding contacts and their mean shear stress tau = |F_t| / (pi a^2), sampled every 1 "
        "ms",
        "variable sliding_contacts equal f_wear[5]",
        "variable shear_stress     equal f_wear[6]",
        f"fix sliding all ave/time ${{contact_every}} ${{contact_repeat}} ${{out_steps}} "
        f"{names('sliding.txt')} file ${{out}}/sliding.txt",
        "# the loads of the contacts (fix abrasive/wear's global array, its doc page: \"the "
        "loads\"): per",
        "# cup and kind of contact (disk, cup walls, cover plate unless plane, grain-grain) the "
        "histograms",
        "# of the normal force, energy, frictional work and loadings, since the spin-up",
        'if "${plate_is_plane} == 0" then &',
        "  \"variable loads_columns string '" + " ".join(f"f_wear[{i}]" for i in range(1, 28))
        + "'\" &",
        "else &",
        "  \"variable loads_columns string '" + " ".join(f"f_wear[{i}]" for i in range(1, 22))
        + "'\"",
        "fix loads all ave/time 1 1 ${out_steps} ${loads_columns} mode vector file "
        "${out}/forces.txt",
        "# progress: simulated seconds of dehulling and % removed of each grain so far",
        f"thermo_style custom step v_t_dehull atoms {grain_cols} f_wear[2] f_wear[5] f_wear[6] "
        "v_lost",
        "thermo_modify lost ignore norm no",
        "run ${dehull_steps}"]
    return lines


def _breakage_outputs(model: Model, n: int, columns: str) -> List[str]:
    o = model.outputs["breakage.txt"]
    lines = ["# breakage.txt (-var breakage 1): fix kernel/breakage's vector (all kernels) and "
             "array (a row",
             "# per cup: broken kernels, fines, fractures, the initial mass, the miller's mass "
             "balance)",
             "variable fines_all     equal f_breakage[4]",
             "variable fines_pct_all equal f_breakage[5]",
             "variable closure_all   equal f_breakage[13]"]
    entries = [("broken", 2), ("broken_pct", 3), ("fines", 4), ("fines_pct", 5),
               ("fractures", 6), ("mass0", 7), ("whole", 8), ("brokens", 9), ("bran", 10),
               ("left", 11), ("left_kernels", 12)]
    for k in range(1, n + 1):
        lines += [f"variable {name}_cup{k} equal f_breakage[{k}][{col}]" for name, col in entries]
    lines.append(f'if "${{breakage}} == 1" then "fix breakage_table all ave/time 1 1 '
                 f'${{out_steps}} {columns} file ${{out}}/{o.file}"')
    return lines


def _end(model: Model, n: int) -> List[str]:
    cups = range(1, n + 1)
    tables = {o.file: o for o in _tables(model)}
    before, block, rest = _split(tables["removal.txt"])
    removal = " ".join([c.name for c in before]
                       + [c.name.replace("{k}", str(k)) for k in cups for c in block]
                       + [c.name for c in rest])
    grain_cols = " ".join(f"${{pct_column_cup{k}}}" for k in cups)
    lines = _block("9. End: the final grain tables and the % removed per cup and per grain")
    lines += [
        'print "end ${step_now}" append ${out}/stages.txt',
        "write_dump all custom ${out}/grains_final.txt id type v_cup x y z radius mass f_wear[1] "
        "f_wear[2] f_wear[3] f_wear[5] &",
        '  modify format "%d %d %g %.10g %.10g %.10g %.10g %.10g %.10g %.10g %.10g %.10g"',
        "# each grain's loads since the spin-up (fix abrasive/wear's columns 6-11: largest "
        "normal force as",
        "# simulated and at its true stiffness, largest normal energy, frictional work, summed "
        "normal",
        "# energy of its loadings and their number)",
        "write_dump all custom ${out}/forces_final.txt id type v_cup f_wear[6] f_wear[7] "
        "f_wear[8] f_wear[9] f_wear[10] f_wear[11] &",
        '  modify format "%d %d %g %.10g %.10g %.10g %.10g %.10g %.10g"',
        'print "=== Done: ${retention} s of dehulling at ${rpm} rpm. % material removed per cup '
        '(eq 19): ==="',
        'if "${wear_speedup} > 1" then "print \'    (wear accelerated ${wear_speedup}x: this '
        'stands for ${retention_experiment} s of the experiment)\'"',
        f"thermo_style custom step {removal} {grain_cols} v_lost",
        "thermo_modify lost ignore norm no",
        "run 0"]
    lines += [f'print "  cup{k} ${{cup{k}}}: ${{pct_cup{k}}} %"' for k in cups]
    lines += [f'if "${{first_of_grain_cup{k}}} == 1" then "variable pct_grain_cup{k} equal '
              f'v_pct_${{cup{k}}}" "print \'  ${{cup{k}}}: ${{pct_grain_cup{k}}} %\'"'
              for k in cups]
    lines += [
        'if "${lost_now} > 0" then "print \'WARNING: ${lost_now} grains were lost from their '
        'cups\'" else "print \'Grains lost from cups: 0\'"',
        'if "${breakage} == 1" then "print \'Kernel breakage since the spin-up: ${fines_pct_all} '
        '% of the sample fines (the breakage function); broken kernels and the mass balance per '
        'cup (whole, brokens, fines, bran, left the mill) in breakage.txt, closing to '
        '${closure_all}\'"',
        'print "Output in ${out}: log.liggghts removal.txt contacts.txt wear_split.txt '
        'sliding.txt forces.txt grains_final.txt forces_final.txt dump/"',
        "jump SELF deck_end"]
    lines += _block("10. Benchmark (-var abrasion 0, bench/bench.py only; never a result)",
                    "the dehulling time with LIGGGHTS alone, after the same spin-up")
    lines += [
        "label benchmark",
        'print "=== Stage 4/4: dehulling at ${rpm} rpm for ${retention} s without abrasion '
        '(benchmark run) ==="',
        "thermo_style custom step v_t_dehull atoms v_lost",
        "thermo_modify lost ignore norm no",
        "run ${dehull_steps}",
        'print "end ${step_now}" append ${out}/stages.txt',
        'print "=== Done: ${retention} s at ${rpm} rpm without abrasion (benchmark run) ==="',
        "label deck_end"]
    return lines


def deck(model: Model, n_cups: int, deck_file: str = "${deck_dir}/in.tadd") -> str:
    """The flat deck of a mill of ``n_cups`` cups; ``deck_file`` is where it lies (the deck
    copies itself from there into each run folder)."""
    here = ("decks/in.tadd" if deck_file.startswith("${deck_dir}") else
            deck_file.replace("${mesh_dir}", "MESH_DIR") + " -var mesh_dir MESH_DIR")
    lines = [
        "# " + "=" * (WIDTH - 2),
        f"# TADD: abrasive dehulling of sorghum and millet in a Tangential Abrasive Dehulling "
        f"Device of {n_cups} cups",
        "# (the experiment of \"Discrete element modelling of the abrasive dehulling process of "
        "sorghum and",
        "# millet\", Tables 1-3). Plain LIGGGHTS, top to bottom one block per stage, each cup's "
        "block",
        "# written out.",
        f"# {HEADER}",
        f"# (postproc/tadd_post/model/flat.py, for the mill of {n_cups} cups).",
        "#",
        "# Run from the repository root (after `make`):",
        f"#   build/liggghts-abrasion -in {here}",
        f"#   mpirun -np 2 build/liggghts-abrasion -in {here} -var retention 30 -var out "
        "runs/r30",
        "# Every option is a -var NAME VALUE (section 0; docs/options.md). Each run folder keeps "
        "the deck",
        "# it ran, OUT/deck/in.tadd: this file with the run's options as its defaults, beside "
        "the files",
        "# it included (lib/run_deck.py), so that",
        "#   build/liggghts-abrasion -in OUT/deck/in.tadd -var out NEW",
        "# reruns it to the same tables at the same np; provenance.txt has the sha256 of each "
        "file.",
        "# " + "=" * (WIDTH - 2),
        "",
        "variable deck_dir  index decks",
        f"variable deck_file index {deck_file}"]
    lines += _options(model, n_cups)
    lines += _checks(model, n_cups)
    lines += _grains(model, n_cups)
    lines += _out_folder(model)
    lines += _mill(model, n_cups)
    lines += _generation(model, n_cups)
    lines += _consolidation()
    lines += _dehulling(model, n_cups)
    lines += _end(model, n_cups)
    return "\n".join(lines) + "\n"


def command_lines(text: str) -> int:
    """The command lines of a deck: non-blank, not comments (a continued line counts each)."""
    return sum(1 for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#"))
