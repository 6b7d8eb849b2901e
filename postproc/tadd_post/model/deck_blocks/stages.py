"""The flat deck's running stages: the flow tables' sampling, each cup's outputs, the
spin-up, the dehulling with its tables, breakage's outputs, the end.
Written out by :mod:`tadd_post.model.flat`."""

from __future__ import annotations

from typing import List

from .. import Model
from ..generate.outputs import _split, _tables
from .common import _block, _walls
from .resume import (checkpoint_runs, dehull_start, resume_at_speed, resume_block,
                     resume_join, resume_spun_up, resume_undump)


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
        resume_spun_up(),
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
        *resume_block(),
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
        resume_undump(),
        'if "${dump_steps} > 0" then &',
        '  "dump grains_vtk all custom/vtk ${dump_steps} ${out}/dump/grains_*.vtk id type v_cup '
        'x y z vx vy vz f_wear[4] radius mass f_wear[1] f_wear[2] f_wear[3]" &',
        '  "dump grains_txt all custom ${dump_steps} ${out}/dump/grains_*.txt id type v_cup x y '
        'z vx vy vz f_wear[4] radius mass f_wear[1] f_wear[2] f_wear[3] f_wear[5]"']
    lines += _spin_up(n)
    lines += resume_at_speed()
    lines += _block("8. Stage 4: dehulling at speed for the retention time, with its tables",
                    "the clock starts here (stages.txt, run_info.txt); the tables' columns are "
                    "the model's (docs/options.md, Outputs)")
    lines += [
        *dehull_start(),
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
        *checkpoint_runs()]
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
        "run 0",
        *resume_join()]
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
