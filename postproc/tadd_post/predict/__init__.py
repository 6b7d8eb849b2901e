"""``tadd-post predict``: grain X at disk speed Y, how long to remove Z %?

The deck runs with every cup of the mill filled with the grain, at the committed calibration
(``decks/calibration.in``), with the wear accelerated (``wear_speedup``) within the range the
acceleration study measured, for a few replicate seeds; the answer is the time at which the
mean curve of every cup of every seed reaches Z % removed (:func:`tadd_post.answers.
time_to_removal`), with a 95 % interval whose terms are named (:mod:`tadd_post.uncertainty`):

- the fitted parameters, from the experiment's rounding and from the calibration's cups:
  wear_scale and endosperm are fitted jointly to the same sorghum data, so their covariance
  (:func:`tadd_post.uncertainty.parameters.joint_calibration`) is carried through the time's
  derivatives by them. The derivatives come from the runs themselves: each grain's removal
  demand (f_wear[5]) is re-weighted to the parameter moved by +- u
  (:func:`tadd_post.calibrate.model_curves`, the calibration's own model);
- the model's discrepancy: its misses on the series the calibration did not see, beyond their
  rounding (:mod:`tadd_post.uncertainty.discrepancy`, from the committed validation results),
  over the curve's slope; widened by the flags' rule where the question leaves what was
  checked (:mod:`tadd_post.uncertainty.flags`);
- the acceleration's: the study's relative difference of the accelerated % removed from the
  unaccelerated one (:data:`ACCELERATION_STUDY`), times the target, over the curve's slope;
- the standard error of the mean over the samples (every cup of every seed), which more seeds
  shrink; the spread between samples (the model's, cup to cup) gives one sample's interval
  apart;
- the lab's AHI, where the grain's modulus was fitted to it and its uncertainty is given.

A target the run does not reach is "not reached", with the time a run needs by the hull rule
and that run's wall time from this one's.

One module per concern: :mod:`.question` (the question, its runs' options, its flags and
extrapolations), :mod:`.terms` (the acceleration's error, the slope, the parameters' shifts),
:mod:`.curve` (the runs' curve and its re-weighted demand), :mod:`.time_to_target`
(:class:`Answer`, :func:`answer`), :mod:`.kernel_model` (a time past a short window from the
kernel-state model: its window, its terms, where it holds), :mod:`.wall` (a target not reached: the time and wall time
of a run that reaches it), :mod:`.lab` (the lab's AHI) and :mod:`.output` (the lines, table and
plot); every name is importable from ``tadd_post.predict``.
"""

from __future__ import annotations

from .question import (DEFAULT_SEEDS, DEFAULT_SPEEDUP, DEFAULT_TIME_S, DUMP_EVERY_S,
                       OUTPUT_EVERY_S, RESERVED, PredictError, Question, breakage_on,
                       check_extra, check_grain, extrapolations, hardness_pa, kernels_per_cup,
                       n_cups, question_flags, run_variables, validated_kernels)
from .terms import (ACCELERATION_SOURCE, ACCELERATION_STUDY, SLOPE_WINDOW_S, acceleration_error,
                    calibration_parameters, combine, parameter_shifts, slope_at)
from .curve import demand_curve, grain_removal_of, run_parameters
from .time_to_target import Answer, ModelTerms, answer, answer_of
from .kernel_model import (DEFAULT_WINDOW_S, WINDOW_DUMP_S, WINDOW_RANGE_S, WindowModel,
                           check_window, dehulled_holds, model_error_pp, model_refusal,
                           window_variables)
from .wall import not_reached_line, run_cost, time_needed
from .lab import lab_ahi, lab_ahi_line, lab_ahi_rel_u, parse_lab_ahi, preset_lab_ahi
from .output import answer_lines, answer_table, plot_curve, sample_settings, settings_line

__all__ = ["DEFAULT_SEEDS", "DEFAULT_SPEEDUP", "DEFAULT_TIME_S", "DUMP_EVERY_S",
           "OUTPUT_EVERY_S", "RESERVED", "PredictError", "Question", "breakage_on",
           "check_extra", "check_grain", "extrapolations", "hardness_pa", "kernels_per_cup",
           "n_cups", "question_flags", "run_variables", "validated_kernels",
           "ACCELERATION_SOURCE", "ACCELERATION_STUDY", "SLOPE_WINDOW_S", "acceleration_error",
           "calibration_parameters", "combine", "parameter_shifts", "slope_at",
           "demand_curve", "grain_removal_of", "run_parameters", "Answer", "answer",
           "ModelTerms", "answer_of", "DEFAULT_WINDOW_S", "WINDOW_DUMP_S", "WINDOW_RANGE_S",
           "WindowModel", "check_window", "dehulled_holds", "model_error_pp", "model_refusal",
           "window_variables",
           "not_reached_line", "run_cost", "time_needed", "lab_ahi", "lab_ahi_line",
           "lab_ahi_rel_u", "parse_lab_ahi", "preset_lab_ahi", "answer_lines", "answer_table",
           "plot_curve", "sample_settings", "settings_line"]
