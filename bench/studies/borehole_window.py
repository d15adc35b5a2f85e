#!/usr/bin/python3
"""How long a coupling window cases/borehole_small takes before the explicit coupling fails.

    borehole_window.py BUILD_BIN_DIR OUT_DIR [--steps-per-window 1,2,4,8,16,24,32]
                       [--schemes serial,parallel]

Sweeps coupling.lbm_steps_per_window (the window, in LBM steps; the DEM cuts each window into
as many steps as its stability needs) and coupling.scheme, and writes
OUT_DIR/borehole_window.{csv,png,md}. Each solver holds the other's last answer over a window,
and only the fluid's drag on a disc's own motion is taken implicitly: the rest of the fluid's
answer (the pressure in a one-node pore that a small disc squeezes) is explicit, so past some
window the pair oscillates with a growing amplitude. What each run is judged by:

  - broken bonds at the case's end time, against the run of one LBM step a window, serial (the
    case's own set-up): the count moves by a few per cent under any small change (the case
    README), so a larger difference is the coupling's;
  - the largest kinetic energy of the rock over the run (series.csv, kinetic_energy) over the
    reference run's: a growing oscillation shows here first;
  - how it ended: done, or the solver's error (the lattice refuses a Mach number past its limit).
"""
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

STUDY = "borehole_window"


def options(ap):
    ap.add_argument("--steps-per-window", default="1,2,4,8,16,24,32",
                    help="coupling.lbm_steps_per_window values; the run of the first, serial, is the reference")
    ap.add_argument("--schemes", default="serial,parallel", help="coupling.scheme values")


def measures(run_dir, name):
    series = common.read_csv(Path(run_dir) / "series.csv", name)
    return {"t_end": float(series[-1]["time"]), "windows": len(series),
            "window": float(series[0]["time"]),
            "broken_bonds": int(series[-1]["broken_bonds"]),
            "max_kinetic": max(float(r["kinetic_energy"]) for r in series),
            "max_mach": max(float(r["max_mach"]) for r in series)}


def last_error(text):
    """What stopped a run, short: the lattice's Mach number where it names one."""
    lines = [line for line in text.splitlines() if "unstable" in line or "run failed" in line]
    mach = re.findall(r"Mach = ([0-9.]+) \(limit", lines[-1]) if lines else []
    if mach:  # on the line that stopped the run, not the set-up's printout
        return "the lattice's Mach number reached %s" % mach[-1]
    return lines[-1].strip() if lines else "failed"


def main():
    args = common.parse_args(__doc__, options)
    case = common.case_path("borehole_small")
    counts = [int(n) for n in args.steps_per_window.split(",")]
    schemes = args.schemes.split(",")
    folders = common.RunFolders(args, STUDY)
    version = common.solver_version(args.bin)
    common.log("%s: %s, lbm_steps_per_window %s, schemes %s" % (STUDY, version, counts, schemes))
    rows = []
    for scheme in schemes:
        for n in counts:
            name = "%s_n%d" % (scheme, n)
            run_dir = folders(name)
            sets = {"coupling.lbm_steps_per_window": n, "coupling.scheme": '"%s"' % scheme}
            try:
                res = common.run(args.bin, "orchestrator", case, sets, run_dir, name, args.timeout)
                row = dict(measures(run_dir, name), status="done", wall_s=res["wall_s"])
            except common.RunFailed as e:
                # An unstable run is a result here: where it stopped, and why.
                row = dict(measures(run_dir, name), status=last_error(str(e)), wall_s=float("nan"))
            row.update(scheme=scheme, steps_per_window=n, version=version)
            rows.append(row)
            common.log("  %-12s t_end %8.3f  bonds %5d  max KE %.3g  max Mach %.3f  %s"
                       % (name, row["t_end"], row["broken_bonds"], row["max_kinetic"],
                          row["max_mach"], row["status"]))
    ref = rows[0]
    for r in rows:
        r["reference"] = r is ref
        r["bonds_ratio"] = r["broken_bonds"] / max(ref["broken_bonds"], 1)
        r["kinetic_ratio"] = r["max_kinetic"] / ref["max_kinetic"]
        r["ended"] = "done" if r["status"] == "done" else "stopped at t = %.4g: %s" % (
            r["t_end"], r["status"])

    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    for scheme, marker in zip(schemes, "os^v"):
        mine = [r for r in rows if r["scheme"] == scheme]
        for ax, key in ((axes[0], "bonds_ratio"), (axes[1], "kinetic_ratio")):
            ax.plot([r["steps_per_window"] for r in mine], [r[key] for r in mine], marker + "-",
                    label=scheme)
            for r in mine:
                if r["status"] != "done":
                    ax.annotate("stopped", (r["steps_per_window"], r[key]), fontsize=8)
    axes[0].set_ylabel("broken bonds at the end over the reference's")
    axes[1].set_ylabel("largest kinetic energy over the reference's")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xscale("log", base=2)
        ax.set_xlabel("LBM steps per coupling window")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("borehole_small: the coupling window (reference: 1 step, serial)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out / (STUDY + ".png"), dpi=110)
    plt.close(fig)

    columns = ["scheme", "steps_per_window", "window", "windows", "t_end", "wall_s", "broken_bonds",
               "bonds_ratio", "max_kinetic", "kinetic_ratio", "max_mach", "status", "reference",
               "version"]
    common.write_csv(args.out / (STUDY + ".csv"), rows, columns)
    common.write_markdown(
        args.out / (STUDY + ".md"), rows,
        ["scheme", "steps_per_window", "window", "wall_s", "broken_bonds", "bonds_ratio",
         "kinetic_ratio", "max_mach", "ended"],
        ["scheme", "LBM steps a window", "window", "wall [s]", "broken bonds", "over ref.",
         "largest KE over ref.", "largest Mach", "ended"],
        "%s; reference: 1 LBM step a window, serial" % version)
    common.log("%s: wrote %s.csv, .png, .md in %s" % (STUDY, STUDY, args.out))
    folders.cleanup()


if __name__ == "__main__":
    common.main_guard(main)
