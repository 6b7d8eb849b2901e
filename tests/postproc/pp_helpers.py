"""Writers of small run folders in the exact formats of LIGGGHTS 3.8.0 (copied from the
committed fixtures made by real runs, see fixtures/README.md), for synthetic tests."""

from pathlib import Path
from typing import Callable, Dict, Sequence

import numpy as np

from pp_paths import FIXTURES, RUN_SMALL  # noqa: F401


def write_ave_time(path: Path, fix_id: str, columns: Sequence[str], rows) -> Path:
    """A scalar-mode fix ave/time file as LIGGGHTS writes it (%g values, trailing newline)."""
    lines = [f"# Time-averaged data for fix {fix_id}", "# TimeStep " + " ".join(columns)]
    for row in rows:
        lines.append(" ".join(f"{int(row[0])}" if k == 0 else f"{v:g}" for k, v in enumerate(row)))
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def write_run_info(path: Path, cups: Dict[int, str], grains: Dict[int, int], scale: float,
                   retention: float, dehull_start_step: int = 1000, dt: float = 1e-5) -> Path:
    lines = ["# synthetic run_info (tests)"]
    lines += [f"cup{k} {cups[k]}" for k in sorted(cups)]
    lines += [f"grains_cup{k} {grains[k]}" for k in sorted(cups)]
    lines += ["rpm 1500", f"retention {retention:g}", f"scale {scale:g}", f"dt {dt:g}",
              f"dehull_start_step {dehull_start_step}"]
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def write_synthetic_run(run_dir: Path, scale: float, curves: Dict[int, Callable[[np.ndarray], np.ndarray]],
                        cups: Dict[int, str], t_end: float = 60.0, dt_sample: float = 2.0) -> Path:
    """A run folder with run_info.txt and removal.txt only: cup k removes curves[k](t) % at
    scale ``scale`` (empty cups 0). Enough for the calibration."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True)
    t = np.arange(0.0, t_end + 1e-9, dt_sample)
    steps = 1000 + np.round(t / dt_sample * 100).astype(int)
    cols = ["v_t_dehull"] + [f"v_pct_cup{k}" for k in sorted(cups)]
    grains = sorted({g for g in cups.values() if g != "empty"})
    cols += [f"v_pct_{g}" for g in grains]
    per_cup = {k: (curves[k](t) if cups[k] != "empty" else np.zeros_like(t)) for k in cups}
    table = [steps, t] + [per_cup[k] for k in sorted(cups)]
    for g in grains:
        table.append(np.mean([per_cup[k] for k in cups if cups[k] == g], axis=0))
    write_ave_time(run_dir / "removal.txt", "removal", cols, np.column_stack(table))
    write_run_info(run_dir / "run_info.txt", cups,
                   {k: (0 if g == "empty" else 10) for k, g in cups.items()}, scale, t_end)
    return run_dir
