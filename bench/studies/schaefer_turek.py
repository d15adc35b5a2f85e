#!/usr/bin/python3
"""Drag error against wall time for cases/schaefer_turek_2d1 (lbm_solver alone).

    schaefer_turek.py BUILD_BIN_DIR OUT_DIR [--ny 41,57,82,115,164,230] [--variants bgk:float,...]

Sweeps the resolution (lattice nodes across the channel, ny) for BGK and TRT collisions in float
and double precision, and writes OUT_DIR/schaefer_turek.{csv,png,md}: the relative drag error
|C_D - 5.5795| / 5.5795 against wall time, with the Pareto front.

Scaling: tau is kept at the case's value (diffusive scaling, dt ~ dx^2). With tau fixed the lattice
viscosity, hence the relaxation and the position of the Yu walls relative to the nodes, is the
same at every resolution, so the error is a clean function of dx; the lattice Mach number falls
with dx, so the compressibility error (~ Ma^2 ~ dx^2) converges at the same order as the space
error. Keeping the lattice velocity fixed instead (acoustic scaling) would drive tau towards 1/2
on fine lattices and leave a Mach error that never converges.

C_D: the force on the disc oscillates while the pressure waves of the start-up ring between the
inlet and the outlet (by several per cent still at t = 10); C_D is the time mean of fx0 over the
second half of the run, not the value at the end. (Each row of lbm_series.csv is the mean force
over the steps since the previous row, so the last row of a run with the case's series_every is
a block mean that still carries the oscillation.) The script also records the drift of that mean
(the last quarter against the last half) so a too-short run shows up in the CSV.
"""
import math
import re
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

# Schafer & Turek (1996), benchmark 2D-1 (REFERENCES.md): the drag coefficient at Re = 20.
CD_REFERENCE = 5.5795
STUDY = "schaefer_turek"


def options(ap):
    ap.add_argument("--ny", default="41,57,82,115,164,230",
                    help="lattice nodes across the channel; dx = height / ny (D = 0.1/dx = ny/4.1 nodes)")
    ap.add_argument("--variants", default="bgk:float,bgk:double,trt:float,trt:double",
                    help="collision:precision pairs")
    ap.add_argument("--end-time", type=float, default=None, help="simulated time (default: the case's)")
    ap.add_argument("--sample", type=float, default=0.01,
                    help="model time between rows of lbm_series.csv (the drag is averaged over them)")


def derived(text, key):
    m = re.search(r"lbm: %s = ([-+0-9.eE]+)" % re.escape(key), text)
    if not m:
        raise common.RunFailed("--check printed no '%s'" % key)
    return float(m.group(1))


def main():
    args = common.parse_args(__doc__, options)
    case = common.case_path("schaefer_turek_2d1")
    with open(case, "rb") as f:
        lbm = tomllib.load(f)["lbm"]
    width, height = lbm["nx"] * lbm["dx"], lbm["ny"] * lbm["dx"]
    disc = lbm["disc"][0]
    diameter = 2 * disc["r"]
    if lbm["left"].get("profile") != "parabolic":
        raise common.RunFailed("the case's inlet is no longer parabolic: U_mean = 2/3 U_max does not hold")
    u_mean = 2.0 / 3.0 * lbm["left"]["velocity"][0]
    rho = lbm.get("rho", 1.0)
    cd_per_force = 2.0 / (rho * u_mean ** 2 * diameter)
    end_time = args.end_time or lbm["end_time"]
    avg_from = 0.5 * end_time
    variants = [tuple(v.split(":")) for v in args.variants.split(",")]
    nys = [int(n) for n in args.ny.split(",")]
    folders = common.RunFolders(args, STUDY)
    version = common.solver_version(args.bin)
    common.log("%s: %s, %d resolutions x %d variants, tau = %g fixed, t = %g, C_D averaged over t > %g"
               % (STUDY, version, len(nys), len(variants), lbm["tau"], end_time, avg_from))

    rows = []
    for ny in nys:
        dx = height / ny
        # The height is exact (the blockage sets the drag); the length is rounded to whole nodes,
        # off by under half a node at the outlet, 2.0 downstream of the disc, where it barely matters.
        nx = int(round(width / dx))
        for collision, precision in variants:
            name = "ny%d_%s_%s" % (ny, collision, precision)
            sets = {"lbm.nx": nx, "lbm.ny": ny, "lbm.dx": repr(dx), "lbm.collision": collision,
                    "lbm.precision": precision, "lbm.threads": 1, "lbm.end_time": end_time}
            text = common.check(args.bin, "lbm_solver", case, sets, name)
            dt = derived(text, "dt")
            sets["lbm.series_every"] = max(1, int(round(args.sample / dt)))
            run_dir = folders(name)
            res = common.run(args.bin, "lbm_solver", case, sets, run_dir, name, args.timeout)
            series = common.read_csv(run_dir / "lbm_series.csv", name)
            t = [float(r["time"]) for r in series]
            fx = [float(r["fx0"]) for r in series]
            steps = [int(r["step"]) for r in series]
            if t[-1] < end_time * (1 - 1e-9):
                raise common.RunFailed("run %s stopped at t = %g before %g" % (name, t[-1], end_time))
            # Each row's force is the mean over the steps since the previous row, and a row can be
            # short where a field output falls between rows: weight each row by its steps, so the
            # result is the time mean over the window whatever series_every is.
            weights = [s - p for s, p in zip(steps, [0] + steps[:-1])]

            def mean_after(t_from):
                pairs = [(f, w) for tt, f, w in zip(t, fx, weights) if tt > t_from + 1e-12]
                if len(pairs) < 10:
                    raise common.RunFailed("run %s: too few series rows after t = %g to average (%d)"
                                           % (name, t_from, len(pairs)))
                return sum(f * w for f, w in pairs) / sum(w for _, w in pairs)

            cd = common.finite(cd_per_force * mean_after(avg_from), "C_D", name)
            cd_quarter = cd_per_force * mean_after(0.5 * (avg_from + end_time))
            row = {
                "collision": collision, "precision": precision, "ny": ny, "nx": nx, "dx": dx,
                "D_nodes": diameter / dx, "tau": lbm["tau"], "dt": dt, "steps": int(round(end_time / dt)),
                "wall_s": res["wall_s"], "cpu_s": res["cpu_s"],
                "mlups": nx * ny * end_time / dt / res["wall_s"] / 1e6,
                "C_D": cd, "C_D_last_row": cd_per_force * fx[-1],
                "error": abs(cd - CD_REFERENCE) / CD_REFERENCE,
                "avg_drift": abs(cd_quarter - cd) / CD_REFERENCE,
            }
            rows.append(row)
            flag = ""
            if row["avg_drift"] > 0.2 * row["error"]:
                flag = "  (averaging drift above a fifth of the error: run longer)"
            common.log("  %-22s D=%5.1f  %7.2f s wall %7.2f s CPU  C_D %.5f  error %.3e  drift %.1e%s"
                       % (name, row["D_nodes"], row["wall_s"], row["cpu_s"], cd, row["error"],
                          row["avg_drift"], flag))

    front = common.pareto_front([r["wall_s"] for r in rows], [r["error"] for r in rows])
    for i, r in enumerate(rows):
        r["pareto"] = i in front
        r["group"] = "%s %s" % (r["collision"].upper(), r["precision"])
        r["label"] = "%s D=%.0f" % (r["group"], r["D_nodes"])
        r["version"] = version
    columns = ["collision", "precision", "ny", "nx", "dx", "D_nodes", "tau", "dt", "steps", "wall_s",
               "cpu_s", "mlups", "C_D", "C_D_last_row", "error", "avg_drift", "pareto", "version"]
    common.write_csv(args.out / (STUDY + ".csv"), rows, columns)

    fig, ax = plt.subplots(figsize=(8, 5.5))
    common.plot_pareto(ax, rows, "pareto",
                       "Schafer-Turek 2D-1: drag error against wall time (tau = %g fixed, t = %g, "
                       "one thread)" % (lbm["tau"], end_time),
                       "|C_D - %.4f| / %.4f" % (CD_REFERENCE, CD_REFERENCE))
    fig.tight_layout()
    fig.savefig(args.out / (STUDY + ".png"), dpi=110)
    plt.close(fig)

    table = sorted(rows, key=lambda r: (r["ny"], r["collision"], r["precision"]))
    for r in table:
        r["front"] = "yes" if r["pareto"] else ""
    common.write_markdown(
        args.out / (STUDY + ".md"), table,
        ["collision", "precision", "D_nodes", "nx", "ny", "steps", "wall_s", "cpu_s", "C_D", "C_D_last_row",
         "error", "avg_drift", "front"],
        ["collision", "precision", "D [nodes]", "nx", "ny", "steps", "wall [s]", "CPU [s]",
         "C_D (mean t > %g)" % avg_from, "C_D (last %g before t = %g)" % (args.sample, end_time), "rel. error", "avg. drift",
         "Pareto"],
        "%s; tau = %g fixed; reference C_D = %.4f" % (version, lbm["tau"], CD_REFERENCE))
    common.log("%s: wrote %s.csv, .png, .md in %s; Pareto front: %s"
               % (STUDY, STUDY, args.out, ", ".join(rows[i]["label"] for i in front)))
    folders.cleanup()


if __name__ == "__main__":
    common.main_guard(main)
