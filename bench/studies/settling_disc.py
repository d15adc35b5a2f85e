#!/usr/bin/python3
"""Terminal-velocity error against wall time for cases/settling_disc (orchestrator, coupled).

    settling_disc.py BUILD_BIN_DIR OUT_DIR [--nx 50,75,100,150,200] [--steps-per-window 1,2,4,8,16,32]
                     [--schemes serial,parallel]

Sweeps the resolution (lattice nodes across the 1-wide box, nx; the box stays 1 x 4), the number
of LBM steps per coupling window (coupling.lbm_steps_per_window: the DEM takes as many steps of
its own as its stability needs within each window, so this is the sub-cycling ratio and sets how
often the two solvers exchange positions and forces) and the coupling scheme (serial: staggered;
parallel: both at once, the DEM with the forces of the previous window). Writes
OUT_DIR/settling_disc.{csv,png,md}.

Terminal velocity (the case README): the mean of |v| = sqrt(2 KE / m) over the rows of series.csv
after t = 2.5, m = rho_s pi r^2. There is no exact value, so the error is measured against the
finest, most tightly coupled run of the sweep (largest nx, fewest LBM steps per window, serial),
which is itself left out of the front; its own error is of the order of the differences between
the two finest resolutions.

Scaling: tau stays at the case's value (diffusive scaling, dt ~ dx^2), as in the case README's
refined run: the lattice Mach number then falls with dx instead of staying at the coarse run's.
A consequence: the same lbm_steps_per_window is a shorter window on a finer lattice.
"""
import math
import re
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

STUDY = "settling_disc"


def options(ap):
    ap.add_argument("--nx", default="50,75,100,150,200", help="lattice nodes across the box (dx = width / nx)")
    ap.add_argument("--steps-per-window", default="1,2,4,8,16,32", help="coupling.lbm_steps_per_window values")
    ap.add_argument("--schemes", default="serial,parallel", help="coupling.scheme values")
    ap.add_argument("--average-from", type=float, default=2.5,
                    help="model time after which |v| is averaged (the case README's choice)")


SUBCYCLING = re.compile(r"sub-cycling: window ([-+0-9.eE]+) = (\d+) LBM steps of ([-+0-9.eE]+) = "
                        r"(\d+) DEM steps of ([-+0-9.eE]+)")


def main():
    args = common.parse_args(__doc__, options)
    case = common.case_path(STUDY)
    with open(case, "rb") as f:
        c = tomllib.load(f)
    lbm, dem = c["lbm"], c["dem"]
    width, height = lbm["nx"] * lbm["dx"], lbm["ny"] * lbm["dx"]
    particle = dem["particle"][0]
    mass = dem["density"] * math.pi * particle["r"] ** 2
    nxs = [int(n) for n in args.nx.split(",")]
    spws = [int(n) for n in args.steps_per_window.split(",")]
    schemes = args.schemes.split(",")
    end_time = c["coupling"]["end_time"]
    if not args.average_from < end_time:
        raise common.RunFailed("--average-from %g is not before the end time %g" % (args.average_from, end_time))
    folders = common.RunFolders(args, STUDY)
    version = common.solver_version(args.bin)
    common.log("%s: %s, nx %s x lbm_steps_per_window %s x %s, tau = %g fixed"
               % (STUDY, version, nxs, spws, schemes, lbm["tau"]))

    rows = []
    for nx in nxs:
        dx = width / nx
        ny = int(round(height / dx))
        if abs(ny * dx - height) > 1e-9 * height:
            raise common.RunFailed("nx = %d does not divide the box %g x %g into square cells" % (nx, width, height))
        for spw in spws:
            for scheme in schemes:
                name = "nx%d_spw%d_%s" % (nx, spw, scheme)
                sets = {"lbm.nx": nx, "lbm.ny": ny, "lbm.dx": repr(dx), "lbm.threads": 1,
                        "coupling.lbm_steps_per_window": spw, "coupling.scheme": scheme}
                run_dir = folders(name)
                res = common.run(args.bin, "orchestrator", case, sets, run_dir, name, args.timeout)
                # The orchestrator prints the sub-cycling it chose (window, DEM steps) as it starts.
                m = SUBCYCLING.search(res["stdout"])
                if not m:
                    raise common.RunFailed("run %s printed no sub-cycling line" % name)
                series = common.read_csv(run_dir / "series.csv", name)
                if float(series[-1]["time"]) < end_time * (1 - 1e-9):
                    raise common.RunFailed("run %s stopped at t = %s" % (name, series[-1]["time"]))
                speeds = [math.sqrt(2 * float(r["kinetic_energy"]) / mass) for r in series
                          if float(r["time"]) > args.average_from]
                if len(speeds) < 5:
                    raise common.RunFailed("run %s: only %d rows after t = %g to average"
                                           % (name, len(speeds), args.average_from))
                v = common.finite(sum(speeds) / len(speeds), "terminal velocity", name)
                rows.append({"nx": nx, "ny": ny, "dx": dx, "D_nodes": 2 * particle["r"] / dx,
                             "lbm_steps_per_window": spw, "scheme": scheme, "window": float(m.group(1)),
                             "dt_lbm": float(m.group(3)), "dem_steps_per_window": int(m.group(4)),
                             "windows": int(round(end_time / float(m.group(1)))),
                             "wall_s": res["wall_s"], "cpu_s": res["cpu_s"], "v_terminal": v,
                             "version": version})
                common.log("  %-24s window %.3g (%d DEM steps)  %7.2f s wall %7.2f s CPU  v %.6f"
                           % (name, float(m.group(1)), int(m.group(4)), res["wall_s"], res["cpu_s"], v))

    # The reference: finest lattice, tightest coupling, serial (no lagged forces).
    ref = next(r for r in rows if r["nx"] == max(nxs) and r["lbm_steps_per_window"] == min(spws)
               and r["scheme"] == ("serial" if "serial" in schemes else schemes[0]))
    for r in rows:
        # The signed difference too: coarse lattices and lagged forces pull in opposite directions
        # and can cancel, which the absolute error alone would hide.
        r["signed_error"] = (r["v_terminal"] - ref["v_terminal"]) / ref["v_terminal"]
        r["error"] = abs(r["signed_error"])
        r["reference"] = r is ref
        r["group"] = "nx=%d %s" % (r["nx"], r["scheme"])
        r["colour"] = nxs.index(r["nx"])
        r["marker"] = "o^sD"[schemes.index(r["scheme"]) % 4]
        r["label"] = "nx=%d N=%d %s" % (r["nx"], r["lbm_steps_per_window"], r["scheme"])
    others = [r for r in rows if not r["reference"]]
    front = common.pareto_front([r["wall_s"] for r in others], [r["error"] for r in others])
    for i, r in enumerate(others):
        r["pareto"] = i in front
    ref["pareto"] = ""
    columns = ["nx", "ny", "dx", "D_nodes", "lbm_steps_per_window", "scheme", "window", "dt_lbm",
               "dem_steps_per_window", "windows", "wall_s", "cpu_s", "v_terminal", "signed_error", "error", "reference",
               "pareto", "version"]
    common.write_csv(args.out / (STUDY + ".csv"), rows, columns)

    fig, ax = plt.subplots(figsize=(9, 6))
    common.plot_pareto(ax, others, "pareto",
                       "settling disc: terminal velocity against the reference run, against wall time\n"
                       "(N = LBM steps per coupling window; tau = %g fixed; one LBM thread)" % lbm["tau"],
                       "|v - v_ref| / v_ref", reference=ref)
    fig.tight_layout()
    fig.savefig(args.out / (STUDY + ".png"), dpi=110)
    plt.close(fig)

    for r in rows:
        r["front"] = "reference" if r["reference"] else ("yes" if r["pareto"] else "")
    common.write_markdown(
        args.out / (STUDY + ".md"), rows,
        ["nx", "D_nodes", "lbm_steps_per_window", "scheme", "window", "dem_steps_per_window", "wall_s",
         "cpu_s", "v_terminal", "signed_error", "front"],
        ["nx", "D [nodes]", "LBM steps / window", "scheme", "window", "DEM steps / window", "wall [s]",
         "CPU [s]", "v terminal", "(v - v_ref) / v_ref", "Pareto"],
        "%s; tau = %g fixed; reference: %s, v = %.6f" % (version, lbm["tau"], ref["label"], ref["v_terminal"]))
    common.log("%s: wrote %s.csv, .png, .md in %s; reference %s v = %.6f; Pareto front: %s"
               % (STUDY, STUDY, args.out, ref["label"], ref["v_terminal"],
                  ", ".join(others[i]["label"] for i in front)))
    folders.cleanup()


if __name__ == "__main__":
    common.main_guard(main)
