"""cases/settling_disc: the terminal velocity converges with resolution, and the pure-Python
alternate DEM (coupler_protocol/python/alt_dem.py) in place of dem_solver gives the same one.

    test_settling.py BIN_DIR REPO_ROOT
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

BIN = ROOT = None
RHO_S, R = 1.5, 0.1  # the case's disc


def terminal_velocity(run):
    """Mean speed once settled (t > 2.5), from the DEM's kinetic energy: |v| = sqrt(2 KE / m)."""
    with open(os.path.join(run, "series.csv")) as f:
        rows = list(csv.DictReader(f))
    m = RHO_S * math.pi * R * R
    v = [math.sqrt(2 * float(r["kinetic_energy"]) / m) for r in rows if float(r["time"]) > 2.5]
    return sum(v) / len(v)


def run_case(folder, *overrides):
    cmd = [os.path.join(BIN, "orchestrator"), os.path.join(ROOT, "cases", "settling_disc", "case.toml"),
           "--set", "output.folder=" + folder]
    for o in overrides:
        cmd += ["--set", o]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        raise AssertionError("run failed (%d): %s" % (p.returncode, p.stderr[-2000:]))
    return terminal_velocity(folder)


class SettlingDisc(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.coarse = run_case(os.path.join(cls.tmp.name, "coarse"))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_halving_the_spacing_changes_the_terminal_velocity_by_under_3_percent(self):
        # Diffusive scaling: dx halved at fixed tau, dt quartered.
        fine = run_case(os.path.join(self.tmp.name, "fine"), "lbm.nx=100", "lbm.ny=400", "lbm.dx=0.01",
                        "coupling.lbm_steps_per_window=4")
        change = abs(fine - self.coarse) / fine
        print("terminal velocity: dx 0.02 -> %.5f, dx 0.01 -> %.5f, change %.2f %%" % (
            self.coarse, fine, 100 * change))
        self.assertGreater(self.coarse, 0.1)  # it does settle
        self.assertLess(change, 0.03)

    def test_each_solver_took_exactly_windows_times_its_steps_per_window(self):
        with open(os.path.join(self.tmp.name, "coarse", "run.json")) as f:
            run = json.load(f)
        sub = run["subcycling"]
        self.assertEqual(run["status"], "done")
        self.assertEqual(run["dem_steps"], run["windows"] * sub["dem_steps_per_window"])
        self.assertEqual(run["lbm_steps"], run["windows"] * sub["lbm_steps_per_window"])
        # dt_window = n_lbm dt_lbm = n_dem dt_dem, the DEM step never above its stable one.
        self.assertAlmostEqual(sub["lbm_steps_per_window"] * sub["dt_lbm"], sub["dt_window"],
                               delta=1e-9 * sub["dt_window"])  # run.json keeps 10 digits
        self.assertAlmostEqual(sub["dem_steps_per_window"] * sub["dt_dem"], sub["dt_window"],
                               delta=1e-9 * sub["dt_window"])  # run.json keeps 10 digits
        self.assertLessEqual(sub["dt_dem"], sub["dt_dem_stable"])

    def test_python_alternate_dem_gives_the_same_terminal_velocity_within_2_percent(self):
        alt = run_case(os.path.join(self.tmp.name, "alt"),
                       "coupling.dem_command=/usr/bin/python3 " +
                       os.path.join(ROOT, "coupler_protocol", "python", "alt_dem.py"))
        print("terminal velocity: dem_solver %.5f, alt_dem.py %.5f" % (self.coarse, alt))
        self.assertLess(abs(alt - self.coarse) / self.coarse, 0.02)


if __name__ == "__main__":
    BIN, ROOT = sys.argv.pop(1), sys.argv.pop(1)
    unittest.main()
