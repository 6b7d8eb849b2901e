"""The parameters a sweep may vary: their deck options, units and forms of the paper's fits
(:data:`PARAMETERS`), the deck options the sweep sets itself, and the ``[vary]`` value lists
(a list, or a range by count or by step) with the checks of each value."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

from .. import model as _model
from .errors import SweepFileError


@dataclass(frozen=True)
class Parameter:
    key: str            # name in the sweep file
    var: str            # the deck's -var (and the parameter of data/experiments/sweep_fits.csv)
    given_unit: Optional[str]   # unit of the values in the file; None: the deck option's
    to_deck: float      # deck value = file value * to_deck
    label: str          # axis label
    fit_unit: str       # unit of x in the paper's fit
    to_fit: float       # fit x = file value * to_fit
    form: str           # "ln_linear", "cubic" or "linear"

    @property
    def unit(self) -> str:
        """The unit of the values in the file: the one given, else the deck option's (the
        model's, read when used)."""
        if self.given_unit is not None:
            return self.given_unit
        return _model.default().options[self.var].unit or "-"


RAD_PER_RPM = 2.0 * math.pi / 60.0

def _parameter(key: str, var: str, label: str, fit_unit: str, to_fit: float, form: str,
               unit: Optional[str] = None, to_deck: float = 1.0) -> Parameter:
    """A parameter of the sweep file; its values are in the deck option's own unit (the model's)
    unless it gives another with its factor to the deck's."""
    return Parameter(key, var, unit, to_deck, label, fit_unit, to_fit, form)


PARAMETERS: Dict[str, Parameter] = {p.key: p for p in (
    _parameter("shear_modulus_mpa", "shear_modulus", "modulus of rigidity G (MPa)", "MPa", 1.0,
               "ln_linear", unit="MPa", to_deck=1e6),
    _parameter("shear_modulus", "shear_modulus", "modulus of rigidity G (MPa)", "MPa", 1e-6,
               "ln_linear"),
    _parameter("rpm", "rpm", "disk speed (rpm)", "rad/s", RAD_PER_RPM, "cubic"),
    _parameter("disk_friction", "disk_friction", "grain-disk friction mu", "-", 1.0, "ln_linear"),
    _parameter("retention", "retention", "retention time (s)", "s", 1.0, "linear"),
    # not studied by the paper: the hull model and the sample, fitted by a line only
    _parameter("hull", "hull", "hull mass fraction", "-", 1.0, "linear"),
    _parameter("endosperm", "endosperm", "removal multiplier under the hull", "-", 1.0, "linear"),
    _parameter("sample_mass", "sample_mass", "sample mass per cup (g)", "g", 1.0, "linear"),
)}
#: the deck's options set by the sweep itself: not allowed under [fixed] (and every cupK:
#: :func:`reserved`)
RESERVED_VARS = {"out", "seed", "deck_dir", "mesh_dir", "overwrite", "check_only"}
_CUP_VAR = re.compile(r"cup\d+")


def reserved(var: str) -> bool:
    """Whether the sweep sets the deck option ``var`` itself (the cups by grain and cups)."""
    return var in RESERVED_VARS or bool(_CUP_VAR.fullmatch(var))


def deck_value(v: float) -> str:
    """A number as a -var value: integers without a decimal point, else Python's shortest repr."""
    v = float(v)
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def _number(path: Path, where: str, v, positive: bool = True) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SweepFileError(path, f"{where}: expected a number, found {v!r}")
    v = float(v)
    if not math.isfinite(v) or (positive and v <= 0):
        raise SweepFileError(path, f"{where}: expected a positive number, found {v!r}")
    return v


def _integer(path: Path, where: str, v, lo: int, hi: Optional[int] = None) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo or (hi is not None and v > hi):
        rng = f"{lo}..{hi}" if hi is not None else f">= {lo}"
        raise SweepFileError(path, f"{where}: expected an integer {rng}, found {v!r}")
    return v


def _values(path: Path, key: str, spec) -> List[float]:
    """A list of numbers, or {from, to, count} (evenly spaced) or {from, to, step}."""
    where = f"vary.{key}"
    if isinstance(spec, dict):
        unknown = set(spec) - {"from", "to", "count", "step"}
        if unknown or "from" not in spec or "to" not in spec or \
                (("count" in spec) == ("step" in spec)):
            raise SweepFileError(path, f"{where}: a range is {{from = A, to = B, count = N}} or "
                                       f"{{from = A, to = B, step = D}}, found {spec!r}")
        a = _number(path, f"{where}.from", spec["from"], positive=False)
        b = _number(path, f"{where}.to", spec["to"], positive=False)
        if "count" in spec:
            n = _integer(path, f"{where}.count", spec["count"], 1)
            values = [a + (b - a) * k / (n - 1) for k in range(n)] if n > 1 else [a]
        else:
            d = _number(path, f"{where}.step", spec["step"])
            n = int(math.floor((b - a) / d + 1e-9)) + 1
            if n < 1:
                raise SweepFileError(path, f"{where}: 'to' ({b:g}) is below 'from' ({a:g})")
            values = [a + k * d for k in range(n)]
        values = [float(f"{v:.12g}") for v in values]
    elif isinstance(spec, list):
        values = [_number(path, f"{where}[{k}]", v, positive=False) for k, v in enumerate(spec)]
    else:
        values = [_number(path, where, spec, positive=False)]
    if not values:
        raise SweepFileError(path, f"{where}: no values (an empty list): give at least one")
    for v in values:
        if v <= 0:
            hint = " (0 means 'Table 1' in the deck: leave the parameter out instead)" \
                if key in ("shear_modulus", "shear_modulus_mpa", "disk_friction") else ""
            raise SweepFileError(path, f"{where}: every value must be > 0, found {v:g}{hint}")
    if len(set(values)) != len(values):
        raise SweepFileError(path, f"{where}: a value is given twice: {values}")
    return values
