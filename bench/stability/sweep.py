#!/usr/bin/python3
"""Stability maps of lbm_solver, dem_solver and the coupled orchestrator: each map sweeps two
parameters toward and past a stability limit and sorts every point into one outcome class.

    sweep.py BIN_DIR REPO_ROOT [--out DIR] [--only MAP ...] [--list] [--keep] [--replot]

Outcome of a point (exactly one):
  stable         exit 0 and every number in the HDF5, CSV and JSON outputs finite
  refused        exit 2 before any output, the message naming a swept parameter
  stopped        exit 1, the message saying what went wrong and what to change
  nan_in_output  FAILURE: exit 0 but a NaN or Inf in the outputs
  hang           FAILURE: no exit within 4x the expected time (killed)
  unclear_error  FAILURE: non-zero exit whose message names no swept parameter (exit 2) or says
                 nothing to change (exit 1), an exit 2 after output was written, or another code
  crash          FAILURE: killed by a signal (the executable itself, or a solver the
                 orchestrator reports as killed by a signal)

Quality flags (not outcome classes; a marker "!" on the map) mark stable or stopped points whose
numbers are finite but out of the model's range: density more than 10 % off the reference (the
weakly compressible range the LBM itself reports), DEM energy balance off by more than 10 %, or a
particle crossing more than one lattice node per LBM step.

Writes DIR/<map>.csv and DIR/<map>.png for every map, DIR/summary.csv, and the case files the
generated maps use under DIR/cases/ (so that each CSV command line reproduces its point from the
repository root). DIR defaults to results/ beside this script.
"""
import argparse
import csv
import dataclasses
import json
import math
import os
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from typing import Callable

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

OUTCOMES = ["stable", "refused", "stopped", "nan_in_output", "hang", "unclear_error", "crash"]
FAILURES = {"nan_in_output", "hang", "unclear_error", "crash"}
# Calm colours for the three healthy outcomes, loud ones for the failures.
COLOURS = {
    "stable": "#74c476",
    "refused": "#c6dbef",
    "stopped": "#fdd0a2",
    "nan_in_output": "#ff00ff",
    "hang": "#ff0000",
    "unclear_error": "#ff8c00",
    "crash": "#000000",
}
SHORT = {"stable": "ok", "refused": "ref", "stopped": "stop", "nan_in_output": "NaN",
         "hang": "HANG", "unclear_error": "UNCL", "crash": "CRASH"}

# A stopped run must tell the user what to change: one of these verbs or a [section] key.
REMEDY = re.compile(r"\b(lower|raise|reduce|refine|increase|decrease|check|coarsen|shorten)\b|"
                    r"\[[a-z_.]+\] [a-z_]+", re.I)
# The thresholds of the quality flags (see the module docstring).
DENSITY_RANGE = 0.1
ENERGY_RANGE = 0.1
NODES_PER_STEP = 1.0
# Floors of the per-point timeout: a standalone solver starts in milliseconds; a coupled run needs
# its own step deadline (set to COUPLED_STEP_DEADLINE below) plus the orchestrator's abort time.
STANDALONE_FLOOR_S = 20.0
COUPLED_STEP_DEADLINE = 20.0
COUPLED_FLOOR_S = 60.0
EXECUTABLES = ("lbm_solver", "dem_solver", "orchestrator")


class SweepError(RuntimeError):
    """Something in the sweep itself went wrong (not a solver outcome): stop loudly."""


@dataclasses.dataclass
class Axis:
    key: str            # short name, the CSV column
    label: str          # axis label with units
    values: list
    words: tuple        # words by which a message names this parameter
    fmt: str = "{:g}"


@dataclasses.dataclass
class Point:
    sets: list          # --set arguments (without output.folder)
    work: float         # cost estimate (node-steps, particle-steps, ...), for the timeout
    info: dict = dataclasses.field(default_factory=dict)  # extra columns (derived inputs)


@dataclasses.dataclass
class Map:
    name: str
    title: str
    exe: str
    case: str           # relative to the repository root
    x: Axis
    y: Axis
    point: Callable     # (ctx, x, y) -> Point
    floor_s: float
    about: str          # one line for the README and the summary


class Context:
    def __init__(self, bin_dir, repo, out):
        self.bin_arg = bin_dir
        self.repo = os.path.abspath(repo)
        self.out = os.path.abspath(out)
        self.cases_dir = os.path.join(self.out, "cases")
        os.makedirs(self.cases_dir, exist_ok=True)
        # Another engineer may rebuild the tree while the sweep runs: work on a private copy of
        # the three executables (the orchestrator starts the solvers found beside itself).
        for name in EXECUTABLES:
            src = os.path.join(bin_dir, name)
            if not os.access(src, os.X_OK):
                raise SweepError("%s: not an executable (BIN_DIR must hold %s)" %
                                 (src, ", ".join(EXECUTABLES)))
        self.snapshot = tempfile.mkdtemp(prefix="stability_bin_")
        for name in EXECUTABLES:
            shutil.copy2(os.path.join(bin_dir, name), os.path.join(self.snapshot, name))
        self.versions = {}
        for name in EXECUTABLES:
            p = subprocess.run([self.exe(name), "--version"], capture_output=True, text=True)
            if p.returncode != 0:
                raise SweepError("%s --version failed: %s" % (name, p.stderr.strip()))
            self.versions[name] = p.stdout.strip()
        self._critical = {}

    def exe(self, name):
        return os.path.join(self.snapshot, name)

    def rel(self, path):
        """A path as the CSV shows it: relative to the repository root."""
        return os.path.relpath(os.path.abspath(path), self.repo)

    def case_path(self, case):
        return os.path.join(self.repo, case)

    def read_case(self, case):
        with open(self.case_path(case), "rb") as f:
            return tomllib.load(f)

    def write_case(self, name, text):
        path = os.path.join(self.cases_dir, name)
        with open(path, "w") as f:
            f.write(text)
        return self.rel(path)

    def dem_critical(self, case, sets):
        """The critical step dem_solver --check prints for the case with these overrides."""
        key = (case, tuple(sets))
        if key not in self._critical:
            cmd = [self.exe("dem_solver"), self.case_path(case), "--check"]
            for s in sets:
                cmd += ["--set", s]
            p = subprocess.run(cmd, capture_output=True, text=True, cwd=self.repo)
            m = re.search(r"critical step ([0-9.eE+-]+)", p.stdout)
            if p.returncode != 0 or not m:
                raise SweepError("dem_solver --check failed for %s %s:\n%s" %
                                 (case, sets, p.stdout + p.stderr))
            self._critical[key] = float(m.group(1))
        return self._critical[key]

    def close(self):
        shutil.rmtree(self.snapshot, ignore_errors=True)


# ----------------------------------------------------------------------------------------------
# Reading the outputs


def scan_nonfinite(folder):
    """Where the outputs hold a NaN or Inf: a list of 'file:dataset' or 'file:row'."""
    bad = []
    for root, _, files in os.walk(folder):
        for name in sorted(files):
            path = os.path.join(root, name)
            rel = os.path.relpath(path, folder)
            if name.endswith(".h5"):
                def visit(key, obj, rel=rel):
                    if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fc":
                        if not np.all(np.isfinite(obj[...])):
                            bad.append("%s:%s" % (rel, key))
                try:
                    with h5py.File(path, "r") as f:
                        f.visititems(visit)
                except OSError as e:
                    bad.append("%s:unreadable (%s)" % (rel, e))
            elif name.endswith(".csv"):
                with open(path) as f:
                    rows = list(csv.reader(f))
                for i, row in enumerate(rows[1:], start=2):
                    for cell in row:
                        try:
                            v = float(cell)
                        except ValueError:
                            continue
                        if not math.isfinite(v):
                            bad.append("%s:line %d" % (rel, i))
                            break
            elif name.endswith(".json"):
                found = []
                with open(path) as f:
                    text = f.read()
                try:
                    json.loads(text, parse_constant=lambda c: found.append(c) or 0.0)
                except json.JSONDecodeError as e:
                    # A bare nan or inf is not JSON at all: that is a non-finite number too.
                    if re.search(r"\b-?(nan|inf)\b", text, re.I):
                        found.append("nan/inf")
                    else:
                        raise SweepError("%s: invalid JSON: %s" % (path, e))
                if found:
                    bad.append("%s:%s" % (rel, ",".join(sorted(set(found)))))
    return bad


def read_series(path):
    """A CSV series as {column: array}, non-numbers as NaN."""
    with open(path) as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return {}
    cols = {}
    for k, name in enumerate(rows[0]):
        vals = []
        for r in rows[1:]:
            try:
                vals.append(float(r[k]))
            except (ValueError, IndexError):
                vals.append(float("nan"))
        cols[name] = np.array(vals)
    return cols


def finite_max(a):
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else float("nan")


def metrics(folder, info):
    """Numbers a point's outputs show, whatever the solver: for the quality flags and the CSV."""
    m = {}
    lbm_h5 = os.path.join(folder, "lbm.h5")
    if os.path.exists(lbm_h5):
        dev = 0.0
        with h5py.File(lbm_h5, "r") as f:
            for g in f.get("fields", {}).values():
                rho, kind = g["rho_lu"][...], g["kind"][...]
                fluid = rho[(kind == 0) & np.isfinite(rho)]
                if fluid.size:
                    dev = max(dev, float(np.max(np.abs(fluid - 1.0))))
        m["density_dev"] = dev
    for name in ("lbm_series.csv", "series.csv"):
        path = os.path.join(folder, name)
        if os.path.exists(path):
            s = read_series(path)
            if "max_mach" in s:
                m["max_mach"] = finite_max(s["max_mach"])
            if name == "series.csv":
                for col in ("borehole_pressure", "broken_bonds"):
                    if col in s:
                        m["max_" + col] = finite_max(s[col])
    dem_series = os.path.join(folder, "dem_series.csv")
    if os.path.exists(dem_series):
        s = read_series(dem_series)
        if "kinetic" in s and len(s["kinetic"]) > 1:
            # A blown-up run overflows these sums: inf is the answer then, not a warning.
            np.seterr(over="ignore", invalid="ignore")
            e = s["kinetic"] + s["rotational"] + s["bond"] + s["contact"]
            # Energy in = energy out: what is held, dissipated and released against the work
            # done from outside, from the first row of the series to the last.
            held = e - e[0]
            gone = (s["dissipated"] - s["dissipated"][0]) + (s["released"] - s["released"][0])
            if "formed" in s:  # what contacts held as they took over broken bonds
                gone -= s["formed"] - s["formed"][0]
            work = s["external_work"] - s["external_work"][0]
            scale = max(abs(e[0]) + abs(work[-1]), finite_max(np.abs(e)), 1e-300)
            m["energy_error"] = float((held[-1] + gone[-1] - work[-1]) / scale)
            m["broken_bonds"] = finite_max(s["broken_bonds"])
    dem_h5 = os.path.join(folder, "dem.h5")
    if os.path.exists(dem_h5):
        vmax = 0.0
        with h5py.File(dem_h5, "r") as f:
            for g in f.get("particles", {}).values():
                v = g["v"][...]
                if v.size:
                    vmax = max(vmax, finite_max(np.hypot(v[:, 0], v[:, 1])))
        m["max_particle_speed"] = vmax
    run_json = os.path.join(folder, "run.json")
    if os.path.exists(run_json):
        with open(run_json) as f:
            try:
                r = json.loads(f.read(), parse_constant=lambda c: float("nan"))
            except json.JSONDecodeError:
                r = {}
        dt_lbm = r.get("subcycling", {}).get("dt_lbm")
        if dt_lbm and "dx" in info and "max_particle_speed" in m:
            m["nodes_per_lbm_step"] = m["max_particle_speed"] * dt_lbm / info["dx"]
    return m


def quality_flags(m):
    flags = []
    if m.get("density_dev", 0) > DENSITY_RANGE:
        flags.append("density_off_%d%%" % round(100 * m["density_dev"]))
    if abs(m.get("energy_error", 0)) > ENERGY_RANGE:
        flags.append("energy_off_%d%%" % round(100 * m["energy_error"]) if
                     abs(m["energy_error"]) < 1e6 else "energy_off_%.1e" % m["energy_error"])
    if m.get("nodes_per_lbm_step", 0) > NODES_PER_STEP:
        flags.append("%.2g_nodes_per_lbm_step" % m["nodes_per_lbm_step"])
    return flags


# ----------------------------------------------------------------------------------------------
# Running and classifying one point


def error_message(stderr):
    """The line that says why the executable stopped; the last line if none looks like it."""
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    for l in reversed(lines):
        if re.search(r"error|run failed|failed", l, re.I):
            return l
    return lines[-1] if lines else ""


def sanitize(text, ctx, out):
    """Messages name the run folder, the case by its absolute path and sockets in the temp dir:
    none of that may go into the CSV."""
    text = text.replace(out, "OUT").replace(ctx.snapshot + os.sep, "")
    for root in {ctx.repo, os.path.realpath(ctx.repo)}:
        text = text.replace(root + os.sep, "")
    return re.sub(re.escape(tempfile.gettempdir()) + r"/[^\s:'\"]*", "TMP", text)


def classify(rc, hung, message, nonfinite, wrote_output, words):
    if hung:
        return "hang"
    if rc < 0:
        return "crash"
    if rc == 0:
        return "nan_in_output" if nonfinite else "stable"
    if re.search(r"killed by signal", message):
        return "crash"
    if rc == 2:
        named = any(w.lower() in message.lower() for w in words)
        return "refused" if named and not wrote_output else "unclear_error"
    if rc == 1:
        return "stopped" if message and REMEDY.search(message) else "unclear_error"
    return "unclear_error"


def run_point(ctx, m, x, y, pt, timeout):
    out = tempfile.mkdtemp(prefix="stability_%s_" % m.name)
    logs = tempfile.mkdtemp(prefix="stability_log_")
    info = dict(pt.info)
    case = info.pop("case", m.case)  # a generated case file, or the map's own
    cmd = [ctx.exe(m.exe), case]
    for s in pt.sets:
        cmd += ["--set", s]
    cmd += ["--set", "output.folder=" + out]
    if m.exe == "orchestrator":
        # The orchestrator leaves its ipc socket behind (one file per run in the temp dir by
        # default): put it in the point's log folder, removed with it. Not a swept parameter, so
        # the CSV's command line leaves it out.
        cmd += ["--set", 'coupling.endpoint="ipc://%s"' % os.path.join(logs, "orchestrator.sock")]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    hung = False
    with open(os.path.join(logs, "out"), "w") as fo, open(os.path.join(logs, "err"), "w") as fe:
        # Its own session, so that a hung run is killed with every solver it started, and
        # nothing else.
        p = subprocess.Popen(cmd, stdout=fo, stderr=fe, cwd=ctx.repo, start_new_session=True)
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            hung = True
            os.killpg(p.pid, signal.SIGKILL)
            rc = p.wait()
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(os.path.join(logs, "err")) as f:
        stderr = f.read()
    with open(os.path.join(logs, "out")) as f:
        stdout = f.read()
    message = error_message(stderr) if (rc != 0 or hung) else ""
    if hung:
        message = "no exit within %.0f s; last output: %s" % (
            timeout, (stderr.strip().splitlines() or stdout.strip().splitlines() or [""])[-1])
    message = sanitize(message, ctx, out)
    nonfinite = scan_nonfinite(out)
    wrote = any(n.endswith(".h5") for _, _, fs in os.walk(out) for n in fs)
    outcome = classify(rc, hung, message, nonfinite, wrote, m.x.words + m.y.words)
    mt = metrics(out, info)
    warnings = sorted(set(sanitize(w, ctx, out)
                          for w in re.findall(r"WARNING: [^\n]*", stdout + stderr)))
    repro = " ".join([shlex.quote(os.path.join(ctx.rel(ctx.bin_arg), m.exe)), shlex.quote(case)] +
                     ["--set " + shlex.quote(s) for s in pt.sets] +
                     ['--set "output.folder=$(mktemp -d)"'])
    row = {
        "map": m.name, m.x.key: x, m.y.key: y, "outcome": outcome, "exit_code": rc,
        "wall_s": round(wall, 3), "cpu_s": round(cpu, 3), "timeout_s": round(timeout, 1),
        "message": message, "flags": " ".join(quality_flags(mt)),
        "nonfinite": " ".join(nonfinite[:4]) + (" ..." if len(nonfinite) > 4 else ""),
        "warnings": " | ".join(warnings),
    }
    row.update(info)
    row.update({k: ("%.4g" % v if isinstance(v, float) else v) for k, v in mt.items()})
    row["command"] = repro
    return row, out, logs


def run_map(ctx, m, keep):
    rows = []
    per_work = 0.0  # the slowest seconds per unit of work seen so far in this map
    for y in m.y.values:
        for x in m.x.values:
            pt = m.point(ctx, x, y)
            # 4x the expected time, the expectation from the slowest point so far.
            timeout = max(m.floor_s, 4.0 * per_work * pt.work)
            row, out, logs = run_point(ctx, m, x, y, pt, timeout)
            if row["outcome"] != "hang" and pt.work > 0:
                per_work = max(per_work, row["wall_s"] / pt.work)
            rows.append(row)
            print("  %-16s %s=%-10s %s=%-10s %-14s %6.2fs %s" % (
                m.name, m.x.key, m.x.fmt.format(x), m.y.key, m.y.fmt.format(y), row["outcome"],
                row["wall_s"], (row["message"] or row["flags"])[:110]), flush=True)
            if not keep:
                shutil.rmtree(out, ignore_errors=True)
            shutil.rmtree(logs, ignore_errors=True)
    return rows


# ----------------------------------------------------------------------------------------------
# Writing the CSV and the PNG


def write_csv(path, rows):
    keys = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    # The command last: it is long.
    if "command" in keys:
        keys = [k for k in keys if k != "command"] + ["command"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow(r)


def plot_map(path, m, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    nx, ny = len(m.x.values), len(m.y.values)
    grid = np.zeros((ny, nx))
    text = [[""] * nx for _ in range(ny)]
    def where(values, v):
        return min(range(len(values)), key=lambda k: abs(float(values[k]) - float(v)))
    for r in rows:
        i, j = where(m.x.values, r[m.x.key]), where(m.y.values, r[m.y.key])
        grid[j, i] = OUTCOMES.index(r["outcome"])
        text[j][i] = SHORT[r["outcome"]] + ("!" if r["flags"] else "")
    cmap = ListedColormap([COLOURS[o] for o in OUTCOMES])
    norm = BoundaryNorm(np.arange(len(OUTCOMES) + 1) - 0.5, len(OUTCOMES))
    fig, ax = plt.subplots(figsize=(max(6.5, 0.85 * nx + 3.2), max(3.4, 0.5 * ny + 2.2)))
    ax.pcolormesh(np.arange(nx + 1) - 0.5, np.arange(ny + 1) - 0.5, grid, cmap=cmap, norm=norm,
                  edgecolors="white", linewidth=1.5)
    for j in range(ny):
        for i in range(nx):
            o = OUTCOMES[int(grid[j, i])]
            ax.text(i, j, text[j][i], ha="center", va="center", fontsize=8,
                    color="white" if o in ("crash", "hang") else "black",
                    fontweight="bold" if o in FAILURES else "normal")
    ax.set_xticks(range(nx), [m.x.fmt.format(v) for v in m.x.values], rotation=45, ha="right")
    ax.set_yticks(range(ny), [m.y.fmt.format(v) for v in m.y.values])
    ax.set_xlabel(m.x.label)
    ax.set_ylabel(m.y.label)
    ax.set_title(m.title, fontsize=10)
    handles = [Patch(facecolor=COLOURS[o], edgecolor="grey",
                     label=o + (" (FAILURE)" if o in FAILURES else "")) for o in OUTCOMES]
    handles.append(Patch(facecolor="white", edgecolor="white", label="! finite but out of range"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
              frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ----------------------------------------------------------------------------------------------
# The maps


TAU = [0.5001, 0.5003, 0.501, 0.503, 0.51, 0.52, 0.55, 0.6, 0.7, 0.8]
# Off the default mach_limit 0.1 itself: a value on it is refused or not by round-off.
MACH = [0.01, 0.03, 0.06, 0.09, 0.12, 0.15, 0.2, 0.25, 0.3]
LBM_STEPS = 5000  # long enough for the slow BGK/TRT modes near tau = 1/2 to grow
RATIO = [0.5, 0.7, 0.8, 0.9, 0.95, 0.99, 1.0, 1.05, 1.2, 1.5]
TAU_AXIS = Axis("tau", "relaxation time tau (lattice units, > 1/2)", TAU, ("tau",))
MACH_AXIS = Axis("mach", "peak lattice Mach number |u| / c_s of the flow (1)", MACH,
                 ("mach", "velocity", "taylor_green", "gravity"))
RATIO_AXIS = Axis("dt_over_critical", "DEM step / critical step printed by --check (1)", RATIO,
                  ("time_step", "time step", "safety_factor", "critical"))

# The detector settings of the three LBM variants: the defaults; the pre-run refusals (tau_min,
# mach_limit) opened to their widest so that the run-time Mach stop (max_mach 0.3) meets the flow;
# and that stop widened to its maximum, 1, to see what the density checks catch on their own.
LBM_LIMITS = {
    "default": ([], "default limits: tau_min 0.51, mach_limit 0.1, max_mach 0.3"),
    "runtime": (["lbm.mach_limit=0.5", "lbm.tau_min=0.5000001"],
                "tau_min 0.5000001, mach_limit 0.5, max_mach 0.3 (run-time stop only)"),
    "widest": (["lbm.mach_limit=0.5", "lbm.tau_min=0.5000001", "lbm.max_mach=1.0"],
               "tau_min 0.5000001, mach_limit 0.5, max_mach 1"),
}


def lbm_dt(tau, dx, nu):
    return (tau - 0.5) * dx * dx / (3.0 * nu)


def taylor_green(collision, limits):
    def point(ctx, tau, mach):
        n, length, nu = 32, 1.0, 0.01
        dx = length / n
        dt = lbm_dt(tau, dx, nu)
        u = mach / math.sqrt(3.0) * dx / dt  # model velocity whose lattice Mach number is `mach`
        end = LBM_STEPS * dt
        sets = ["lbm.nx=%d" % n, "lbm.ny=%d" % n, "lbm.dx=%r" % dx, "lbm.nu=%r" % nu,
                "lbm.tau=%r" % tau, 'lbm.collision="%s"' % collision, "lbm.taylor_green=%r" % u,
                "lbm.velocity=%r" % u, "lbm.end_time=%r" % end, "output.interval=%r" % (end / 5),
                "lbm.threads=1"] + LBM_LIMITS[limits][0]
        return Point(sets, n * n * LBM_STEPS)
    return point


def poiseuille(collision, limits):
    def point(ctx, tau, mach):
        c = ctx.read_case("cases/poiseuille/case.toml")["lbm"]
        nx, ny, dx, nu = c["nx"], c["ny"], c["dx"], c["nu"]
        height = ny * dx  # halfway bounce-back: the walls sit on the domain edges
        dt = lbm_dt(tau, dx, nu)
        u = mach / math.sqrt(3.0) * dx / dt
        g = 8.0 * nu * u / height ** 2  # peak u = g H^2 / (8 nu)
        end = LBM_STEPS * dt
        sets = ["lbm.tau=%r" % tau, 'lbm.collision="%s"' % collision,
                "lbm.gravity=[%r, 0.0]" % g, "lbm.initial_velocity=[%r, 0.0]" % u,
                'lbm.initial_profile="parabolic"', "lbm.velocity=%r" % u,
                "lbm.end_time=%r" % end, "output.interval=%r" % (end / 5),
                "lbm.threads=1"] + LBM_LIMITS[limits][0]
        return Point(sets, nx * ny * LBM_STEPS)
    return point


INJECTION_BOX = """\
# A closed periodic box with a mass source in its middle: how fast can mass go in?
[lbm]
nx = 16
ny = 16
dx = 0.0625
nu = 0.01
tau = 0.8
end_time = 0.0390625
series_every = 1
threads = 1
[lbm.injection]
mode = "mass_rate"
center = [0.5, 0.5]
radius = 0.1
rate = 1.0
"""


def injection(precision):
    def point(ctx, rate, steps):
        case = ctx.write_case("lbm_injection_box.toml", INJECTION_BOX)
        c = tomllib.loads(INJECTION_BOX)["lbm"]
        dt = lbm_dt(c["tau"], c["dx"], c["nu"])
        sets = ["lbm.injection.rate=%r" % rate, 'lbm.precision="%s"' % precision,
                "lbm.end_time=%r" % (steps * dt)]
        return Point(sets, c["nx"] * c["ny"] * steps, {"case": case})
    return point


def dem_ratio_sets(ctx, case, base, ratio):
    """Overrides giving a DEM step of `ratio` times the critical one: up to 1 as the safety factor
    (exact), above 1 as a time step from the printed critical step (refused if the check works)."""
    crit = ctx.dem_critical(case, base + ["dem.safety_factor=1.0", "dem.time_step=0.0"])
    if ratio <= 1.0:
        return base + ["dem.time_step=0.0", "dem.safety_factor=%r" % ratio], crit * ratio, crit
    return base + ["dem.safety_factor=1.0", "dem.time_step=%r" % (ratio * crit)], ratio * crit, crit


def two_discs(ctx, ratio, zeta):
    case = "cases/two_discs/case.toml"
    sets, dt, crit = dem_ratio_sets(ctx, case, ["dem.contact.damping_ratio=%r" % zeta], ratio)
    end = ctx.read_case(case)["dem"]["end_time"]
    return Point(sets, 2 * end / dt, {"critical_step": crit})


PILE = """\
# A 6 x 6 triangular pile of unbonded discs falling under gravity into a box of three walls
# {gap} from it, the walls {ratio} times as stiff as the contacts.
[dem]
density = 1.0
end_time = 20.0
gravity = [0.0, -1.0]
series_every = 10
[dem.lattice]
nx = 6
ny = 6
radius = 0.5
[dem.contact]
kn = 1000.0
friction = 0.5
[[dem.wall]]
point = [0.0, {bottom}]
normal = [0.0, 1.0]
kn = {wall_kn}
[[dem.wall]]
point = [{left}, 0.0]
normal = [1.0, 0.0]
kn = {wall_kn}
[[dem.wall]]
point = [{right}, 0.0]
normal = [-1.0, 0.0]
kn = {wall_kn}

[output]
interval = 2.0
"""


def pile(gap):
    def point(ctx, ratio, stiffness):
        # The lattice spans x in [0, 2 r nx + r] = [0, 6.5] and starts at y = 0.
        text = PILE.format(gap=gap, ratio=stiffness, bottom=-gap, left=-gap, right=6.5 + gap,
                           wall_kn=repr(1000.0 * stiffness))
        case = ctx.write_case("dem_pile_gap%g_wall%g.toml" % (gap, stiffness), text)
        sets, dt, crit = dem_ratio_sets(ctx, case, [], ratio)
        return Point(sets, 36 * 20.0 / dt, {"case": case, "critical_step": crit})
    return point


def pile_run_length(ctx, end, stiffness):
    # The gap pile at half its critical step, stopped at `end`: how long a blow-up runs on
    # before a detector sees it.
    text = PILE.format(gap=0.5, ratio=stiffness, bottom=-0.5, left=-0.5, right=7.0,
                       wall_kn=repr(1000.0 * stiffness))
    case = ctx.write_case("dem_pile_gap0.5_wall%g.toml" % stiffness, text)
    sets, dt, crit = dem_ratio_sets(ctx, case, [], 0.5)
    sets += ["dem.end_time=%r" % end, "output.interval=%r" % (end / 4)]
    return Point(sets, 36 * end / dt, {"case": case, "critical_step": crit})


def lattice_tension(ctx, ratio, kn):
    case = "cases/triangular_tension/case.toml"
    sets, dt, crit = dem_ratio_sets(ctx, case, ["dem.contact.kn=%r" % kn], ratio)
    c = ctx.read_case(case)["dem"]
    n = c["lattice"]["nx"] * c["lattice"]["ny"]
    return Point(sets, n * c["end_time"] / dt, {"critical_step": crit})


COUPLED = ["lbm.threads=1", "coupling.step_deadline=%r" % COUPLED_STEP_DEADLINE]


def borehole_injection(ctx, rate, ceiling):
    # Long enough to reach the ceiling and hold it a while, at most 60 (a fifth of the case).
    end = min(60.0, ceiling / rate + 10.0)
    # Measured with every pore in the lattice (the case now skips closed pores by default).
    sets = ["lbm.skip_closed_pores=false",
            "lbm.injection.rate=%r" % rate, "lbm.injection.ceiling=%r" % ceiling,
            "coupling.end_time=%r" % end, "output.interval=%r" % (end / 4)] + COUPLED
    return Point(sets, end)


def settling(max_mach):
    def point(ctx, gravity, per_window):
        c = ctx.read_case("cases/settling_disc/case.toml")
        g = c["dem"]["gravity"][1] * gravity
        sets = ["dem.gravity=[0.0, %r]" % g, "coupling.lbm_steps_per_window=%d" % per_window,
                "coupling.end_time=2.0", "output.interval=0.05"] + COUPLED
        if max_mach is not None:
            sets.append("lbm.max_mach=%r" % max_mach)
        return Point(sets, 1.0, {"dx": c["lbm"]["dx"]})
    return point


def borehole_dx(ctx, dx, density):
    c = ctx.read_case("cases/borehole_small/case.toml")
    width = c["dem"]["packing"]["width"]
    n = round(width / dx)
    if abs(n * dx - width) > 1e-9 * width:
        raise SweepError("dx %g does not divide the domain width %g" % (dx, width))
    lbm = c["lbm"]
    end = 40.0
    steps = end / lbm_dt(lbm["tau"], dx, lbm["nu"])
    # A ramp ten times the case's: the rock breaks (at about 1e-3) within the shortened run. Every
    # pore in the lattice, as measured (the case now skips closed pores by default).
    sets = ["lbm.skip_closed_pores=false", "lbm.dx=%r" % dx, "lbm.nx=%d" % n, "lbm.ny=%d" % n,
            "dem.density=%r" % density,
            "lbm.injection.rate=2.0e-4", "coupling.end_time=%r" % end,
            "output.interval=10.0"] + COUPLED
    rmin = c["dem"]["packing"]["r_min"]
    return Point(sets, n * n * steps + 1267 * end, {"smallest_disc_diameter_nodes": 2 * rmin / dx})


def deadlines(ctx, step_deadline, connect_deadline):
    sets = ["coupling.step_deadline=%r" % step_deadline,
            "coupling.connect_deadline=%r" % connect_deadline, "coupling.end_time=0.2",
            "lbm.threads=1"]
    return Point(sets, 1.0)


def maps():
    ms = []
    for flow, case, title, about in (
            ("tg", "cases/taylor_green/case.toml", "Taylor-Green 32x32",
             "periodic vortex, tau toward 1/2 against the vortex's lattice Mach"),
            ("pois", "cases/poiseuille/case.toml", "Poiseuille 4x32 (walls, started developed)",
             "wall-bounded channel, tau toward 1/2 against the peak lattice Mach")):
        for mode, (_, limits) in LBM_LIMITS.items():
            for coll in ("bgk", "trt"):
                ms.append(Map("lbm_%s_%s_%s" % (flow, mode, coll),
                              "%s, %s, %d steps\n%s" % (title, coll.upper(), LBM_STEPS, limits),
                              "lbm_solver", case, TAU_AXIS, MACH_AXIS,
                              (taylor_green if flow == "tg" else poiseuille)(coll, mode),
                              STANDALONE_FLOOR_S, about))
    rates = [1e-3, 1.0, 1e3, 1e10, 1e30, 1e38, 1e40, 1e45, 1e100, 1e300, 1e308]
    for prec in ("double", "float"):
        ms.append(Map("lbm_injection_%s" % prec,
                      "Mass source in a 16x16 box, %s populations" % prec,
                      "lbm_solver", "(generated)",
                      Axis("rate", "injected mass rate (model mass/time)", rates,
                           ("rate", "injection")),
                      Axis("steps", "run length (LBM steps)", [1, 2, 3, 10], ("end_time",), "{:d}"),
                      injection(prec), STANDALONE_FLOOR_S,
                      "mass source from slow to absurd, runs ending 1 to 10 steps in"))
    ms.append(Map("dem_two_discs", "Two discs meeting head-on (cases/two_discs)", "dem_solver",
                  "cases/two_discs/case.toml", RATIO_AXIS,
                  Axis("damping_ratio", "contact damping ratio zeta (1)", [0.0, 0.1, 0.3, 0.6, 0.9],
                       ("damping",)),
                  two_discs, STANDALONE_FLOOR_S, "DEM step against the contact damping"))
    stiff = Axis("wall_over_contact_kn", "wall kn / contact kn (1)", [1, 3, 10, 100, 1000],
                 ("kn", "stiffness"))
    for gap, what in ((0.5, "falling from 0.5 above"), (0.0, "touching at the start")):
        ms.append(Map("dem_pile_gap%g" % gap,
                      "36-disc pile in a box of 3 walls, %s (kn 1000)" % what, "dem_solver",
                      "(generated)", RATIO_AXIS, stiff, pile(gap), STANDALONE_FLOOR_S,
                      "DEM step against the stiffness of walls %s" % what))
    ms.append(Map("dem_pile_runlength",
                  "The pile falling from 0.5 above at half the critical step, stopped early",
                  "dem_solver", "(generated)",
                  Axis("end_time", "run length end_time (model time)",
                       [2.0, 4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 14.0, 20.0], ("end_time",)),
                  stiff, pile_run_length, STANDALONE_FLOOR_S,
                  "how long a DEM blow-up runs before a detector stops it"))
    ms.append(Map("dem_bonded_lattice",
                  "Bonded 20x12 lattice pulled apart (cases/triangular_tension)",
                  "dem_solver", "cases/triangular_tension/case.toml", RATIO_AXIS,
                  Axis("contact_kn", "contact kn / bond modulus (1)",
                       [0.1, 1.0, 10.0, 100.0, 1000.0], ("kn", "stiffness")),
                  lattice_tension, STANDALONE_FLOOR_S, "DEM step against the contact stiffness"))
    ms.append(Map("coupled_injection",
                  "borehole_small: pressure ramp to a ceiling (weakly compressible limit 0.025),\n"
                  "400x400 lattice, run to ceiling/rate + 10, at most 60",
                  "orchestrator", "cases/borehole_small/case.toml",
                  Axis("rate", "ramp rate (model pressure/time)",
                       [2e-5, 2e-4, 2e-3, 2e-2, 2e-1, 2.0, 20.0], ("rate", "injection")),
                  Axis("ceiling", "ramp ceiling (model pressure)",
                       [6e-3, 1.25e-2, 2.5e-2, 5e-2, 1e-1], ("ceiling", "pressure")),
                  borehole_injection, COUPLED_FLOOR_S, "injection from slow to very fast"))
    for max_mach, mode in ((None, "default"), (1.0, "widest")):
        ms.append(Map("coupled_settling_%s" % mode,
                      "settling_disc: heavier gravity, longer windows (t = 2), max_mach %s"
                      % ("0.3 (default)" if max_mach is None else "%g" % max_mach),
                      "orchestrator", "cases/settling_disc/case.toml",
                      Axis("gravity_factor", "gravity / the case's 2.667 (1)",
                           [1, 3, 10, 30, 100, 300, 1000, 3000, 10000], ("gravity",)),
                      Axis("lbm_steps_per_window", "LBM steps per coupling window",
                           [1, 2, 4, 16, 64], ("lbm_steps_per_window", "window"), "{:d}"),
                      settling(max_mach), COUPLED_FLOOR_S,
                      "a particle crossing lattice nodes fast"))
    ms.append(Map("coupled_borehole_dx",
                  "borehole_small: coarser lattice, lighter rock (ramp 2e-4, t = 40)",
                  "orchestrator", "cases/borehole_small/case.toml",
                  Axis("dx", "lattice spacing dx (model length; smallest disc diameter 0.2)",
                       [0.0625, 0.1, 0.125, 0.15625, 0.2, 0.25, 0.3125, 0.5], ("dx", "nx")),
                  Axis("density", "solid density (model mass/area; fluid 1)",
                       [2.65, 10.0, 30.0, 100.0], ("density",)),
                  borehole_dx, COUPLED_FLOOR_S, "crack apertures under one lattice node"))
    ms.append(Map("coupled_deadlines", "settling_disc to t = 0.2 with short deadlines",
                  "orchestrator", "cases/settling_disc/case.toml",
                  Axis("step_deadline", "[coupling] step_deadline (s)",
                       [1e-3, 1e-2, 0.1, 1.0], ("step_deadline",)),
                  Axis("connect_deadline", "[coupling] connect_deadline (s)",
                       [1e-3, 1e-2, 0.1, 1.0, 10.0], ("connect_deadline",)),
                  deadlines, COUPLED_FLOOR_S, "the orchestrator's hang detectors"))
    return ms


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bin_dir", help="folder with lbm_solver, dem_solver, orchestrator")
    ap.add_argument("repo_root", help="repository root (cases/ are read from there)")
    ap.add_argument("--out", default=os.path.join(HERE, "results"), help="output folder")
    ap.add_argument("--only", nargs="+", default=[], help="run only these maps")
    ap.add_argument("--list", action="store_true", help="list the maps and exit")
    ap.add_argument("--keep", action="store_true", help="keep the run folders (in the temp dir)")
    ap.add_argument("--replot", action="store_true",
                    help="redraw the PNGs from the CSVs in --out, running nothing")
    a = ap.parse_args()
    all_maps = maps()
    if a.list:
        for m in all_maps:
            print("%-22s %3d points  %s" % (m.name, len(m.x.values) * len(m.y.values), m.about))
        return 0
    unknown = set(a.only) - {m.name for m in all_maps}
    if unknown:
        raise SweepError("unknown map(s): %s" % ", ".join(sorted(unknown)))
    if a.replot:
        for m in all_maps:
            path = os.path.join(a.out, m.name + ".csv")
            if (a.only and m.name not in a.only) or not os.path.exists(path):
                continue
            with open(path) as f:
                plot_map(os.path.join(a.out, m.name + ".png"), m, list(csv.DictReader(f)))
            print("redrew " + m.name)
        return 0
    # Two shared cores: stay out of the way of interactive work.
    if os.nice(0) < 10:
        os.nice(10 - os.nice(0))
    os.makedirs(a.out, exist_ok=True)
    ctx = Context(a.bin_dir, a.repo_root, a.out)
    print("executables: " + "; ".join(ctx.versions[n] for n in EXECUTABLES))
    summary = []
    try:
        for m in all_maps:
            if a.only and m.name not in a.only:
                continue
            print("%s: %s" % (m.name, m.title), flush=True)
            t0 = time.monotonic()
            rows = run_map(ctx, m, a.keep)
            write_csv(os.path.join(a.out, m.name + ".csv"), rows)
            plot_map(os.path.join(a.out, m.name + ".png"), m, rows)
            counts = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
            summary.append(dict(map=m.name, points=len(rows), **counts,
                                flagged=sum(bool(r["flags"]) for r in rows),
                                wall_s=round(time.monotonic() - t0, 1),
                                cpu_s=round(sum(r["cpu_s"] for r in rows), 1)))
            print("  -> " + ", ".join("%s %d" % (o, c) for o, c in counts.items() if c), flush=True)
    finally:
        ctx.close()
    path = os.path.join(a.out, "summary.csv")
    # Maps run before (another --only) keep their lines.
    old = []
    if os.path.exists(path):
        with open(path) as f:
            old = [r for r in csv.DictReader(f) if r["map"] not in {s["map"] for s in summary}]
    order = [m.name for m in all_maps]
    merged = sorted(old + summary, key=lambda r: order.index(r["map"]) if r["map"] in order else 99)
    write_csv(path, merged)
    failures = sum(s[o] for s in summary for o in FAILURES)
    print("%d maps, %d points, %d in a FAILURE class; %s" % (
        len(summary), sum(s["points"] for s in summary), failures, path))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except SweepError as e:
        sys.exit("sweep.py: error: %s" % e)
