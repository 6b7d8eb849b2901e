"""The flat deck's mill and filling: domain, materials and walls, each cup's fill and sample,
the generation waves, the kernels' values and draw, the consolidation until the bed rests.
Written out by :mod:`tadd_post.model.flat`."""

from __future__ import annotations

from typing import List

from .. import Model
from .common import M, _block, _pair_matrix, _per_type, _walls
from .resume import resume_box, resume_jump
from .setup import _info_prints, _manifest, _run_deck_line


def _mill(model: Model, n: int, manifest: str = "${deck_dir}/manifest.txt") -> List[str]:
    """The mill's stage; ``manifest`` is where the deck finds its mill's manifest.txt."""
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
        resume_box(n),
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
        *resume_jump(),
        "",
        "# the run folder: its stages, options (run_info.txt), files and columns (manifest.txt)",
        'print "generation 0" file ${out}/stages.txt']
    lines += _info_prints(model, n)
    lines.append('print "cup_phase_deg ${mesh_cup_phase_deg}" append ${out}/run_info.txt')
    lines += _manifest(model, n, manifest)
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
        "# the progress lines are the generation's (thermo_style above)",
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
