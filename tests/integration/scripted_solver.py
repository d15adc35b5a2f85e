"""A protocol participant for the orchestrator's own tests: it moves nothing, counts the steps it
is told to take, and misbehaves on request.

    scripted_solver.py --role dem|lbm [--dt DT] [--particles N] [--counts FILE]
                       [--fail-at WINDOW --mode crash|hang|error|major|garbage] [--major M] [--sleep S] [--output-sleep S]
                       [--nan-at WINDOW]
                       [--steps-off N] [--window-off N] [--silent]
                       --connect ENDPOINT
"""
import argparse
import json
import os
import signal
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "coupler_protocol", "python"))
import hfcp  # noqa: E402


def parent_thread_cpus():
    """The cores each thread of the process that started this one may use, as the kernel lists
    them ("0", "0-1"), one entry per distinct list."""
    lists = set()
    tasks = "/proc/%d/task" % os.getppid()
    for t in os.listdir(tasks):
        try:
            with open(os.path.join(tasks, t, "status")) as f:
                for line in f:
                    if line.startswith("Cpus_allowed_list:"):
                        lists.add(line.split()[1])
        except (FileNotFoundError, ProcessLookupError):
            pass  # a thread that ended meanwhile (the other solver's output forwarders)
    return sorted(lists)


class Scripted(hfcp.Participant):
    def __init__(self, args):
        self.role, self.args = args.role, args
        self.owns_particles = args.role == "dem"
        self.steps = 0
        self.windows = 0

    def configure(self, case, meta):
        meta["dt" if self.role == "lbm" else "dt_stable"] = repr(self.args.dt)
        meta["derived.scripted"] = "1"
        for item in self.args.config_meta:  # what a faulty solver might reply
            key, value = item.split("=", 1)
            meta[key] = value

    def set_steps(self, dt, steps_per_window, windows, t0):
        self.dt, self.per_window = dt, steps_per_window

    def particles(self):
        n = self.args.particles
        x = np.zeros((n, 2))
        if self.args.nan_at == -1:
            x[0, 0] = np.nan
        return {"id": np.arange(n, dtype=np.uint64), "radius": np.full(n, 0.5),
                "x": x, "v": np.zeros((n, 2)), "omega": np.zeros(n)}

    def step(self, msg):
        if self.args.fail_at is not None and msg.window == self.args.fail_at:
            if self.args.mode == "crash":
                os.kill(os.getpid(), signal.SIGKILL)
            if self.args.mode == "hang":
                time.sleep(3600)
            if self.args.mode == "error":
                raise RuntimeError("scripted failure in window %d" % msg.window)
        time.sleep(self.args.sleep)
        until = time.perf_counter() + self.args.burn
        while time.perf_counter() < until:  # computing, as a real solver would: one core busy
            pass
        self.steps += self.per_window
        self.windows += 1
        if self.role == "lbm":
            n = msg.item_count
            arrays = {"index": msg.array("index", np.uint32, 1), "force": np.zeros((n, 2)),
                      "torque": np.zeros(n)}
        else:  # the DEM answers with every particle, whatever forces it got
            n = self.args.particles
            arrays = {"index": np.arange(n, dtype=np.uint32), "x": np.zeros((n, 2)),
                      "v": np.zeros((n, 2)), "omega": np.zeros(n)}
            if msg.window == self.args.nan_at:
                arrays["x"][0, 0] = np.nan
        result = hfcp.Message(hfcp.RESULT, window=msg.window + self.args.window_off, arrays=arrays,
                              meta={"steps": str(self.steps + self.args.steps_off)})
        if self.args.fail_at is not None and msg.window == self.args.fail_at and self.args.mode == "major":
            result.major = hfcp.MAJOR + 1
        return result

    def output(self, window, t, index):
        time.sleep(self.args.output_sleep)
        return '<Grid Name="scripted"><oops></Grid>' if self.args.broken_xdmf else ""

    def finish(self, reason):
        if self.args.counts:
            with open(self.args.counts, "w") as f:
                json.dump({"steps": self.steps, "windows": self.windows, "dt": self.dt,
                           "reason": reason, "cpus": sorted(os.sched_getaffinity(0)),
                           "omp_places": os.environ.get("OMP_PLACES"),
                           "omp_proc_bind": os.environ.get("OMP_PROC_BIND"),
                           "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
                           "orchestrator_threads_cpus": parent_thread_cpus()}, f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--role", required=True)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--particles", type=int, default=10)
    ap.add_argument("--counts")
    ap.add_argument("--fail-at", type=int)
    ap.add_argument("--mode", choices=["crash", "hang", "error", "major", "garbage"],
                    help="major: the RESULT of window --fail-at in the next major version")
    ap.add_argument("--major", type=int, default=hfcp.MAJOR)
    ap.add_argument("--sleep", type=float, default=0.0, help="seconds per window")
    ap.add_argument("--burn", type=float, default=0.0, help="seconds of busy CPU per window")
    ap.add_argument("--output-sleep", type=float, default=0.0, help="seconds before answering OUTPUT")
    ap.add_argument("--nan-at", type=int, help="a NaN position in STATIC (-1) or this window's RESULT")
    ap.add_argument("--steps-off", type=int, default=0, help="misreport the step count by this")
    ap.add_argument("--window-off", type=int, default=0, help="misreport the window by this")
    ap.add_argument("--silent", action="store_true", help="never say HELLO")
    ap.add_argument("--broken-xdmf", action="store_true", help="answer OUTPUT with a grid whose tags cross")
    ap.add_argument("--config-meta", action="append", default=[], metavar="KEY=VALUE",
                    help="set KEY to VALUE in the CONFIG reply")
    ap.add_argument("--connect", required=True)
    args = ap.parse_args()
    if args.silent:
        time.sleep(3600)
    if args.major != hfcp.MAJOR:
        msg = hfcp.Message(hfcp.HELLO, meta={"role": args.role, "name": "scripted",
                                             "version": "x", "capabilities": ""})
        msg.major = args.major
        ep = hfcp.SolverEndpoint(args.connect, args.role)
        ep.send(msg)
        time.sleep(2)
        return 0
    if args.mode == "garbage":  # after its OUTPUT reply at fail_at windows done, 7 bytes unasked
        real_send = hfcp.SolverEndpoint.send

        def send(self, msg, timeout_ms=5000):
            real_send(self, msg, timeout_ms)
            if msg.type == hfcp.OUTPUT and msg.window == args.fail_at:
                self._sock.send(b"garbage")

        hfcp.SolverEndpoint.send = send
    return hfcp.run_participant(Scripted(args), args.connect)


if __name__ == "__main__":
    sys.exit(main())
