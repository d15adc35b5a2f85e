"""cases/borehole_small, run whole: what a hydraulic fracture must show (issue: the borehole case).

  - the first broken bonds lie at the borehole wall (within two of the largest radii);
  - tensile breaks are the majority of the early events;
  - cracks grow from the wall outward;
  - the fluid pressure in the cracks rises above its initial value: fluid follows the crack.

    test_borehole.py BIN_DIR REPO_ROOT
"""
import os
import subprocess
import sys
import tempfile
import tomllib
import unittest

import h5py
import numpy as np

BIN = ROOT = None


class BoreholeSmall(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.run_dir = os.path.join(cls.tmp.name, "run")
        case = os.path.join(ROOT, "cases", "borehole_small", "case.toml")
        with open(case, "rb") as f:
            cls.case = tomllib.load(f)
        p = subprocess.run([os.path.join(BIN, "orchestrator"), case, "--set", "output.folder=" + cls.run_dir],
                           capture_output=True, text=True, timeout=600)
        if p.returncode != 0:
            raise AssertionError("the run failed (%d):\n%s" % (p.returncode, p.stderr[-3000:]))
        with h5py.File(os.path.join(cls.run_dir, "dem.h5"), "r") as dem:
            ev = dem["events"]
            cls.t, cls.xy, cls.mode = ev["time"][...], ev["x"][...], ev["mode"][...]
        hole = cls.case["dem"]["packing"]["hole"]
        cls.centre, cls.hole_radius = np.array(hole[:2]), hole[2]
        cls.r_max = cls.case["dem"]["packing"]["r_max"]
        cls.dist = np.hypot(*(cls.xy - cls.centre).T)
        print("%d broken bonds, first at t = %.4g" % (len(cls.t), cls.t[0] if len(cls.t) else float("nan")))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def early(self):
        """The first tenth of the events, at least 10."""
        self.assertGreaterEqual(len(self.t), 20, "too few broken bonds to judge")
        return max(10, len(self.t) // 10)

    def test_first_breaks_lie_at_the_borehole_wall(self):
        n = 5
        self.assertGreaterEqual(len(self.t), n)
        limit = self.hole_radius + 2 * self.r_max
        print("first %d breaks at distances %s (wall %.2f, limit %.2f)" % (
            n, np.round(self.dist[:n], 2), self.hole_radius, limit))
        self.assertTrue(np.all(self.dist[:n] <= limit))

    def test_tensile_breaks_dominate_early(self):
        k = self.early()
        tensile = np.mean(self.mode[:k] == 0)
        print("tensile share of the first %d events: %.2f" % (k, tensile))
        self.assertGreater(tensile, 0.5)

    def test_cracks_grow_outward(self):
        k = self.early()
        first, last = self.dist[:k].mean(), self.dist[-k:].mean()
        print("mean distance of the first %d events %.2f, of the last %d %.2f" % (k, first, k, last))
        self.assertGreater(last, first + self.r_max)

    def test_fluid_follows_the_crack(self):
        with h5py.File(os.path.join(self.run_dir, "lbm.h5"), "r") as lbm:
            nx, ny, dx = int(lbm.attrs["nx"]), int(lbm.attrs["ny"]), float(lbm.attrs["dx"])
            x0, y0 = float(lbm.attrs["x0"]), float(lbm.attrs["y0"])
            last = lbm["fields"][sorted(lbm["fields"])[-1]]
            p, kind = last["p"][...], last["kind"][...]
        x = x0 + (np.arange(nx) + 0.5) * dx
        y = y0 + (np.arange(ny) + 0.5) * dx
        X, Y = np.meshgrid(x, y)
        r = np.hypot(X - self.centre[0], Y - self.centre[1])
        # Fluid beyond the borehole wall, near broken bonds: the crack.
        outside = (kind == 0) & (r > self.hole_radius + self.r_max)
        near = np.zeros_like(outside)
        for ex, ey in self.xy[self.dist > self.hole_radius + self.r_max]:
            near |= (np.abs(X - ex) < 2 * dx) & (np.abs(Y - ey) < 2 * dx)
        crack = outside & near
        self.assertGreater(crack.sum(), 10, "no fluid nodes in the cracks")
        p_crack = np.median(p[crack])
        p_bore = np.median(p[(kind == 0) & (r < self.hole_radius - self.r_max)])
        print("median gauge pressure in the cracks %.3g, in the borehole %.3g (initially 0)" % (p_crack, p_bore))
        self.assertGreater(p_crack, 0.1 * p_bore)


if __name__ == "__main__":
    BIN, ROOT = sys.argv.pop(1), sys.argv.pop(1)
    unittest.main()
