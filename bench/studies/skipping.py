#!/usr/bin/python3
"""What skipping the closed pores costs in accuracy and saves in time, on a borehole case.

    skipping.py BUILD_BIN_DIR OUT_DIR [--case borehole_paper] [--wake 0.001,0.01,0.05,0.5]
                [--threads 1] [--bonds-time T]

Runs the case with `lbm.skip_closed_pores = false` (the reference) and then with it true at each
wake distance (`lbm.pore_wake`, lattice spacings a grain beside a closed pore may move before the
pore wakes), one run at a time, and writes OUT_DIR/skipping.{csv,png,md}:

  - breakdown pressure and broken bonds at a fixed time (default: the end), and their relative
    difference from the reference;
  - wall time, and the LBM's compute time from the orchestrator's closing table;
  - the LBM's updated nodes averaged over the windows, as a fraction of the reference's, against
    the ratio of the LBM compute times (the step time should follow the active nodes).

The LBM runs on `--threads` threads (1 by default, so the DEM has the other core).
"""
import re
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

STUDY = "skipping"


def options(ap):
    ap.add_argument("--case", default="borehole_paper", help="a borehole case in cases/")
    ap.add_argument("--wake", default="0.001,0.01,0.05,0.5", help="wake distances to run, lattice spacings")
    ap.add_argument("--threads", type=int, default=1, help="LBM threads")
    ap.add_argument("--bonds-time", type=float, default=None,
                    help="model time at which the broken bonds are counted (default: the case's end time)")


def lbm_compute(stdout, name):
    """The LBM compute seconds of the orchestrator's closing table."""
    m = re.search(r"^LBM compute\s+([0-9.]+)", stdout, re.M)
    if not m:
        raise common.RunFailed("run %s printed no 'LBM compute' line" % name)
    return float(m.group(1))


def main():
    args = common.parse_args(__doc__, options)
    case = common.case_path(args.case)
    with open(case, "rb") as f:
        end_time = tomllib.load(f)["coupling"]["end_time"]
    bonds_time = args.bonds_time if args.bonds_time is not None else end_time
    wakes = [float(w) for w in args.wake.split(",")]
    folders = common.RunFolders(args, STUDY)
    version = common.solver_version(args.bin)
    common.log("%s: %s on %s, wake distances %s, bonds counted at t = %g"
               % (STUDY, version, args.case, wakes, bonds_time))

    rows = []
    for wake in [None] + wakes:
        name = "off" if wake is None else "wake%g" % wake
        sets = {"lbm.threads": args.threads, "lbm.skip_closed_pores": "false" if wake is None else "true"}
        if wake is not None:
            sets["lbm.pore_wake"] = wake
        run_dir = folders(name)
        res = common.run(args.bin, "orchestrator", case, sets, run_dir, name, args.timeout)
        m = common.fracture_measures(run_dir, name, end_time, bonds_time)
        rows.append(dict(m, name=name, wake=("" if wake is None else wake), wall_s=res["wall_s"],
                         cpu_s=res["cpu_s"], lbm_s=lbm_compute(res["stdout"], name), version=version))
        common.log("  %-10s %7.1f s wall, LBM %7.1f s, mean active nodes %9.0f, breakdown %.5g, bonds %d"
                   % (name, res["wall_s"], rows[-1]["lbm_s"], m["mean_active_nodes"],
                      m["breakdown_pressure"], m["broken_bonds"]))

    ref = rows[0]
    for r in rows:
        r["diff_pressure"] = (r["breakdown_pressure"] - ref["breakdown_pressure"]) / ref["breakdown_pressure"]
        r["diff_bonds"] = (r["broken_bonds"] - ref["broken_bonds"]) / max(ref["broken_bonds"], 1)
        r["active_fraction"] = r["mean_active_nodes"] / ref["mean_active_nodes"]
        r["lbm_ratio"] = r["lbm_s"] / ref["lbm_s"]
        r["ratio_over_fraction"] = r["lbm_ratio"] / r["active_fraction"]
        r["speedup"] = ref["wall_s"] / r["wall_s"]
        r["within_1pc"] = abs(r["diff_pressure"]) <= 0.01 and abs(r["diff_bonds"]) <= 0.01

    skipped = rows[1:]
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    for ax, key, what in ((axes[0], "diff_pressure", "breakdown pressure"),
                          (axes[1], "diff_bonds", "broken bonds at t = %g" % bonds_time)):
        errors = [abs(r[key]) for r in skipped]
        front = common.pareto_front([r["wall_s"] for r in skipped], errors)
        pts = [dict(r, error=e, group="pore_wake %g" % r["wake"], label="%g" % r["wake"], front=i in front)
               for i, (r, e) in enumerate(zip(skipped, errors))]
        common.plot_pareto(ax, pts, "front", "%s with closed pores skipped: %s" % (args.case, what),
                           "relative difference from skipping off",
                           reference=dict(ref, label="skipping off"))
        ax.axhline(0.01, color="tab:red", lw=0.8, ls=":", label="1 %")
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(args.out / (STUDY + ".png"), dpi=110)
    plt.close(fig)

    columns = ["name", "wake", "wall_s", "cpu_s", "lbm_s", "mean_active_nodes", "active_fraction",
               "lbm_ratio", "ratio_over_fraction", "speedup", "t_first_break", "breakdown_pressure",
               "diff_pressure", "broken_bonds", "diff_bonds", "within_1pc", "version"]
    common.write_csv(args.out / (STUDY + ".csv"), rows, columns)
    common.write_markdown(
        args.out / (STUDY + ".md"), rows,
        ["name", "wall_s", "speedup", "lbm_s", "active_fraction", "lbm_ratio", "breakdown_pressure",
         "diff_pressure", "broken_bonds", "diff_bonds", "within_1pc"],
        ["run", "wall [s]", "speed-up", "LBM [s]", "active nodes / off", "LBM time / off",
         "breakdown pressure", "rel. diff.", "bonds (t = %g)" % bonds_time, "rel. diff.", "within 1 %"],
        "%s; %s, LBM threads %d" % (version, args.case, args.threads))
    common.log("%s: wrote %s.csv, .png, .md in %s" % (STUDY, STUDY, args.out))
    folders.cleanup()


if __name__ == "__main__":
    common.main_guard(main)
