#!/usr/bin/python3
"""Breakdown pressure and broken bonds against wall time for cases/borehole_small (orchestrator).

    borehole.py BUILD_BIN_DIR OUT_DIR [--nx 100,150,200,300,400,600,800,1000] [--bonds-time T]

Sweeps the lattice resolution (nx = ny nodes across the 25 x 25 box) with the physical set-up
unchanged, and writes OUT_DIR/borehole.{csv,png,md}:

  - breakdown pressure: the borehole pressure (series.csv, borehole_pressure, interpolated in
    time) when the first bond breaks (the first row of the event table /events/time in dem.h5);
  - broken bonds at a fixed time (series.csv, broken_bonds; by default at the case's end time).

Both are compared with the finest run of the sweep (there is no exact value), which is itself
left out of the front.

The same physical set-up at every dx: the fluid's viscosity nu and sound speed
c_s = dx / (sqrt(3) dt) are model parameters (the rock breaks at a pressure well below the
weakly compressible limit rho c_s^2 / 10, see the case README), so dt must scale with dx
(acoustic scaling). With nu = (tau - 1/2) dx^2 / (3 dt) fixed, that is
tau - 1/2 = (tau_0 - 1/2) dx_0 / dx, with tau_0 and dx_0 the case's. The coupling stays at one
LBM step per window, so the DEM step follows the window (it is far below the DEM's stable step).
"""
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

STUDY = "borehole"


def options(ap):
    ap.add_argument("--nx", default="100,150,200,300,400,600,800,1000",
                    help="lattice nodes across the box (dx = width / nx); the largest is the reference")
    ap.add_argument("--bonds-time", type=float, default=None,
                    help="model time at which the broken bonds are counted (default: the case's end time)")


def main():
    args = common.parse_args(__doc__, options)
    case = common.case_path("borehole_small")
    with open(case, "rb") as f:
        c = tomllib.load(f)
    lbm = c["lbm"]
    width, height = lbm["nx"] * lbm["dx"], lbm["ny"] * lbm["dx"]
    dx0, tau0 = lbm["dx"], lbm["tau"]
    end_time = c["coupling"]["end_time"]
    bonds_time = args.bonds_time if args.bonds_time is not None else end_time
    if not 0 < bonds_time <= end_time:
        raise common.RunFailed("--bonds-time %g is outside the run (0, %g]" % (bonds_time, end_time))
    nxs = sorted(int(n) for n in args.nx.split(","))
    folders = common.RunFolders(args, STUDY)
    version = common.solver_version(args.bin)
    common.log("%s: %s, nx %s, tau - 1/2 scaled with 1/dx (acoustic scaling), bonds counted at t = %g"
               % (STUDY, version, nxs, bonds_time))

    rows = []
    for nx in nxs:
        dx = width / nx
        ny = int(round(height / dx))
        tau = 0.5 + (tau0 - 0.5) * dx0 / dx
        name = "nx%d" % nx
        # The lattice itself is measured here, every pore in it (skipping.py measures the skipping).
        sets = {"lbm.nx": nx, "lbm.ny": ny, "lbm.dx": repr(dx), "lbm.tau": repr(tau), "lbm.threads": 1,
                "lbm.skip_closed_pores": "false"}
        run_dir = folders(name)
        res = common.run(args.bin, "orchestrator", case, sets, run_dir, name, args.timeout)
        m = common.fracture_measures(run_dir, name, end_time, bonds_time)
        rows.append(dict(m, nx=nx, ny=ny, dx=dx, tau=tau, wall_s=res["wall_s"], cpu_s=res["cpu_s"],
                         version=version))
        t_first, p_break, bonds = m["t_first_break"], m["breakdown_pressure"], m["broken_bonds"]
        common.log("  %-7s dx %.5f tau %.4f  %7.2f s wall %7.2f s CPU  first break t %.4g p %.5g  "
                   "bonds(t=%g) %d" % (name, dx, tau, res["wall_s"], res["cpu_s"], t_first, p_break,
                                       bonds_time, bonds))

    ref = rows[-1]  # the finest lattice
    for r in rows:
        r["reference"] = r is ref
        r["diff_pressure"] = (r["breakdown_pressure"] - ref["breakdown_pressure"]) / ref["breakdown_pressure"]
        r["diff_bonds"] = (r["broken_bonds"] - ref["broken_bonds"]) / max(ref["broken_bonds"], 1)
        r["error_pressure"], r["error_bonds"] = abs(r["diff_pressure"]), abs(r["diff_bonds"])
        r["group"] = "nx=%d (dx=%.4g)" % (r["nx"], r["dx"])
        r["label"] = "nx=%d" % r["nx"]
    others = rows[:-1]
    fig, axes = plt.subplots(1, 3, figsize=(19, 5.5))
    for ax, key, what in ((axes[0], "error_pressure", "breakdown pressure"),
                          (axes[1], "error_bonds", "broken bonds at t = %g" % bonds_time)):
        front = common.pareto_front([r["wall_s"] for r in others], [r[key] for r in others])
        flag = "pareto_" + key.split("_")[1]
        pts = []
        for i, r in enumerate(others):
            r[flag] = i in front
            pts.append(dict(r, error=r[key]))
        ref[flag] = ""
        common.plot_pareto(ax, pts, flag, "borehole_small: %s against the finest run" % what,
                           "relative difference from nx=%d" % ref["nx"], reference=ref)
    # The values themselves against dx: a difference from the finest run only measures an error
    # if the values settle as dx falls, which this panel shows or refutes.
    ax = axes[2]
    dxs = [r["dx"] for r in rows]
    ax.plot(dxs, [r["breakdown_pressure"] for r in rows], "o-", color="tab:blue")
    ax.set_xscale("log")
    ax.set_xlabel("lattice spacing dx")
    ax.set_ylabel("breakdown pressure", color="tab:blue")
    ax.invert_xaxis()
    ax.grid(True, which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(dxs, [r["broken_bonds"] for r in rows], "s--", color="tab:red")
    ax2.set_ylabel("broken bonds at t = %g" % bonds_time, color="tab:red")
    ax.set_title("borehole_small: the measured values against dx (finer to the right)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out / (STUDY + ".png"), dpi=110)
    plt.close(fig)

    columns = ["nx", "ny", "dx", "tau", "window", "windows", "wall_s", "cpu_s", "t_first_break",
               "breakdown_pressure", "diff_pressure", "broken_bonds", "diff_bonds",
               "broken_bonds_total", "reference", "pareto_pressure", "pareto_bonds", "version"]
    common.write_csv(args.out / (STUDY + ".csv"), rows, columns)
    for r in rows:
        r["front"] = "reference" if r["reference"] else ", ".join(
            w for w, k in (("pressure", "pareto_pressure"), ("bonds", "pareto_bonds")) if r[k])
    common.write_markdown(
        args.out / (STUDY + ".md"), rows,
        ["nx", "dx", "tau", "windows", "wall_s", "cpu_s", "t_first_break", "breakdown_pressure",
         "diff_pressure", "broken_bonds", "diff_bonds", "front"],
        ["nx = ny", "dx", "tau", "windows", "wall [s]", "CPU [s]", "first break t",
         "breakdown pressure", "rel. diff.", "broken bonds (t = %g)" % bonds_time, "rel. diff.",
         "Pareto"],
        "%s; reference: nx = %d" % (version, ref["nx"]))
    common.log("%s: wrote %s.csv, .png, .md in %s" % (STUDY, STUDY, args.out))
    folders.cleanup()


if __name__ == "__main__":
    common.main_guard(main)
