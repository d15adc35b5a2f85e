"""Every stability and sanity detector of lbm_solver, dem_solver and the orchestrator, tripped by
a tiny case in detector_cases/: the exit code (2 refused before running, 1 stopped) and the words
its message must hold; the edge cases (one per executable, at the edge of the stability maps)
exit 0 with finite outputs. Gaps the stability sweep found are expected failures: each passes
once its detector exists (and then unittest reports an unexpected success: drop the marker).

    test_detectors.py BIN_DIR REPO_ROOT

(REPO_ROOT as for the other integration tests; the cases live beside this file.)
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

BIN = ROOT = None
CASES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "detector_cases")

# (case in detector_cases/, executable, exit code, words the message must hold)
DETECTORS = [
    ("lbm_tau_half", "lbm_solver", 2, ["[lbm] tau", "must be above 1/2"]),
    ("lbm_tau_below_min", "lbm_solver", 2, ["tau = 0.505", "below the limit 0.51"]),
    ("lbm_dt_below_tau_min", "lbm_solver", 2, ["below the limit 0.51", "raise dt"]),
    ("lbm_mach_limit", "lbm_solver", 2, ["lattice Mach number", "exceeds the limit 0.1"]),
    ("lbm_max_mach_stop", "lbm_solver", 1, ["Mach number past the limit", "(limit 0.2)",
                                            "lower the velocity or raise tau"]),
    ("lbm_pressure_side_vacuum", "lbm_solver", 1, ["Mach number past the limit", "step 1:"]),
    ("lbm_density_nan", "lbm_solver", 1, ["would overflow the density", "lower the injection rate"]),
    ("lbm_disc_left_domain", "lbm_solver", 1, ["disc 0 left the lattice",
                                               "lower the particle's speed"]),
    ("lbm_disc_outside", "lbm_solver", 2, ["[lbm.disc] x", "outside the domain"]),
    ("lbm_sides_not_paired", "lbm_solver", 2, ["left and right must both be periodic"]),
    ("lbm_pressure_side_density", "lbm_solver", 2, ["[lbm.left] pressure = -100 leaves the fluid no density"]),
    ("lbm_nan_input", "lbm_solver", 2, ["initial_velocity = nan must be a finite number"]),
    ("lbm_injection_outside", "lbm_solver", 2, ["[lbm.injection] center lies outside the domain"]),
    ("lbm_injection_no_node", "lbm_solver", 2, ["[lbm.injection] radius", "holds no lattice node"]),
    ("lbm_injection_no_ceiling", "lbm_solver", 2, ["[lbm.injection] ceiling must be positive"]),
    ("lbm_no_end_time", "lbm_solver", 2, ["end_time must be positive"]),
    ("dem_step_above_critical", "dem_solver", 2, ["[dem] time_step", "critical step is",
                                                  "safety factor 0.8", "lower the time step"]),
    ("dem_safety_factor_above_one", "dem_solver", 2, ["safety_factor = 1.5 is out of range"]),
    ("dem_damping_ratio_one", "dem_solver", 2, ["damping_ratio = 1 is out of range"]),
    ("dem_local_damping_one", "dem_solver", 2, ["local_damping = 1 is out of range"]),
    ("dem_no_stiffness", "dem_solver", 2, ["kn or modulus must be given"]),
    ("dem_non_finite_state", "dem_solver", 1, ["energy overflowed", "unstable",
                                               "lower the time step", "check the stiffnesses"]),
    ("dem_two_sources", "dem_solver", 2, ["exactly one particle source"]),
    ("dem_grip_empty", "dem_solver", 2, ["box holds no particle"]),
    ("dem_servo_no_speed", "dem_solver", 2, ["max_speed must be positive"]),
    ("dem_wall_zero_normal", "dem_solver", 2, ["normal must not be zero"]),
    ("dem_no_end_time", "dem_solver", 2, ["end_time must be positive"]),
    ("orch_lbm_refuses", "orchestrator", 2, ["solver 'lbm' reported an error during set-up",
                                             "must be above 1/2"]),
    ("orch_dem_refuses", "orchestrator", 2, ["solver 'dem' reported an error during set-up",
                                             "critical step"]),
    ("orch_lbm_stops", "orchestrator", 1, ["solver 'lbm' reported an error in window",
                                           "the fluid cannot follow it"]),
    ("orch_disc_left_domain", "orchestrator", 1, ["solver 'lbm' reported an error in window",
                                                  "the fluid cannot follow it"]),
    ("orch_step_deadline", "orchestrator", 1, ["sent nothing within", "[coupling] step_deadline"]),
    ("orch_bad_command", "orchestrator", 2, ["cannot start the dem solver"]),
    ("orch_solver_exits", "orchestrator", 1, ["solver 'lbm'", "exited with code 1"]),
    ("orch_too_many_windows", "orchestrator", 2, ["[coupling] end_time", "windows"]),
    ("orch_bad_endpoint", "orchestrator", 2, ["endpoint", "must start with tcp:// or ipc://"]),
    ("orch_no_steps_per_window", "orchestrator", 2, ["lbm_steps_per_window = 0 is out of range"]),
]

EDGES = [("lbm_edge_stable", "lbm_solver"), ("dem_edge_stable", "dem_solver"),
         ("orch_edge_stable", "orchestrator")]

# A stopped run must say what to change (the sweep's rule for "stopped", sweep.py).
REMEDY = re.compile(r"\b(lower|raise|reduce|refine|increase|decrease|check|coarsen|shorten)\b|"
                    r"\[[a-z_.]+\] [a-z_]+", re.I)


def run(name, exe, folder, *extra, timeout=120):
    cmd = [os.path.join(BIN, exe), os.path.join(CASES, name + ".toml"),
           "--set", "output.folder=" + folder] + list(extra)
    with tempfile.TemporaryDirectory() as sock:
        if exe == "orchestrator" and "endpoint" not in name:
            # The orchestrator leaves its ipc socket behind: put it where it is removed.
            cmd += ["--set", 'coupling.endpoint="ipc://%s"' % os.path.join(sock, "orch.sock")]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def nonfinite(folder):
    """Where the outputs hold a NaN or Inf: HDF5 datasets, CSV lines, JSON numbers."""
    bad = []
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            if name.endswith(".h5"):
                with h5py.File(path, "r") as f:
                    f.visititems(lambda k, o: bad.append(name + ":" + k)
                                 if isinstance(o, h5py.Dataset) and o.dtype.kind in "fc"
                                 and not np.all(np.isfinite(o[...])) else None)
            elif name.endswith(".csv"):
                with open(path) as f:
                    for i, line in enumerate(f.read().splitlines()[1:], start=2):
                        for cell in line.split(","):
                            try:
                                if not math.isfinite(float(cell)):
                                    bad.append("%s:line %d" % (name, i))
                                    break
                            except ValueError:
                                pass
            elif name.endswith(".json"):
                found = []
                with open(path) as f:
                    json.loads(f.read(), parse_constant=found.append)
                bad += [name + ":" + c for c in found]
    return bad


def h5_files(folder):
    return [n for _, _, fs in os.walk(folder) for n in fs if n.endswith(".h5")]


class Detectors(unittest.TestCase):
    """One test per detector (methods added below from DETECTORS)."""

    def check(self, name, exe, code, words):
        with tempfile.TemporaryDirectory() as d:
            p = run(name, exe, d)
            self.assertEqual(p.returncode, code, "%s\nstdout:\n%s\nstderr:\n%s" %
                             (name, p.stdout[-2000:], p.stderr[-2000:]))
            for w in words:
                self.assertIn(w, p.stderr)
            if code == 2:
                # Refused before running: nothing written.
                self.assertEqual(h5_files(d), [], "exit 2 after writing output")
            else:
                # Stopped at the bad step: what was written before it holds no NaN or Inf.
                self.assertEqual(nonfinite(d), [], "%s left a non-finite value in its output" % name)


def _detector_test(entry):
    def test(self):
        self.check(*entry)
    test.__doc__ = "%s: %s exits %d with %s" % (entry[0], entry[1], entry[2], entry[3])
    return test


for _entry in DETECTORS:
    setattr(Detectors, "test_" + _entry[0], _detector_test(_entry))


class Edges(unittest.TestCase):
    """The stable case at the edge of each map runs through with finite outputs."""

    def check(self, name, exe):
        with tempfile.TemporaryDirectory() as d:
            p = run(name, exe, d)
            self.assertEqual(p.returncode, 0, p.stderr[-2000:])
            self.assertTrue(h5_files(d), "no HDF5 output")
            self.assertEqual(nonfinite(d), [])


for _name, _exe in EDGES:
    setattr(Edges, "test_" + _name, lambda self, n=_name, e=_exe: self.check(n, e))


class Gaps(unittest.TestCase):
    """What the stability sweep first found missing (README.md, "Failures"), each with the
    behaviour its detector now gives."""

    def test_float_overflow_in_the_last_steps_is_not_written_as_a_finished_run(self):
        # Once: one step of lbm_density_nan exited 0 with inf in lbm.h5 and lbm_series.csv.
        with tempfile.TemporaryDirectory() as d:
            p = run("lbm_density_nan", "lbm_solver", d, "--set", "lbm.end_time=0.0390625")
            self.assertEqual(nonfinite(d), [])
            self.assertEqual(p.returncode, 1)

    def test_dem_energy_overflow_stops_the_run(self):
        # Once: exit 0 with inf kinetic energy in dem_series.csv (dem_energy_overflow.toml).
        with tempfile.TemporaryDirectory() as d:
            p = run("dem_energy_overflow", "dem_solver", d)
            self.assertEqual(p.returncode, 1)
            self.assertIn("unstable", p.stderr)

    def test_coupled_dem_blow_up_is_a_run_time_failure_that_says_what_to_change(self):
        # Once: exit 2 after 338 windows, "lbm: disc 0: centre outside the domain": the DEM's
        # finite-but-huge state reached the LBM, which refused the disc as a bad input.
        with tempfile.TemporaryDirectory() as d:
            p = run("orch_dem_stops", "orchestrator", d)
            self.assertEqual(p.returncode, 1, p.stderr[-2000:])
            self.assertRegex(p.stderr, REMEDY)

    def test_disc_leaving_the_lattice_in_a_coupled_run_says_what_to_change(self):
        # Once: "lbm: disc 0 left the domain at step 2 (centre 10.000000, -9.58)" in lattice
        # units, without the cause or a remedy.
        with tempfile.TemporaryDirectory() as d:
            p = run("orch_disc_left_domain", "orchestrator", d)
            self.assertEqual(p.returncode, 1)
            self.assertRegex(p.stderr.splitlines()[-1], REMEDY)

    def test_connect_deadline_is_named_when_it_passes(self):
        # Once: "no message from any solver within 0 ms" when the deadline passed inside the
        # wait.
        with tempfile.TemporaryDirectory() as d:
            p = run("orch_connect_deadline", "orchestrator", d)
            self.assertEqual(p.returncode, 1)
            self.assertIn("connect_deadline", p.stderr)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    BIN, ROOT = os.path.abspath(sys.argv.pop(1)), os.path.abspath(sys.argv.pop(1))
    unittest.main()
