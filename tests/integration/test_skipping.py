"""cases/borehole_small to t = 120 with the closed pores skipped and with every pore in the lattice.

Skipping must leave out work and keep what the case measures:
  - the LBM updates fewer nodes (mean over the windows below 0.9 of the full run's);
  - the breakdown pressure (borehole pressure at the first broken bond) agrees within 1 %
    (measured: the same to every digit, 1.1343e-3);
  - the broken bonds at t = 120 agree within 5 % (measured 61 and 61; this small sample's count
    moves by a few per cent under any small change, see the case README);
  - the particles' exchange: every particle borders fluid here, so each window carries all of them
    both ways, with skipping as without.

    test_skipping.py BIN_DIR REPO_ROOT
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

import h5py

BIN = ROOT = None
END_TIME = 120.0


def run(folder, skip):
    case = os.path.join(ROOT, "cases", "borehole_small", "case.toml")
    cmd = [os.path.join(BIN, "orchestrator"), case, "--set", "output.folder=" + folder,
           "--set", "coupling.end_time=%g" % END_TIME, "--set", "output.interval=%g" % END_TIME,
           "--set", "lbm.threads=1", "--set", "lbm.skip_closed_pores=" + ("true" if skip else "false")]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        raise AssertionError("the run failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr[-3000:]))
    with open(os.path.join(folder, "series.csv")) as f:
        series = list(csv.DictReader(f))
    with h5py.File(os.path.join(folder, "dem.h5"), "r") as dem:
        first = float(dem["events"]["time"][0])
    ts = [float(r["time"]) for r in series]
    k = next(i for i, t in enumerate(ts) if t >= first)
    w = (first - ts[k - 1]) / (ts[k] - ts[k - 1])
    p_break = (1 - w) * float(series[k - 1]["borehole_pressure"]) + w * float(series[k]["borehole_pressure"])
    return {"series": series, "breakdown": p_break, "bonds": int(series[-1]["broken_bonds"]),
            "active": sum(float(r["lbm_active_nodes"]) for r in series) / len(series)}


class Skipping(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.full = run(os.path.join(cls.tmp.name, "full"), False)
        cls.skip = run(os.path.join(cls.tmp.name, "skip"), True)
        print("breakdown %.6g / %.6g, bonds at t = %g: %d / %d, mean active nodes %.0f / %.0f (full / skipping)"
              % (cls.full["breakdown"], cls.skip["breakdown"], END_TIME, cls.full["bonds"], cls.skip["bonds"],
                 cls.full["active"], cls.skip["active"]))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_fewer_nodes_are_updated(self):
        self.assertLess(self.skip["active"], 0.9 * self.full["active"])

    def test_breakdown_pressure_within_1_percent(self):
        self.assertAlmostEqual(self.skip["breakdown"] / self.full["breakdown"], 1.0, delta=0.01)

    def test_broken_bonds_within_5_percent(self):
        self.assertGreater(self.full["bonds"], 20, "too few broken bonds to compare")
        self.assertLessEqual(abs(self.skip["bonds"] - self.full["bonds"]), 0.05 * self.full["bonds"])

    def test_every_bordering_particle_is_exchanged(self):
        for r in self.full["series"] + self.skip["series"]:
            n = int(r["particles_from_dem"])
            self.assertEqual(int(r["particles_to_lbm"]), n)
            self.assertEqual(int(r["particles_from_lbm"]), n)


if __name__ == "__main__":
    BIN, ROOT = sys.argv.pop(1), sys.argv.pop(1)
    unittest.main()
