"""The readers of a run folder's tables beside the removal: the contacts, the disk counts,
where the bran goes, the breakage and fines, the loads and the sliding contacts
(:class:`RunTables`, a part of :class:`tadd_post.runs.Run`)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Dict

import numpy as np
import pandas as pd

from .. import readers
from .. import model as _model
from ..errors import FileFormatError
from ..readers.loads import read_loads
from .meta import EMPTY


def _model_columns(file: str):
    return _model.default().outputs[file].columns


def _wear_sources(m) -> dict:
    """wear_split.txt's v_removed_<key> columns and the source each stands for."""
    return {c.quantity: c.label for c in m.outputs["wear_split.txt"].columns if c.label}


def _final_columns(m) -> tuple:
    """The columns grains_final.txt must have (but those older runs lack)."""
    return tuple(c.name for c in m.outputs["grains_final.txt"].columns if not c.optional)


def _kernel_load_columns(m) -> dict:
    """forces_final.txt: the file's columns and the tidy names the readers give them."""
    return {c.name: c.quantity for c in m.outputs["forces_final.txt"].columns}


#: the model's layouts, read when used (:func:`tadd_post.model.module_values`): WEAR_SOURCES,
#: FINAL_COLUMNS, KERNEL_LOAD_COLUMNS as above; DISK_COLUMNS and DISK_QUANTITIES, the columns
#: of decks/in.tadd's disk_cupK.txt and what they are
VALUES = {
    "WEAR_SOURCES": _wear_sources,
    "FINAL_COLUMNS": _final_columns,
    "KERNEL_LOAD_COLUMNS": _kernel_load_columns,
    "DISK_COLUMNS": lambda m: tuple(c.name for c in m.outputs["disk_cup{k}.txt"].columns
                                    if c.quantity != "step"),
    "DISK_QUANTITIES": lambda m: tuple(c.quantity for c in m.outputs["disk_cup{k}.txt"].columns
                                       if c.quantity != "step"),
}
__getattr__ = _model.module_values(__name__, VALUES)


def _names(file: str) -> Dict[str, str]:
    """A table's column names by the readers' tidy names (the model's: ``t_s`` is
    ``v_t_dehull``)."""
    return {c.quantity: c.name for c in _model.default().outputs[file].columns}


def _read_dump_with(path: Path, columns) -> pd.DataFrame:
    """A dump custom file that must have ``columns``; the error names the missing ones."""
    df = readers.read_dump(path)
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise FileFormatError(path, f"missing column(s) {', '.join(missing)}")
    return df


class RunTables:
    """The tables of a run folder but the removal (a part of :class:`tadd_post.runs.Run`)."""

    def contacts(self) -> pd.DataFrame:
        """``contacts.txt`` per cup, tidy: ``step t_s cup grain quantity value`` (quantity is the
        column name without ``v_`` and ``_cupK``, e.g. ``disk_contacts``)."""
        if "contacts" not in self._cache:
            path = self.path("contacts.txt")
            df = readers.read_ave_time(path)
            name = _names("contacts.txt")
            step, t = name["step"], name["t_s"]
            if t not in df.columns:
                raise FileFormatError(path, f"missing column {t}")
            frames = []
            for col in df.columns:
                m = re.fullmatch(r"v_(.+)_cup(\d+)", col)
                if not m:
                    continue
                cup = int(m.group(2))
                if cup not in self.info.cups:
                    raise FileFormatError(path, f"column {col} names cup {cup}, run_info has "
                                                f"cups {sorted(self.info.cups)}")
                if self.info.cups[cup] == EMPTY:
                    continue
                frames.append(pd.DataFrame({
                    "step": df[step].to_numpy(),
                    "t_s": df[t].to_numpy() * self.info.speedup,
                    "cup": cup, "grain": self.info.cups[cup], "quantity": m.group(1),
                    "value": df[col].to_numpy()}))
            if not frames:
                raise FileFormatError(path, "no per-cup column (v_<name>_cup<k>)")
            self._cache["contacts"] = pd.concat(frames, ignore_index=True)
        return self._cache["contacts"]

    def disk_counts(self) -> pd.DataFrame:
        """``disk_cupK.txt`` of every filled cup (validation/flow/README.md): grains on the disk
        read four ways and the bed's motion, tidy: ``step t_s cup grain quantity value``, with
        quantity one of :data:`DISK_QUANTITIES` (counts in grains, speed m/s, spin rad/s,
        heights m; the columns of the run's manifest.txt). Rows from the dehulling only
        (t_s >= 0)."""
        if "disk_counts" not in self._cache:
            frames = []
            for cup, grain in sorted(self.info.cups.items()):
                if grain == EMPTY:
                    continue
                path = self.path(f"disk_cup{cup}.txt")
                df = readers.read_ave_time(path)
                layout = self.columns("disk_cup{k}.txt", cup)
                missing = [c for c, _, _ in layout if c not in df.columns]
                if missing:
                    raise FileFormatError(path, f"missing column(s) {', '.join(missing)}")
                step = _names("disk_cup{k}.txt")["step"]
                df = df[df[step] >= self.info.dehull_start_step]
                for col, _, quantity in layout:
                    frames.append(pd.DataFrame({
                        "step": df[step].to_numpy(),
                        "t_s": self.retention_time(df[step].to_numpy()),
                        "cup": cup, "grain": grain, "quantity": quantity,
                        "value": df[col].to_numpy(float)}))
            if not frames:
                raise FileFormatError(self.path("disk_cup1.txt"), "no filled cup")
            self._cache["disk_counts"] = pd.concat(frames, ignore_index=True)
        return self._cache["disk_counts"]

    def wear_split(self) -> pd.DataFrame:
        """``wear_split.txt``: where the bran goes, tidy: ``step t_s source removed_kg
        pct_of_sample share_pct``. ``source`` is disk, cup walls, cover plate or grain-grain;
        ``pct_of_sample``: % of the initial mass of all grains of the run (each source's share of
        eq 19); ``share_pct``: % of all mass removed by then."""
        if "wear_split" not in self._cache:
            path = self.path("wear_split.txt")
            df = readers.read_ave_time(path)
            layout = self.columns("wear_split.txt")
            name = _names("wear_split.txt")
            step, t, mass0 = name["step"], name["t_s"], name["mass0"]
            needed = [t, mass0] + [c for c, _, _ in layout]
            missing = [c for c in dict.fromkeys(needed) if c not in df.columns]
            if missing:
                raise FileFormatError(path, f"missing column(s) {', '.join(missing)}")
            if not (df[mass0] > 0).all():
                raise FileFormatError(path, f"{mass0} (the grains' initial mass) must be > 0")
            df = df[df[t] >= 0]
            # the sources: every column but the time and the initial mass, named as the model
            # labels them
            wear_sources = _wear_sources(_model.default())
            sources = {c: wear_sources.get(q, q) for c, _, q in layout if c not in (t, mass0)}
            total = sum(df[c] for c in sources).to_numpy()
            frames = []
            for col, source in sources.items():
                kg = df[col].to_numpy()
                frames.append(pd.DataFrame({
                    "step": df[step].to_numpy(),
                    "t_s": df[t].to_numpy() * self.info.speedup,
                    "source": source, "removed_kg": kg,
                    "pct_of_sample": 100.0 * kg / df[mass0].to_numpy(),
                    "share_pct": np.divide(100.0 * kg, total, out=np.full(len(kg), np.nan),
                                           where=total > 0)}))
            self._cache["wear_split"] = pd.concat(frames, ignore_index=True)
        return self._cache["wear_split"]

    def breakage(self) -> pd.DataFrame:
        """``breakage.txt`` (-var breakage 1): kernel breakage since the spin-up per filled cup,
        tidy: ``step t_s cup grain broken broken_pct fines_kg fines_pct fractures`` (the
        model's quantities; fix kernel/breakage's doc page says what each counts)."""
        if "breakage" not in self._cache:
            path = self.path("breakage.txt")
            df = readers.read_ave_time(path)
            layout = [(c, q) for c, _, q in self.columns("breakage.txt", cup=1) if c.endswith("_cup1")]
            name = _names("breakage.txt")
            step, t = name["step"], name["t_s"]
            needed = [t] + [c.replace("_cup1", f"_cup{k}") for k in self.info.filled_cups
                            for c, _ in layout]
            missing = [c for c in needed if c not in df.columns]
            if missing:
                raise FileFormatError(path, f"missing column(s) {', '.join(missing)}")
            df = df[df[t] >= 0]
            frames = []
            for k in self.info.filled_cups:
                frame = pd.DataFrame({"step": df[step].to_numpy(),
                                      "t_s": df[t].to_numpy() * self.info.speedup,
                                      "cup": k, "grain": self.info.cups[k]})
                for col, quantity in layout:
                    frame[quantity] = df[col.replace("_cup1", f"_cup{k}")].to_numpy()
                frames.append(frame)
            self._cache["breakage"] = pd.concat(frames, ignore_index=True)
        return self._cache["breakage"]

    #: the miller's mass balance of a cup (breakage.txt), in the order a miller books it
    BALANCE = ("whole", "brokens", "fines", "bran", "left")

    def mass_balance(self) -> pd.DataFrame:
        """The miller's mass balance of each filled cup over time (breakage.txt of
        -var breakage 1): ``step t_s cup grain`` and, each in kg and in % of the cup's initial
        mass, ``whole brokens fines bran left`` (whole kernels, brokens, fines, bran, left the
        mill), then ``closure`` (their sum / the initial mass - 1), ``left_kernels`` and the
        initial mass ``mass0_kg``."""
        table = self.breakage()
        wanted = [f"{q}_kg" for q in self.BALANCE if q != "fines"] + ["mass0_kg", "left_kernels"]
        missing = [q for q in wanted if q not in table.columns]
        if missing:
            raise FileFormatError(self.path("breakage.txt"),
                                  f"no mass balance: missing quantities {', '.join(missing)} "
                                  "(a run folder older than the balance's columns)")
        out = table[["step", "t_s", "cup", "grain"]].copy()
        mass0 = table["mass0_kg"].to_numpy()
        for q in self.BALANCE:
            kg = table[f"{q}_kg"].to_numpy()
            out[f"{q}_kg"] = kg
            out[f"{q}_pct"] = np.where(mass0 > 0, 100.0 * kg / np.where(mass0 > 0, mass0, 1.0), 0.0)
        booked = sum(table[f"{q}_kg"].to_numpy() for q in self.BALANCE)
        out["closure"] = np.where(mass0 > 0, booked / np.where(mass0 > 0, mass0, 1.0) - 1.0, 0.0)
        out["left_kernels"] = table["left_kernels"].to_numpy()
        out["mass0_kg"] = mass0
        return out.reset_index(drop=True)

    def fines(self) -> pd.DataFrame:
        """``breakage.txt``'s fines of all cups beside the bran (wear_split.txt), in % of the
        sample: ``step t_s bran_pct fines_pct removed_pct`` (removed = bran + fines: what left
        the cups through the gap)."""
        path = self.path("breakage.txt")
        df = readers.read_ave_time(path)
        name = _names("breakage.txt")
        step, t, fines = name["step"], name["t_s"], name["fines_all_pct"]
        for col in (t, fines):
            if col not in df.columns:
                raise FileFormatError(path, f"missing column {col}")
        df = df[df[t] >= 0]
        bran = self.wear_split().groupby("step", as_index=False)["pct_of_sample"].sum()
        out = pd.DataFrame({"step": df[step].to_numpy(),
                            "t_s": df[t].to_numpy() * self.info.speedup,
                            "fines_pct": df[fines].to_numpy()})
        out = out.merge(bran.rename(columns={"pct_of_sample": "bran_pct"}), on="step", how="inner")
        out["removed_pct"] = out["bran_pct"] + out["fines_pct"]
        return out[["step", "t_s", "bran_pct", "fines_pct", "removed_pct"]]

    def loads(self) -> pd.DataFrame:
        """``forces.txt`` (:func:`read_loads`), the filled cups only, with the retention time
        ``t_s`` of each block and each cup's ``grain``: ``step t_s cup grain kind quantity bin
        low high value``."""
        if "loads" not in self._cache:
            path = self.path("forces.txt")
            df = read_loads(path)
            missing = sorted(set(self.info.filled_cups) - set(df["cup"]))
            if missing:
                raise FileFormatError(path, f"no histograms of the filled cup(s) {missing}")
            df = df[df["cup"].isin(self.info.filled_cups)].reset_index(drop=True)
            df.insert(1, "t_s", self.retention_time(df["step"].to_numpy()))
            df.insert(3, "grain", df["cup"].map(self.info.cups))
            self._cache["loads"] = df
        return self._cache["loads"]

    def kernel_loads(self) -> pd.DataFrame:
        """``forces_final.txt``: each kernel's loads since the spin-up, tidy: ``id cup grain
        force_max_n force_true_max_n energy_max_j friction_work_j`` (the model's meanings)."""
        if "kernel_loads" not in self._cache:
            columns = _kernel_load_columns(_model.default())
            df = _read_dump_with(self.path("forces_final.txt"), columns)
            out = df[list(columns)].rename(columns=columns)
            out["cup"] = out["cup"].astype(int)
            out.insert(2, "grain", out["cup"].map(self.info.cups))
            self._cache["kernel_loads"] = out.drop(columns=["type"]).reset_index(drop=True)
        return self._cache["kernel_loads"]

    def sliding(self) -> pd.DataFrame:
        """``sliding.txt``: sliding contacts of the fix's updates and their mean shear stress,
        averaged over each output interval: ``step t_s sliding_contacts shear_stress_pa``; t_s
        is the retention time at the interval's end (fix ave/time averages its v_t_dehull
        column too, to the interval's middle)."""
        if "sliding" not in self._cache:
            path = self.path("sliding.txt")
            df = readers.read_ave_time(path)
            missing = [c for c, _, _ in self.columns("sliding.txt") if c not in df.columns]
            if missing:
                raise FileFormatError(path, f"missing column(s) {', '.join(missing)}")
            name = _names("sliding.txt")
            step = name["step"]
            df = df[df[step] >= self.info.dehull_start_step]
            self._cache["sliding"] = pd.DataFrame({
                "step": df[step].to_numpy(),
                "t_s": self.retention_time(df[step].to_numpy()),
                "sliding_contacts": df[name["sliding_contacts"]].to_numpy(),
                "shear_stress_pa": df[name["shear_stress_pa"]].to_numpy()})
        return self._cache["sliding"]
