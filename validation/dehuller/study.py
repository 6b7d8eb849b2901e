"""The dehuller's batch slice, measured: cost, removal, loads, power, and the continuous mill.

Runs decks/dehuller/in.slice (two abrasive discs in a closed section of the barrel, a charge
of sorghum, the discs at 1500 rpm) at np 1 and np 2, then reads each run: the cost per simulated
second and per particle-step, the removal rate per kernel and its spread, the removal on each
disc and wall and along the shaft, the largest overlap of the softened contacts, the loads
against data/grains/kernel_strength.csv (the breakage gate's test), the power per tonne from
the discs' torque, and from the measured cost the core-hours of a whole continuous mill.
Writes, in this folder: results.csv (tidy: run, quantity, value, unit), removal.png,
loads.png, torque.png. README.md says what they mean.

    build/venv/bin/python validation/dehuller/study.py                # run both and analyse
    build/venv/bin/python validation/dehuller/study.py --no-run       # analyse existing runs
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from tadd_post import launch, model, readers  # noqa: E402
from tadd_post.errors import FileFormatError  # noqa: E402
from tadd_post.readers.log import read_loop_times  # noqa: E402
from tadd_post.plots import log_axes  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DECK = "decks/dehuller/in.slice"
STRENGTHS = ROOT / "data" / "grains" / "kernel_strength.csv"

# ---- the continuous mill that the measured cost is scaled to (README.md, "The mill") -------
# its geometry is meshes/dehuller/geometry.in's (12 discs in a 0.54 m barrel); the hold-up and
# the residence time are assumed: a barrel half full of grain (bulk solid fraction 0.6) and
# residence times of 1 to 5 minutes (a batch of a service mill is dehulled in minutes)
MILL_FILL = 0.5
BULK_FRACTION = 0.6
RESIDENCE_S = (60.0, 180.0, 300.0)
HOURS_AVAILABLE = 4.0


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--np", type=int, nargs="+", default=[1, 2], help="process counts to run")
    p.add_argument("--runs-dir", type=Path, default=ROOT / "runs" / "dehuller")
    p.add_argument("--no-run", action="store_true", help="analyse the run folders already there")
    p.add_argument("--out", type=Path, default=HERE)
    p.add_argument("-var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                   help="a deck option for every run (e.g. -var milling 0.05)")
    return p


def run_folder(runs_dir: Path, np_: int) -> Path:
    return runs_dir / f"np{np_}"


def run_deck(out: Path, np_: int, variables: Dict[str, str]) -> None:
    """One run; its wall and CPU time (of mpirun and all its ranks) go to out/timing.json."""
    cmd = launch.command(DECK, out, dict(variables, overwrite=1), np=np_)
    print(launch.shell_text(cmd), flush=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    # Open MPI's ranks poll while they wait for each other; on a machine shared with more
    # processes than cores each wait then lasts a time slice of the scheduler (np 2 ran 30 times
    # slower than np 1): they yield instead
    env = dict(os.environ)
    env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL, env=env)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    (out / "timing.json").write_text(json.dumps({"np": np_, "wall_s": wall, "cpu_s": cpu}) + "\n")


def slice_deck():
    """The slice's options and outputs in the model of the experiment ([deck.dehuller])."""
    return model.default().deck("dehuller")


def meshes() -> tuple:
    """The meshes of the slice's wall fix, in its order: the labels of removal.txt's columns
    per mesh (the model's)."""
    return tuple(c.label for c in slice_deck().output("removal.txt").columns if c.label)


def read_table(folder: Path, file: str) -> pd.DataFrame:
    """A table of a slice run, its columns by the model's tidy names (removed_kg, not
    f_wear[1]); a dump's last snapshot."""
    out = slice_deck().output(file)
    path = folder / file
    df = readers.read_dump(path) if out.kind == "dump" else readers.read_ave_time(path)
    names = out.tidy_names()
    missing = [n for n in names if n not in df.columns and n != "TimeStep"]
    if missing:
        raise FileFormatError(path, f"no column {', '.join(missing)} (the model's columns of "
                                    f"{file}: {', '.join(names)})")
    df = df.rename(columns=names)
    if out.kind == "dump":
        df = df[df["step"] == df["step"].max()].drop(columns="step").reset_index(drop=True)
    return df


def read_kernels(folder: Path, file: str = "kernels_final.txt") -> pd.DataFrame:
    return read_table(folder, file)


def read_load_histograms(path: Path) -> pd.DataFrame:
    """The last block of forces.txt (counts since the milling began), tidy (the TADD's reader,
    tadd_post.readers.read_loads, with the slice's kinds): kind quantity bin low high value."""
    loads = readers.read_loads(path, kinds=meshes() + ("grain-grain",))
    last = loads[loads["step"] == loads["step"].max()]
    return last.drop(columns=["step", "cup"]).reset_index(drop=True)


def analyse(folder: Path) -> Dict[str, object]:
    """Every number of one run (SI units)."""
    info = readers.read_key_values(folder / "run_info.txt", "run_info file")
    timing = json.loads((folder / "timing.json").read_text())
    loops = read_loop_times(folder / "log.liggghts")
    # the runs of the deck: settle, spin-up, pad to the output interval, milling
    mill = loops.iloc[-1]
    total_loop = loops["loop_s"].sum()
    milling_s = float(info["milling_s"])
    youngs, omega = float(info["youngs_pa"]), float(info["omega_rad_s"])
    start, final = read_kernels(folder, "kernels_start.txt"), read_kernels(folder)
    n = len(final)
    mass0 = float(start["mass"].sum())
    r = {"np": int(timing["np"]), "kernels": n, "milling_s": milling_s, "youngs_pa": youngs,
         "dt_s": float(info["dt_s"]), "charge_kg": mass0}
    # cost: the milling stage (its Loop time, wall) and the CPU of the whole run shared out by
    # the stages' loop times
    r["wall_per_sim_s"] = mill["loop_s"] / milling_s
    r["cpu_per_sim_s"] = timing["cpu_s"] * (mill["loop_s"] / total_loop) / milling_s
    r["particle_steps_per_wall_s"] = mill["steps"] * mill["atoms"] / mill["loop_s"]
    # per particle-step: the cores held (np x wall, what a cluster books) and the CPU used
    # (the same on an idle machine; below it on a shared one)
    r["core_s_per_particle_step_wall"] = r["np"] * mill["loop_s"] / (mill["steps"] * mill["atoms"])
    r["core_s_per_particle_step"] = r["cpu_per_sim_s"] * milling_s / (mill["steps"] * mill["atoms"])
    r["run_wall_s"], r["run_cpu_s"] = timing["wall_s"], timing["cpu_s"]
    # removal per kernel over the milling (pct_removed, % of its mass at the milling start)
    rate = final["pct_removed"] / milling_s
    r["removal_pct_per_s"] = 100 * final["removed_kg"].sum() / mass0 / milling_s
    r["kernel_rate_mean_pct_per_s"] = rate.mean()
    r["kernel_rate_sd_pct_per_s"] = rate.std(ddof=1)
    r["kernel_rate_cv"] = rate.std(ddof=1) / rate.mean() if rate.mean() > 0 else float("nan")
    r["kernel_rate_p50_pct_per_s"] = rate.median()
    r["kernel_rate_p90_pct_per_s"] = rate.quantile(0.9)
    r["kernels_untouched_fraction"] = float((final["removed_kg"] == 0).mean())
    # removal on each mesh and between kernels: the last line of removal.txt, at the milling's end
    rem = read_table(folder, "removal.txt").iloc[-1]
    removed = rem["removed_kg"]
    r["removed_kg"] = removed
    for name in meshes():
        r[f"share_{name}"] = rem[f"{name}_kg"] / removed if removed > 0 else float("nan")
    r["share_kernel_kernel"] = rem["kernel_kernel_kg"] / removed if removed > 0 else float("nan")
    # along the shaft: removal of the kernels by where they are at the end, in the zones of the
    # slice (the discs at -/+ spacing/2, of thickness t)
    s, t = float(info["disc_spacing_m"]), float(info["disc_thickness_m"])
    edges = [-s, -s / 2 - t / 2, -s / 2 + t / 2, s / 2 - t / 2, s / 2 + t / 2, s]
    zone = pd.cut(final["x"], edges, labels=["end_lo-disc_1", "disc_1", "between", "disc_2", "disc_2-end_hi"],
                  include_lowest=True)
    by_zone = final.groupby(zone, observed=False)["removed_kg"].agg(["sum", "count"])
    for z, row in by_zone.iterrows():
        r[f"zone_{z}_share"] = row["sum"] / removed if removed > 0 else float("nan")
        r[f"zone_{z}_kernels"] = int(row["count"])
    # the largest overlap of the softened contacts, from each kernel's largest normal energy
    # (energy_max_j: the energy stored at maximum compression, Hertz on a wall, E* = E / 1.001 with
    # walls ten times stiffer, nu 0.3): delta = (15 E_n / (8 E* sqrt R))^(2/5)
    e_star = youngs / ((1 - 0.3 ** 2) * (1 + 0.1))
    R = final["initial_radius"]
    delta = (15 * final["energy_max_j"] / (8 * e_star * np.sqrt(R))) ** 0.4
    r["overlap_max_over_r"] = float((delta / R).max())
    r["overlap_p99_over_r"] = float((delta / R).quantile(0.99))
    r["approach_speed_max_m_s"] = float(np.sqrt(2 * final["energy_max_j"] / final["mass"]).max())
    r["rayleigh_s"] = math.pi * R.mean() * math.sqrt(1265 / (youngs / 2.6)) / (0.1631 * 0.3 + 0.8766)
    r["dt_over_rayleigh"] = r["dt_s"] / r["rayleigh_s"]
    # the loads (fix abrasive/wear's columns 6-8), against the weakest published strengths
    for col, name in (("force_max_n", "force_sim"), ("force_true_max_n", "force_true"),
                      ("energy_max_j", "energy")):
        r[f"{name}_max"] = float(final[col].max())
        r[f"{name}_p99"] = float(final[col].quantile(0.99))
        r[f"{name}_median"] = float(final[col].median())
    strengths = pd.read_csv(STRENGTHS)
    forces = strengths[strengths["unit"] == "N"]
    energies = strengths[strengths["unit"] == "J"]
    r["weakest_force_n"] = float(forces["value"].min())
    r["weakest_energy_j"] = float(energies["value"].min())
    r["force_margin"] = r["weakest_force_n"] / r["force_true_max"]
    r["energy_margin"] = r["weakest_energy_j"] / r["energy_max"]
    # power: the torque about the shaft on the discs and the shaft (torque.txt, each line the
    # average of every step of its interval), P = -omega sum; per tonne of the charge
    tq = read_table(folder, "torque.txt")
    driven = tq["disc_1_n_m"] + tq["disc_2_n_m"] + tq["shaft_n_m"]
    r["torque_n_m"] = float(-driven.mean())
    r["torque_sd_n_m"] = float(driven.std(ddof=1))
    r["torque_barrel_n_m"] = float(tq["barrel_n_m"].mean())
    r["power_w"] = omega * r["torque_n_m"]
    r["power_kw_per_t"] = r["power_w"] / 1000 / (mass0 / 1000)
    r["energy_kwh_per_t_per_pct"] = (r["power_kw_per_t"] / r["removal_pct_per_s"] / 3600
                                    if r["removal_pct_per_s"] > 0 else float("nan"))
    # frictional work of the kernels' sliding contacts (friction_work_j: a kernel-kernel contact adds
    # to both kernels): part of what the motor gives, the rest goes to damping and rolling
    r["friction_work_rate_w"] = float(final["friction_work_j"].sum()) / milling_s
    return r


def mill_estimate(r: Dict[str, object]) -> List[dict]:
    """Core-hours of one residence time of the whole continuous mill, from the cost measured."""
    values = {}
    for line in (ROOT / "meshes" / "dehuller" / "geometry.in").read_text().splitlines():
        words = line.split()
        if len(words) >= 4 and words[0] == "variable" and words[2] == "equal":
            values[words[1].replace("mesh_dh_", "")] = float(words[3])
    R, a, rd, t = values["barrel_radius"], values["shaft_radius"], values["disc_radius"], values["disc_thickness"]
    nd, s = values["n_discs"], values["disc_spacing"]
    free = math.pi * (R ** 2 - a ** 2) * nd * s - nd * math.pi * (rd ** 2 - a ** 2) * t
    v_kernel = r["charge_kg"] / r["kernels"] / 1265
    kernels = MILL_FILL * BULK_FRACTION * free / v_kernel
    rows = []
    for tau in RESIDENCE_S:
        steps = tau / r["dt_s"]
        # the cost per particle-step of the slice's own measurement (CPU, np 1): the mill's
        # meshes are 10 times the slice's, a cost it does not count (README.md)
        core_h = r["core_s_per_particle_step"] * kernels * steps / 3600
        rows.append({"kernels": kernels, "residence_s": tau, "steps": steps, "core_hours": core_h,
                     "wall_hours_np2": core_h / 2, "fits": core_h / 2 <= HOURS_AVAILABLE})
    return rows


def plot(results: List[dict], finals: Dict[int, pd.DataFrame], loads: Dict[int, pd.DataFrame],
         torques: Dict[int, pd.DataFrame], out: Path) -> None:
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for np_, f in finals.items():
        rate = f["pct_removed"] / results[0]["milling_s"]
        ax[0].hist(rate, bins=40, histtype="step", label=f"np {np_}")
        ax[1].plot(np.sort(f["x"]), np.linspace(0, 1, len(f)), label=f"np {np_} kernels")
        order = np.argsort(f["x"].to_numpy())
        ax[1].plot(f["x"].to_numpy()[order], np.cumsum(f["removed_kg"].to_numpy()[order]) / f["removed_kg"].sum(),
                   "--", label=f"np {np_} removal")
    ax[0].set_yscale("log")
    ax[0].set_xlabel("removal rate of a kernel, % of its mass per s")
    ax[0].set_ylabel("kernels")
    ax[0].legend()
    ax[1].set_xlabel("x along the shaft at the end, m (discs at -/+ 0.0225)")
    ax[1].set_ylabel("cumulative fraction")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "removal.png", dpi=120)
    plt.close(fig)

    strengths = pd.read_csv(STRENGTHS)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for np_, f in finals.items():
        for a, col in ((ax[0], "force_true_max_n"), (ax[1], "energy_max_j")):
            v = np.sort(f[col].to_numpy())
            a.plot(v, 1 - np.arange(len(v)) / len(v), label=f"kernels' largest, np {np_}")
    for a, unit in ((ax[0], "N"), (ax[1], "J")):
        for _, row in strengths[strengths["unit"] == unit].iterrows():
            a.axvline(row["value"], color="0.6", lw=0.8)
    log_axes(ax[0], "true-stiffness force F_true, N (grey: published strengths)", "fraction of kernels at or above")
    log_axes(ax[1], "normal energy E_n, J (grey: published strengths)", "fraction of kernels at or above")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "loads.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    for np_, tq in torques.items():
        ax.plot(tq["t_s"], -(tq["disc_1_n_m"] + tq["disc_2_n_m"] + tq["shaft_n_m"]),
                label=f"discs and shaft, np {np_}")
        ax.plot(tq["t_s"], tq["barrel_n_m"], ":", label=f"barrel, np {np_}")
    ax.set_xlabel("milling time, s")
    ax.set_ylabel("torque about the shaft, N m")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "torque.png", dpi=120)
    plt.close(fig)


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    variables = dict(args.var)
    if not args.no_run:
        launch.check_launcher()
        for np_ in args.np:
            run_deck(run_folder(args.runs_dir, np_), np_, variables)
    results, finals, loads, torques = [], {}, {}, {}
    for np_ in args.np:
        folder = run_folder(args.runs_dir, np_)
        results.append(analyse(folder))
        finals[np_] = read_kernels(folder)
        loads[np_] = read_load_histograms(folder / "forces.txt")
        torques[np_] = read_table(folder, "torque.txt")
    rows = [{"run": f"np{r['np']}", "quantity": k, "value": v} for r in results for k, v in r.items()]
    for r in results[:1]:
        for m in mill_estimate(r):
            for k, v in m.items():
                rows.append({"run": f"mill_{int(m['residence_s'])}s_from_np{r['np']}", "quantity": k, "value": v})
    # the contact spectra: samples at or above each decade of F_true, per kind, of the first run
    spec = loads[args.np[0]]
    ft = spec[spec["quantity"] == "force_true_n"]
    for kind, g in ft.groupby("kind"):
        for edge in (1.0, 3.16, 10.0, 31.6):
            rows.append({"run": f"np{args.np[0]}", "quantity": f"samples_force_true_ge_{edge:g}N_{kind}",
                         "value": float(g[g["low"] >= edge * 0.999]["value"].sum())})
    table = pd.DataFrame(rows)
    table.to_csv(args.out / "results.csv", index=False)
    plot(results, finals, loads, torques, args.out)
    for r in results:
        print(f"np {r['np']}: {r['kernels']} kernels, {r['milling_s']:g} s milled; "
              f"{r['wall_per_sim_s']:.0f} s wall / simulated s, {r['core_s_per_particle_step']:.3g} core-s / particle-step; "
              f"removal {r['removal_pct_per_s']:.4g} %/s (kernels cv {r['kernel_rate_cv']:.2f}); "
              f"power {r['power_w']:.3g} W, {r['power_kw_per_t']:.3g} kW/t; "
              f"largest overlap {r['overlap_max_over_r']:.3f} R; F_true max {r['force_true_max']:.3g} N "
              f"(weakest strength {r['weakest_force_n']:g} N: {r['force_margin']:.2g} times it), "
              f"E_n max {r['energy_max']:.3g} J (weakest {r['weakest_energy_j']:g} J: {r['energy_margin']:.2g} times it)")
    for m in mill_estimate(results[0]):
        print(f"mill: {m['kernels']:.3g} kernels, residence {m['residence_s']:g} s: "
              f"{m['core_hours']:.3g} core-hours, {m['wall_hours_np2']:.3g} h at np 2 "
              f"({'fits' if m['fits'] else 'does not fit'} in {HOURS_AVAILABLE:g} h)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
