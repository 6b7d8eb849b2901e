"""The kernel-state model of the TADD: each kernel's demand growth, fitted on a short DEM
window and carried by Monte Carlo to any time through the fix's hull rule
(docs/kernel_state.md).

- :mod:`.window`: a window's per-kernel demand series per cup (:func:`window_demand`);
- :mod:`.estimate`: each cup's mean rate, the kernels' spread, its autocorrelation and the
  size dependence (:func:`estimate`, :class:`GrainState`);
- :mod:`.simulate`: the Monte Carlo (:func:`simulate`): % removed, % dehulled, hull left."""

from .estimate import DEFAULT_BIN_S, FORMS, SIZE_FORMS, GrainState, estimate
from .simulate import DEHULLED_TOL, cup_summary, simulate, simulate_cup
from .window import KernelStateError, binned_rates, demand_matrix, window_demand

__all__ = ["DEFAULT_BIN_S", "DEHULLED_TOL", "FORMS", "SIZE_FORMS", "GrainState",
           "KernelStateError",
           "binned_rates", "cup_summary", "demand_matrix", "estimate", "simulate",
           "simulate_cup", "window_demand"]
