"""The flat deck's checkpoints and resume: ``-var checkpoint_every S`` writes a restart of the
dehulling every S s of retention into ``OUT/restart/``; ``-var resume 1`` goes on with the
stopped run in ``-var out`` from the newest of them.

Debian's LIGGGHTS 3.8.0 keeps in a restart file the grains (with the per-grain state of fix
abrasive/wear and fix kernel/breakage, the fix property/atom values and the contact
histories), their groups, the box, the atom types and the step; it loses the time step, the
neighbour settings, every fix, compute and variable (a fix defined anew under its old ID and
style takes its state back), and fix ave/time has no ``append``. So a resumed run reads the
restart where a new one creates its box, defines the materials, pair style, cups, plate and
fixes as a new run does, in the same order, skips generation, consolidation and spin-up (the
disk's walls are defined at full speed where the last ramp defined them; the disk is a still
mesh with a surface velocity, so there is no angle to carry), writes its tables into
``OUT/restart/part/`` and joins them to the stopped run's at its end
(``decks/lib/resume_tables.py``).

Each checkpoint ends a ``run`` of the dehulling, and each run's setup re-sorts and
re-neighbours the grains; a resumed run's first setup does the same at the same step, so a
stopped and resumed run ends with the tables of the same run not stopped (with the same
``checkpoint_every``). Written out by :mod:`tadd_post.model.flat` and the stages' blocks.
"""

from __future__ import annotations

from typing import List

from .common import _block, _walls

#: the folder of the checkpoints, in the run folder
RESTART = "${out}/restart"


def resume_checks() -> List[str]:
    """Section 3's checks of the two options, before ``check_only`` stops a checking run: a
    checkpoint on an output time, a resume of a run folder that holds a checkpoint."""
    return [
        "# -var checkpoint_every S: a checkpoint every S s of retention, on an output time; -var "
        "resume 1:",
        "# the run in -var out goes on from its newest checkpoint (the resume block, section 7)",
        "variable checkpoint_steps equal round(${checkpoint_every}/${dt})",
        "variable checkpoint_rest  equal ${checkpoint_steps}%round(${output_every}/${dt})",
        'require "${checkpoint_every} == 0 || (${checkpoint_steps} > 0 && ${checkpoint_rest} == '
        '0)" "-var checkpoint_every must be 0 or a whole number of output intervals (-var '
        'output_every ${output_every} s), got ${checkpoint_every}"',
        'require "${checkpoint_every} == 0 || ${abrasion} == 1" "-var checkpoint_every '
        '${checkpoint_every}: the checkpoints are of the dehulling with fix abrasive/wear, -var '
        'abrasion 0 writes none"',
        'require "${resume} == 0 || (${overwrite} == 0 && ${abrasion} == 1)" "-var resume 1 goes '
        'on with the dehulling of the run in ${out}: it takes neither -var overwrite 1 nor -var '
        'abrasion 0"',
        'if "${resume} == 1" then &',
        f"  \"require file {RESTART}/latest.in '-var resume 1: ${{out}} holds no checkpoint "
        "(restart/latest.in); a run writes them with -var checkpoint_every S'\" &",
        f'  "include {RESTART}/latest.in" &',
        f"  \"require file {RESTART}/${{resume_restart}} '-var resume 1: the newest checkpoint "
        f"of ${{out}}, restart/${{resume_restart}}, is missing'\" &",
        f'  "variable tables string {RESTART}/part" &',
        "else &",
        '  "variable tables string ${out}"']


def resume_box(n: int) -> str:
    """Section 4's box: the stopped run's grains, groups and step read back, or a new box."""
    return (f'if "${{resume}} == 1" then "read_restart {RESTART}/${{resume_restart}}" else '
            f'"create_box    {n + 2} mill"')


def resume_walls_at_rest() -> List[str]:
    """Section 4's disk and walls, at rest: a resumed run defines them at speed instead, where
    the last ramp did (their contact histories come back then)."""
    disk, walls = _walls("0")
    return [f'if "${{resume}} == 0" then "{disk}" "{walls}"']


def resume_jump() -> List[str]:
    """The end of section 4: a resumed run skips the run folder's records, generation and
    consolidation."""
    return ["# -var resume 1: the run folder's records, generation and consolidation are the "
            "stopped run's",
            'if "${resume} == 1" then "jump SELF resume"']


def resume_block() -> List[str]:
    """The resume block, in section 7 before fix abrasive/wear: what a resumed run defines
    that a new one defined in the stages it skips."""
    from .mill import kernel_values  # mill imports this module's section 4 lines
    spread = [ln for ln in kernel_values() if "kernelShearModulus" in ln
              or "kernelHullFraction" in ln]
    lines = _block("Resume (-var resume 1): the stopped run in -var out goes on from its newest "
                   "checkpoint",
                   "A new run skips this block. The restart gave back the grains, their groups, "
                   "the step and the per-grain state of the fixes defined anew under their IDs "
                   "(the per-kernel values here, fix abrasive/wear and fix kernel/breakage "
                   "below); the tables go to restart/part/ and are joined to the stopped run's "
                   "at the end (decks/lib/resume_tables.py, which first joins those of an "
                   "earlier resume that was itself stopped).")
    lines += [
        'if "${resume} == 0" then "jump SELF resumed"',
        "label resume",
        f"shell python3 ${{deck_dir}}/lib/resume_tables.py ${{out}} --from ${{step_now}}",
        f'print "resume ${{step_now}} ${{resume_restart}}" append {RESTART}/resumes.txt '
        "screen no",
        'print "=== Resuming the run in ${out} at step ${step_now}, '
        '$((v_step_now-v_resume_dehull_start)*dt) s into the dehulling, from restart/'
        '${resume_restart} ==="',
        'if "${kernel_spread} == 1" then &',
        spread[0].rstrip(),
        spread[1].rstrip(" &"),
        "label resumed"]
    return lines


def resume_undump() -> str:
    """The generation's grain dumps are replaced, except in a resumed run, which has none."""
    return 'if "${dump_steps} > 0 && ${resume} == 0" then "undump grains_vtk" "undump grains_txt"'


def resume_spun_up() -> List[str]:
    """Around the spin-up: a resumed run skips it and defines the disk and its walls at full
    speed, in the place of the last ramp's."""
    return ['if "${resume} == 1" then "jump SELF spun_up"']


def resume_at_speed() -> List[str]:
    disk, walls = _walls("${omega_full}")
    return [
        "label spun_up",
        'if "${resume} == 1" then &',
        '  "variable omega_full equal (1-${blank})*${rpm}*2*PI/60" &',
        '  "variable out_steps  equal round(${output_every}/${dt})" &',
        f'  "{disk}" &',
        f'  "{walls}"']


def dehull_start() -> List[str]:
    """The dehulling clock's start: now, or the stopped run's (its newest checkpoint's
    latest.in)."""
    return [
        'if "${resume} == 0" then &',
        '  "variable dehull_start equal ${step_now}" &',
        "  \"print 'dehulling ${dehull_start}' append ${out}/stages.txt\" &",
        "  \"print 'dehull_start_step ${dehull_start}' append ${out}/run_info.txt\" &",
        "else &",
        '  "variable dehull_start equal ${resume_dehull_start}"']


def checkpoint_runs() -> List[str]:
    """The dehulling's run: whole, or in pieces of checkpoint_every s with a checkpoint after
    each but the last (the newest two kept)."""
    return [
        "# -var checkpoint_every S: the retention in runs of S s, a checkpoint after each "
        "(restart/",
        "# checkpoint_STEP.restart, the newest two kept; latest.in names the newest and the "
        "clock's start)",
        'if "${checkpoint_every} > 0" then "jump SELF checkpoints"',
        "run ${dehull_steps}",
        "jump SELF dehulled",
        "label checkpoints",
        f"shell /bin/mkdir -p {RESTART}",
        "variable dehull_end equal ${dehull_start}+${dehull_steps}",
        "label checkpoint_next",
        "  variable checkpoint_at equal ${dehull_start}+${checkpoint_steps}*(floor((step-"
        "${dehull_start})/${checkpoint_steps})+1)",
        "  variable checkpoint_stop equal v_checkpoint_at*(v_checkpoint_at<${dehull_end})+"
        "${dehull_end}*(v_checkpoint_at>=${dehull_end})",
        "  run ${checkpoint_stop} upto",
        '  if "${step_now} >= ${dehull_end}" then "jump SELF dehulled"',
        f"  write_restart {RESTART}/checkpoint_${{step_now}}.restart",
        f'  print "variable resume_restart string checkpoint_${{step_now}}.restart" file '
        f"{RESTART}/latest.tmp screen no",
        f'  print "variable resume_dehull_start equal ${{dehull_start}}" append '
        f"{RESTART}/latest.tmp screen no",
        f"  shell /bin/mv -f {RESTART}/latest.tmp {RESTART}/latest.in",
        "  variable checkpoint_old equal ${step_now}-2*${checkpoint_steps}",
        f"  shell /bin/rm -f {RESTART}/checkpoint_${{checkpoint_old}}.restart",
        "jump SELF checkpoint_next",
        "label dehulled"]


def resume_join() -> List[str]:
    """The end of a resumed run: its tables joined to the stopped run's."""
    return ["# -var resume 1: the tables of restart/part/ joined to the stopped run's",
            'if "${resume} == 1" then "shell python3 ${deck_dir}/lib/resume_tables.py ${out}"']
