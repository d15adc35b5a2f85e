"""What the run-time-against-error studies share: running a solver, timing it, failing loudly,
the Pareto front, the CSV, the plot and the Markdown table.

Every study script is `STUDY.py BUILD_BIN_DIR OUT_DIR [options]` and writes OUT_DIR/STUDY.csv,
OUT_DIR/STUDY.png and OUT_DIR/STUDY.md (the table, ready to paste into the README).
"""
import argparse
import csv
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # the studies run headless; only files are written
import matplotlib.pyplot as plt  # noqa: E402

# bench/studies/common.py -> the repository root, so no path is tied to one machine.
REPO_ROOT = Path(__file__).resolve().parents[2]

# The machine is shared: every solver runs at lower priority so it does not starve other work.
NICE = ["nice", "-n", "10"]


class RunFailed(Exception):
    """A solver run that exited non-zero, timed out or left no usable output."""


def case_path(name):
    path = REPO_ROOT / "cases" / name / "case.toml"
    if not path.is_file():
        raise RunFailed("case %s not found at %s" % (name, path.relative_to(REPO_ROOT)))
    return path


def parse_args(doc, extra=None):
    """BIN OUT plus study-specific options (extra(parser) adds them)."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bin", help="build/bin directory holding lbm_solver, dem_solver, orchestrator")
    ap.add_argument("out", help="directory for the CSV, PNG and Markdown table")
    ap.add_argument("--keep-runs", action="store_true",
                    help="keep every run folder under OUT/runs/ (default: a temporary folder, removed)")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds before one run counts as hung")
    if extra:
        extra(ap)
    args = ap.parse_args()
    args.bin = Path(args.bin).resolve()
    args.out = Path(args.out).resolve()
    for exe in ("lbm_solver", "dem_solver", "orchestrator"):
        if not os.access(args.bin / exe, os.X_OK):
            ap.error("%s has no executable %s" % (args.bin, exe))
    args.out.mkdir(parents=True, exist_ok=True)
    return args


class RunFolders:
    """Where the runs write: a temporary folder removed at the end, or OUT/runs/STUDY kept."""

    def __init__(self, args, study):
        if args.keep_runs:
            self.root = args.out / "runs" / study
            self.root.mkdir(parents=True, exist_ok=True)
            self._tmp = None
        else:
            self._tmp = tempfile.TemporaryDirectory(prefix="hf-%s-" % study)
            self.root = Path(self._tmp.name)

    def __call__(self, name):
        path = self.root / name
        if path.exists():  # a stale folder from an earlier --keep-runs would mix outputs
            shutil.rmtree(path)
        return path

    def cleanup(self):
        if self._tmp is not None:
            self._tmp.cleanup()


def tail(text, n=3000):
    text = text or ""
    return text if len(text) <= n else "..." + text[-n:]


def solver_version(bin_dir):
    """The version line of the solvers, so a CSV says which build it measured."""
    p = subprocess.run([str(bin_dir / "lbm_solver"), "--version"], capture_output=True, text=True)
    return p.stdout.strip() or "unknown"


def check(bin_dir, exe, case, sets, name):
    """`EXE CASE --set ... --check`: validates the settings and returns the derived quantities' text."""
    cmd = [str(bin_dir / exe), str(case)] + set_args(sets) + ["--check"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        raise RunFailed("check of run %s failed (exit %d): %s\n--- stderr tail ---\n%s"
                        % (name, p.returncode, " ".join(cmd), tail(p.stderr)))
    return p.stdout + p.stderr


def set_args(sets):
    out = []
    for key, value in sets.items():
        out += ["--set", "%s=%s" % (key, value)]
    return out


def run(bin_dir, exe, case, sets, run_dir, name, timeout):
    """Runs one solver under nice with the given overrides; returns wall and CPU seconds.

    Wall time is time.perf_counter around the subprocess (what a user waits for); CPU time is the
    user + system time of the process tree (the orchestrator reaps its two solvers, so theirs is
    included), which is less disturbed by other work on a shared machine.
    """
    sets = dict(sets)
    sets["output.folder"] = str(run_dir)
    cmd = NICE + [str(bin_dir / exe), str(case)] + set_args(sets)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise RunFailed("run %s timed out after %.0f s: %s\n--- stderr tail ---\n%s"
                        % (name, timeout, " ".join(cmd), tail(e.stderr.decode() if e.stderr else "")))
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if p.returncode != 0:
        raise RunFailed("run %s failed (exit %d): %s\n--- stderr tail ---\n%s\n--- stdout tail ---\n%s"
                        % (name, p.returncode, " ".join(cmd), tail(p.stderr), tail(p.stdout, 1500)))
    return {"wall_s": wall, "cpu_s": cpu, "stdout": p.stdout, "stderr": p.stderr}


def need(path, name):
    """An output file a finished run must have left."""
    if not Path(path).is_file():
        raise RunFailed("run %s finished but left no %s" % (name, Path(path).name))
    return path


def read_csv(path, name):
    with open(need(path, name)) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise RunFailed("run %s left an empty %s" % (name, Path(path).name))
    return rows


def interp(t, ts, vs):
    """Linear interpolation in a sorted series (numpy is not needed for one value)."""
    if t <= ts[0]:
        return vs[0]
    for k in range(1, len(ts)):
        if ts[k] >= t:
            w = (t - ts[k - 1]) / (ts[k] - ts[k - 1])
            return vs[k - 1] + w * (vs[k] - vs[k - 1])
    return vs[-1]


def fracture_measures(run_dir, name, end_time, bonds_time):
    """What a borehole run is judged by, from its series.csv and dem.h5.

    breakdown_pressure: the borehole pressure (interpolated in time) when the first bond breaks;
    broken_bonds: the count at bonds_time (the last row at or before it); mean_active_nodes: the
    LBM's updated nodes averaged over the windows.
    """
    import h5py  # only the fracture studies need it

    series = read_csv(Path(run_dir) / "series.csv", name)
    ts = [float(r["time"]) for r in series]
    if ts[-1] < end_time * (1 - 1e-9):
        raise RunFailed("run %s stopped at t = %g before %g" % (name, ts[-1], end_time))
    with h5py.File(need(Path(run_dir) / "dem.h5", name), "r") as dem:
        events = dem["events"]["time"][...]
    if len(events) == 0:
        raise RunFailed("run %s broke no bond: no breakdown pressure" % name)
    t_first = float(events[0])
    p_break = finite(interp(t_first, ts, [float(r["borehole_pressure"]) for r in series]),
                     "breakdown pressure", name)
    bonds = [int(r["broken_bonds"]) for r, t in zip(series, ts) if t <= bonds_time * (1 + 1e-9)][-1]
    active = [float(r["lbm_active_nodes"]) for r in series]
    return {"window": float(series[0]["time"]), "windows": len(series), "t_first_break": t_first,
            "breakdown_pressure": p_break, "broken_bonds": bonds, "broken_bonds_total": len(events),
            "mean_active_nodes": sum(active) / len(active)}


def finite(value, what, name):
    if not math.isfinite(value):
        raise RunFailed("run %s gave a non-finite %s (%r)" % (name, what, value))
    return value


def pareto_front(times, errors):
    """Indices of the points no other point beats in both time and error, fastest first.

    Walking the points from fastest to slowest, a point is on the front when its error is below
    that of every faster point (ties in time go to the lower error).
    """
    order = sorted(range(len(times)), key=lambda i: (times[i], errors[i]))
    front, best = [], math.inf
    for i in order:
        if errors[i] < best:
            front.append(i)
            best = errors[i]
    return front


def write_csv(path, rows, columns):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: fmt(r.get(k, "")) for k in columns})


def fmt(v):
    if isinstance(v, float):
        return "%.6g" % v
    return v


def write_markdown(path, rows, columns, headers, intro=""):
    with open(path, "w") as f:
        if intro:
            f.write(intro.rstrip() + "\n\n")
        f.write("| " + " | ".join(headers) + " |\n")
        f.write("|" + "---|" * len(headers) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(fmt(r.get(k, ""))) for k in columns) + " |\n")


def plot_pareto(ax, points, front_key, title, error_label, time_key="wall_s", reference=None):
    """One log-log panel: every point by its group (colour/marker), the front joined and labelled.

    points: dicts with time_key, 'error', 'group', 'label', front_key (bool). Errors of exactly 0
    (a run agreeing with the reference to the last digit) cannot sit on a log axis: they are drawn
    at half the smallest positive error with an open marker and say so in the legend. reference:
    the run the errors are measured against (its error is 0 by definition, so it is not a point):
    drawn as a dashed vertical line at its time.
    """
    positive = [p["error"] for p in points if p["error"] > 0]
    floor = 0.5 * min(positive) if positive else 1e-12
    groups = []
    for p in points:
        if p["group"] not in groups:
            groups.append(p["group"])
    markers = "osD^v<>ph*"
    cmap = plt.get_cmap("tab10")
    for k, g in enumerate(groups):
        pts = [p for p in points if p["group"] == g]
        x = [p[time_key] for p in pts]
        y = [max(p["error"], floor) for p in pts]
        # A study may fix colour and marker per point (e.g. colour = resolution, marker = scheme)
        # so that related groups look related; otherwise each group gets the next of both.
        colour = cmap(pts[0].get("colour", k) % 10)
        marker = pts[0].get("marker", markers[k % len(markers)])
        ax.scatter(x, y, s=36, marker=marker, color=colour, label=g, zorder=3)
    zeros = [p for p in points if p["error"] == 0]
    if zeros:
        ax.scatter([p[time_key] for p in zeros], [floor] * len(zeros), s=110, facecolors="none",
                   edgecolors="k", zorder=4, label="error exactly 0 (drawn at %.1g)" % floor)
    front = sorted((p for p in points if p[front_key]), key=lambda p: p[time_key])
    ax.plot([p[time_key] for p in front], [max(p["error"], floor) for p in front], "-", color="k",
            lw=1.2, zorder=2, label="Pareto front")
    for k, p in enumerate(front):
        # Neighbours on the front are often close in time: alternate above and below the line.
        ax.annotate(p["label"], (p[time_key], max(p["error"], floor)), textcoords="offset points",
                    xytext=(6, 5) if k % 2 == 0 else (6, -11), fontsize=7, zorder=5)
    if reference is not None:
        ax.axvline(reference[time_key], color="0.4", ls="--", lw=1,
                   label="reference: %s (%.3g s)" % (reference["label"], reference[time_key]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s]" if time_key == "wall_s" else "CPU time [s]")
    ax.set_ylabel(error_label)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def main_guard(fn):
    """Runs a study's main; a failed run ends the script with its message and exit code 1."""
    try:
        fn()
    except RunFailed as e:
        print("%s: FAILED: %s" % (Path(sys.argv[0]).name, e), file=sys.stderr)
        sys.exit(1)


def log(msg):
    print(msg, flush=True)
