"""One run folder (:class:`Run`): its run_info, manifest and provenance, the removal per cup
and per grain, the stages and the log; the other tables (:mod:`.tables`) and the grains
(:mod:`.grains`) are read by its parts."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import pandas as pd

from .. import deck, readers
from .. import model as _model
from ..errors import FileFormatError, RunFolderError
from .grains import RunGrains
from .meta import (EMPTY, MANIFEST, PROVENANCE, STAGES, Manifest, Provenance,
                   read_manifest, read_provenance, read_run_info, read_stages)
from .tables import RunTables, _model_columns


_PCT = re.compile(r"^v_pct_cup(\d+)$")


class Run(RunTables, RunGrains):
    """One run folder. Files are read when first asked for, and then kept."""

    def __init__(self, run_dir):
        self.run_dir = Path(run_dir)
        if not self.run_dir.is_dir():
            raise RunFolderError(self.run_dir, "run folder not found")
        self.info = read_run_info(self.path("run_info.txt"))
        self._cache: Dict[str, object] = {}

    def path(self, name: str) -> Path:
        return self.run_dir / name

    @property
    def manifest(self) -> Optional[Manifest]:
        """The run folder's ``manifest.txt``; None for a run folder written before it."""
        if "manifest" not in self._cache:
            path = self.path(MANIFEST)
            self._cache["manifest"] = read_manifest(path) if path.exists() else None
        return self._cache["manifest"]

    def provenance(self) -> Optional[Provenance]:
        """What the run ran (``provenance.txt``); None for a run folder without one."""
        path = self.path(PROVENANCE)
        return read_provenance(path) if path.exists() else None

    def columns(self, file: str, cup: Optional[int] = None) -> List[Tuple[str, str, str]]:
        """(column, unit, quantity) of a table of the run folder, the step left out: those of
        its manifest, else the model's but those it marks optional (``file`` as the model
        names it, e.g. ``disk_cup{k}.txt`` with ``cup``)."""
        name = file.replace("{k}", str(cup)) if cup is not None else file
        m = self.manifest
        if m is not None and name in m.columns:
            cols = m.columns[name]
        else:
            cols = [(c.of_cup(cup) if cup is not None else c.name, c.unit, c.quantity)
                    for c in _model_columns(file) if not c.optional]
        return [c for c in cols if c[2] != "step"]

    def __repr__(self) -> str:
        return f"Run({str(self.run_dir)!r})"

    @property
    def label(self) -> str:
        return self.run_dir.name or str(self.run_dir)

    # --- removal ------------------------------------------------------------------------------
    def _removal_columns(self):
        """removal.txt's step, time, per-cup and per-grain columns (the model's)."""
        out = _model.default().outputs["removal.txt"]
        return (out.column("step").name, out.column("t_s").name, out.column("pct_removed"),
                out.column("pct_{grain}"))

    def removal_table(self) -> pd.DataFrame:
        """``removal.txt`` as LIGGGHTS wrote it (checked against run_info)."""
        if "removal_raw" not in self._cache:
            path = self.path("removal.txt")
            df = readers.read_ave_time(path)
            step, t, per_cup, per_grain = self._removal_columns()
            needed = [t] + [per_cup.of_cup(k) for k in sorted(self.info.cups)]
            needed += [per_grain.of_grain(g) for g in self.info.grain_types
                       if g in deck.POOLED_GRAINS]
            missing = [c for c in needed if c not in df.columns]
            if missing:
                raise FileFormatError(path, f"missing column(s) {', '.join(missing)} (run_info "
                                            f"has cups {sorted(self.info.cups)} holding "
                                            f"{', '.join(self.info.grain_types)})")
            for k, g in self.info.cups.items():
                col = per_cup.of_cup(k)
                if g == EMPTY and np.any(np.abs(df[col].to_numpy()) > 0):
                    raise RunFolderError(self.run_dir, f"cup {k} is empty in run_info.txt but "
                                                       f"removal.txt gives it up to "
                                                       f"{df[col].abs().max():g} % removed")
            if np.any(np.diff(df[t].to_numpy()) < 0):
                raise FileFormatError(path, f"{t} goes backwards with {step}")
            self._cache["removal_raw"] = df
        return self._cache["removal_raw"]

    def removal(self) -> pd.DataFrame:
        """% material removed (eq 19) per cup: tidy columns ``step t_s cup grain pct_removed``,
        filled cups only, samples with t_s >= 0 (the dehulling clock has started). t_s is the
        experiment's time: the simulated time times the run's wear_speedup. A run stopped
        before the dehulling began gives the empty table."""
        if "removal" not in self._cache and self.info.dehull_start_step is None:
            # stopped before the dehulling: nothing removed, an empty table of the columns
            return pd.DataFrame({"step": pd.Series(dtype=int), "t_s": pd.Series(dtype=float),
                                 "cup": pd.Series(dtype=int), "grain": pd.Series(dtype=str),
                                 "pct_removed": pd.Series(dtype=float)})
        if "removal" not in self._cache:
            step, t, per_cup, _ = self._removal_columns()
            df = self.removal_table()
            df = df[df[t] >= 0]
            frames = []
            for k in self.info.filled_cups:
                frames.append(pd.DataFrame({
                    "step": df[step].to_numpy(),
                    "t_s": df[t].to_numpy() * self.info.speedup,
                    "cup": k,
                    "grain": self.info.cups[k],
                    "pct_removed": df[per_cup.of_cup(k)].to_numpy(),
                }))
            out = pd.concat(frames, ignore_index=True)
            if out.empty:
                raise FileFormatError(self.path("removal.txt"), f"no sample with {t} >= 0")
            self._cache["removal"] = out
        return self._cache["removal"]

    def removal_pooled(self) -> pd.DataFrame:
        """% removed over all cups of a grain, by mass (the deck's ``v_pct_<grain>``, the one
        definition: decks/in.tadd): ``step t_s grain pct_removed``. The deck writes
        the column for every grain of a run; only a run folder written before that lacks it for
        a grain of the user's own, which then gets the mean of its cups (the pooled value while
        its cups hold the same number of the same grains)."""
        step, t, per_cup, per_grain = self._removal_columns()
        df = self.removal_table()
        df = df[df[t] >= 0]
        frames = []
        for g in self.info.grain_types:
            if per_grain.of_grain(g) in df.columns:
                pct = df[per_grain.of_grain(g)].to_numpy()
            else:
                cups = [per_cup.of_cup(k) for k, name in self.info.cups.items() if name == g]
                pct = df[cups].mean(axis=1).to_numpy()
            frames.append(pd.DataFrame({"step": df[step].to_numpy(),
                                        "t_s": df[t].to_numpy() * self.info.speedup,
                                        "grain": g, "pct_removed": pct}))
        return pd.concat(frames, ignore_index=True)

    @property
    def t_end(self) -> float:
        """Last dehulling time in removal.txt (s)."""
        return float(self.removal()["t_s"].max())

    # --- other files --------------------------------------------------------------------------
    def stages(self, allow_unfinished: bool = False) -> Dict[str, int]:
        """The step at which each stage began (``stages.txt``). A run stopped before its end
        (Ctrl-C on tadd-post run, a killed job) is refused, unless ``allow_unfinished``: then
        its ``end`` is the last step of removal.txt (:meth:`unfinished_stages` says which
        stages it never began), provided it reached the dehulling."""
        if allow_unfinished:
            st = read_stages(self.path("stages.txt"), allow_unfinished=True)
            if "end" not in st:
                if "dehulling" not in st:
                    reached = list(st)[-1] if st else "none"
                    raise RunFolderError(self.run_dir, f"the run stopped in its {reached} stage, "
                                                       "before the dehulling began: there is no "
                                                       "removal to report; run it again")
                st["end"] = int(self.removal_table()[self._removal_columns()[0]].max())
            return st
        if "stages" not in self._cache:
            self._cache["stages"] = read_stages(self.path("stages.txt"))
        return self._cache["stages"]

    def unfinished_stages(self) -> List[str]:
        """The stages of stages.txt the run never began (``['end']``: stopped while
        dehulling); empty for a finished run."""
        st = read_stages(self.path("stages.txt"), allow_unfinished=True)
        return [s for s in STAGES if s not in st]

    def log(self, allow_unfinished: bool = False) -> pd.DataFrame:
        key = f"log{allow_unfinished}"
        if key not in self._cache:
            self._cache[key] = readers.read_log(self.path("log.liggghts"),
                                                allow_unfinished=allow_unfinished)
        return self._cache[key]

    def require_dehulling(self) -> int:
        """The step the dehulling clock started at; a clear error for a run stopped before."""
        if self.info.dehull_start_step is None:
            raise RunFolderError(self.run_dir, "the run stopped before the dehulling began "
                                               "(run_info.txt has no dehull_start_step): "
                                               "nothing was removed, there is no retention "
                                               "time")
        return self.info.dehull_start_step

    def retention_time(self, step) -> np.ndarray:
        """Retention time (s of the experiment) of time steps: 0 when the disk is at speed and
        the dehulling clock starts, negative before. Dehulling time is simulated time times
        wear_speedup; the set-up before it is not accelerated (wear_speedup acts on the wear
        only), so it stays simulated seconds."""
        sim = (np.asarray(step, dtype=float) - self.require_dehulling()) * self.info.dt
        return np.where(sim >= 0, sim * self.info.speedup, sim)
