"""The flat deck's checkpoints and resume: ``-var checkpoint_every S`` writes a restart of the
dehulling every S s of retention into ``OUT/restart/``; ``-var resume 1`` goes on with the
stopped run in ``-var out`` from the newest of them.

Debian's LIGGGHTS 3.8.0 keeps in a restart file the grains (with the per-grain state of fix
abrasive/wear and fix kernel/breakage, the fix property/atom values and the contact
histories), their groups, the box, the atom types and the step; it loses the time step, the
simulated time, the neighbour settings, every fix, compute and variable (a fix defined anew
under its old ID and style takes its state back, each such fix until the first run), and fix
ave/time has no ``append``. So a resumed run reads the restart where a new one creates its
box, defines the materials, pair style, cups, plate and fixes as a new run does, in the same
order, skips generation, consolidation and spin-up (the disk and its walls are defined anew
at full speed where the last ramp did; the disk is a still mesh with a surface velocity, so
there is no angle to carry), sets the simulated time to the stopped run's to the last bit
(fix abrasive/wear times the loads' impacts by it) and writes its tables beside the stopped
run's, moved into ``OUT/restart/part/``, to be joined at its end (``decks/lib/
resume_tables.py``).

Each checkpoint ends a ``run`` of the dehulling, and each run's setup re-sorts and
re-neighbours the grains; a resumed run's first setup does the same at the same step, so a
stopped and resumed run ends with the tables of the same run not stopped (with the same
``checkpoint_every``). ``latest.txt`` is data (the newest checkpoint, its step, the clock's
start, the time), read by a file-style variable, not a file of commands: the deck stays flat.
Written out by :mod:`tadd_post.model.flat` and the stages' blocks.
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
        "# the run in -var out goes on from its newest checkpoint (restart/latest.txt names it: "
        "the resume",
        "# block, section 7)",
        "variable checkpoint_steps equal round(${checkpoint_every}/${dt})",
        "variable checkpoint_rest  equal ${checkpoint_steps}%round(${output_every}/${dt})",
        'require "${checkpoint_every} == 0 || (${checkpoint_steps} > 0 && ${checkpoint_rest} == '
        '0)" "-var checkpoint_every must be 0 or a whole number of output intervals (-var '
        'output_every ${output_every} s), got ${checkpoint_every}"',
        'require "${checkpoint_every} == 0 || ${abrasion} == 1" "-var checkpoint_every '
        '${checkpoint_every}: the checkpoints are of the dehulling with fix abrasive/wear, -var '
        'abrasion 0 writes none"',
        'require "${resume} == 0 || (${overwrite} == 0 && ${abrasion} == 1 && '
        '${checkpoint_every} > 0)" "-var resume 1 goes on with the dehulling of the run in ${out} '
        'as it was run: it takes neither -var overwrite 1, -var abrasion 0 nor -var '
        'checkpoint_every 0"',
        'if "${resume} == 0" then "jump SELF resume_checked"',
        f'require file {RESTART}/latest.txt "-var resume 1: ${{out}} holds no checkpoint '
        '(restart/latest.txt); a run writes them with -var checkpoint_every S"',
        f"variable resume_info file {RESTART}/latest.txt",
        "variable resume_restart string ${resume_info}",
        "next resume_info",
        "variable resume_step string ${resume_info}",
        "next resume_info",
        "variable resume_dehull_start string ${resume_info}",
        "next resume_info",
        "variable resume_clock string ${resume_info}",
        f'require file {RESTART}/${{resume_restart}} "-var resume 1: the newest checkpoint of '
        '${out}, restart/${resume_restart}, is missing"',
        "label resume_checked"]


def resume_box(n: int) -> str:
    """Section 4's box: the stopped run's grains, groups and step read back, or a new box."""
    return (f'if "${{resume}} == 1" then "read_restart {RESTART}/${{resume_restart}}" else '
            f'"create_box    {n + 2} mill"')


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
                   "below). The stopped run's tables move to restart/part/, the resumed run "
                   "writes its own, and decks/lib/resume_tables.py joins them at its end (first "
                   "those of an earlier resume that was itself stopped); restart/part/clock.txt "
                   "has the two time steps that set the simulated time to the stopped run's "
                   "(section 8).")
    lines += [
        'if "${resume} == 0" then "jump SELF resumed"',
        "label resume",
        "shell python3 ${deck_dir}/lib/resume_tables.py ${out} --from ${resume_step} --clock "
        "${resume_clock} ${dt}",
        f'require file {RESTART}/part/clock.txt "-var resume 1: decks/lib/resume_tables.py wrote '
        'no restart/part/clock.txt (its ERROR line above says why; it needs python3)"',
        f"variable resume_clock_info file {RESTART}/part/clock.txt",
        "variable resume_step_before string ${resume_clock_info}",
        "next resume_clock_info",
        "variable resume_clock_dt string ${resume_clock_info}",
        f'print "resume ${{resume_step}} ${{resume_restart}}" append {RESTART}/resumes.txt '
        "screen no",
        "variable resume_t equal (${resume_step}-${resume_dehull_start})*dt",
        'print "=== Resuming the run in ${out} at step ${resume_step}, ${resume_t} s into the '
        'dehulling, from restart/${resume_restart} ==="',
        'if "${kernel_spread} == 1" then &',
        spread[0].rstrip(),
        spread[1].rstrip(" &"),
        "label resumed"]
    return lines


def resume_undump() -> str:
    """The generation's grain dumps are replaced, except in a resumed run, which has none."""
    return 'if "${dump_steps} > 0 && ${resume} == 0" then "undump grains_vtk" "undump grains_txt"'


def resume_spun_up() -> str:
    """In the spin-up, after its variables: a resumed run skips the ramps."""
    return 'if "${resume} == 1" then "jump SELF spun_up"'


def resume_at_speed() -> List[str]:
    """After the ramps: a resumed run defines the disk and its walls anew at full speed, in the
    place of the last ramp's (LIGGGHTS hands a restart's per-grain data to each fix defined
    under its ID until the first run, so these take the contact histories back as those of
    section 4 did, and the fixes keep the order of the stopped run's)."""
    disk, walls = _walls("${omega_full}")
    return [
        "label spun_up",
        'if "${resume} == 1" then "unfix walls" "unfix disk" &',
        f'  "{disk}" &',
        f'  "{walls}"']


def dehull_start() -> List[str]:
    """The dehulling clock's start: now, or the stopped run's (restart/latest.txt)."""
    return [
        'if "${resume} == 0" then "variable dehull_at string ${step_now}" else &',
        '  "variable dehull_at string ${resume_dehull_start}"',
        "variable dehull_start equal ${dehull_at}",
        'if "${resume} == 1" then "jump SELF dehull_started"',
        'print "dehulling ${dehull_start}" append ${out}/stages.txt',
        'print "dehull_start_step ${dehull_start}" append ${out}/run_info.txt',
        "label dehull_started"]


def checkpoint_runs() -> List[str]:
    """The dehulling's run: whole, or in pieces of checkpoint_every s with a checkpoint after
    each but the last (the newest two kept)."""
    latest = f"{RESTART}/latest.tmp"
    return [
        "# -var checkpoint_every S: the retention in runs of S s, a checkpoint after each "
        "(restart/",
        "# checkpoint_STEP.restart, the newest two kept; latest.txt: the newest, its step, the "
        "clock's",
        "# start and the simulated time)",
        'if "${checkpoint_every} > 0" then "jump SELF checkpoints"',
        "run ${dehull_steps}",
        "jump SELF dehulled",
        "label checkpoints",
        f"shell /bin/mkdir -p {RESTART}",
        "variable dehull_end equal ${dehull_start}+${dehull_steps}",
        "# a resumed run's simulated time set to the stopped run's at its checkpoint, to the last "
        "bit",
        "# (read_restart keeps the step, not the time the loads' impacts are timed by; each "
        "reset_timestep",
        "# adds its steps times dt), right before its first run, where LIGGGHTS wants them",
        'if "${resume} == 1" then &',
        '  "reset_timestep ${resume_step_before}" "timestep ${resume_clock_dt}" &',
        '  "reset_timestep ${resume_step}" "timestep ${dt}"',
        "label checkpoint_next",
        "  variable checkpoint_at equal ${dehull_start}+${checkpoint_steps}*(floor((step-"
        "${dehull_start})/${checkpoint_steps})+1)",
        "  variable checkpoint_stop equal v_checkpoint_at*(v_checkpoint_at<${dehull_end})+"
        "${dehull_end}*(v_checkpoint_at>=${dehull_end})",
        "  run ${checkpoint_stop} upto",
        '  if "${step_now} >= ${dehull_end}" then "jump SELF dehulled"',
        f"  write_restart {RESTART}/checkpoint_${{step_now}}.restart",
        '  print "# the newest checkpoint: its file, step, the start step of the dehulling clock, the '
        f'simulated time (s)" file {latest} screen no',
        f'  print "checkpoint_${{step_now}}.restart" append {latest} screen no',
        f'  print "${{step_now}}" append {latest} screen no',
        f'  print "${{dehull_start}}" append {latest} screen no',
        f'  print "$(time)" append {latest} screen no',
        f"  shell /bin/mv -f {latest} {RESTART}/latest.txt",
        "  variable checkpoint_old equal ${step_now}-2*${checkpoint_steps}",
        f"  shell /bin/rm -f {RESTART}/checkpoint_${{checkpoint_old}}.restart",
        "jump SELF checkpoint_next",
        "label dehulled"]


def resume_join() -> List[str]:
    """The end of a resumed run: its tables joined to the stopped run's."""
    return ["# -var resume 1: the stopped run's tables (restart/part/) and this run's joined",
            'if "${resume} == 1" then "shell python3 ${deck_dir}/lib/resume_tables.py ${out}"']
