"""The benchmarks' output as a reader of their JSON lines relies on it, on scenes small enough
for a test. For lbm_bench: every line one JSON object, every case at every thread count, the
fields each case promises and their consistency (a scene's step cost from its fluid fraction and
rate, the lattice's footprint from its size). For protocol_bench and dem_bench: their lines and
fields. For all three: usage errors refused with exit code 2. No timing is checked: the rates
only have to be positive and finite.

    test_bench_output.py BIN_DIR
"""
import json
import math
import os
import subprocess
import sys
import unittest

BIN = None
SIZE = 128


def bench(*args, program="lbm_bench"):
    env = {k: v for k, v in os.environ.items() if not k.startswith("OMP_")}
    return subprocess.run([os.path.join(BIN, program), *args], capture_output=True, text=True,
                          timeout=300, env=env)


def positive(value):
    return math.isfinite(value) and value > 0


class LbmBench(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        p = bench("--quick", "--size", str(SIZE))
        cls.returncode, cls.stderr = p.returncode, p.stderr
        cls.rows = [json.loads(line) for line in p.stdout.splitlines()]

    def test_every_case_at_every_thread_count(self):
        self.assertEqual(self.returncode, 0, self.stderr)
        threads = sorted({r["threads"] for r in self.rows})
        self.assertEqual(threads, [1, 2][: min(2, os.cpu_count() or 1)])
        expected = {(c, p, t) for t in threads
                    for c, p in [("cavity", "double"), ("cavity", "float"),
                                 ("moving_discs", "double"), ("porous", "double"),
                                 ("porous_mask", "double")]}
        got = [(r["case"], r["precision"], r["threads"]) for r in self.rows]
        self.assertEqual(sorted(got), sorted(expected))

    def test_rates_are_positive_and_finite_on_the_lattice_asked_for(self):
        for r in self.rows:
            self.assertEqual((r["nx"], r["ny"]), (SIZE, SIZE), r)
            for key in ("mlups", "ceiling_mlups", "fraction"):
                self.assertTrue(positive(r[key]), (key, r))

    def test_cavity_footprints_are_the_lattice_and_the_ceiling_arrays(self):
        for r in self.rows:
            if r["case"] != "cavity":
                continue
            size = 8 if r["precision"] == "double" else 4
            # Nine populations a node, the lattice with its ghost ring.
            self.assertAlmostEqual(r["lattice_mb"], 9 * size * (SIZE + 2) ** 2 * 1e-6, delta=0.06)
            self.assertAlmostEqual(r["ceiling_mb"], 9 * size * SIZE ** 2 * 1e-6, delta=0.06)

    def test_moving_discs_keep_the_density_of_discs(self):
        for r in self.rows:
            if r["case"] == "moving_discs":
                self.assertEqual(r["discs"], round(3000 * SIZE ** 2 / 1024 ** 2))
                self.assertTrue(0.5 < r["fluid_fraction"] < 1, r)

    def test_porous_step_cost_follows_from_fluid_fraction_and_rate(self):
        for r in self.rows:
            if not r["case"].startswith("porous"):
                continue
            f = r["fluid_fraction"]
            self.assertTrue(0.1 < f <= 0.2, r)
            self.assertEqual(r["discs"] == 0, r["case"] == "porous_mask", r)
            self.assertIn(r["access"], ("gathers", "scalar"), r)  # compact steps, not dense rows
            # fraction, fluid_fraction and step_cost_vs_full are printed to three decimals and
            # cost_over_fluid_fraction to two: each quotient may be off by its own rounding and
            # by what the rounding of its two operands carries into it.
            fr, cost = r["fraction"], r["step_cost_vs_full"]
            self.assertAlmostEqual(cost, f / fr, delta=0.0005 + 0.0005 / fr + f * 0.0005 / fr ** 2)
            self.assertAlmostEqual(r["cost_over_fluid_fraction"], cost / f,
                                   delta=0.005 + 0.0005 / f + cost * 0.0005 / f ** 2)


class LbmBenchOptions(unittest.TestCase):
    def test_only_and_threads_select_one_line(self):
        p = bench("--quick", "--size", "64", "--only", "porous_mask", "--threads", "1")
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = [json.loads(line) for line in p.stdout.splitlines()]
        self.assertEqual([(r["case"], r["threads"], r["nx"]) for r in rows],
                         [("porous_mask", 1, 64)])

    def test_access_is_the_one_asked_for_and_auto_one_of_the_two(self):
        got = {}
        for access in ("auto", "gathers", "scalar"):
            p = bench("--quick", "--size", "64", "--only", "porous", "--threads", "1",
                      "--access", access)
            self.assertEqual(p.returncode, 0, p.stderr)
            rows = [json.loads(line) for line in p.stdout.splitlines()]
            self.assertEqual(len(rows), 1, rows)
            got[access] = rows[0]["access"]
        self.assertEqual(got["scalar"], "scalar")
        # Gathers need an AVX-512 build, which cannot run on a machine without AVX-512; where
        # the build gathers, auto takes the gathers on Intel alone.
        with open("/proc/cpuinfo") as cpu:
            info = cpu.read()
        if " avx512f" not in info:
            self.assertEqual(got["gathers"], "scalar")
        if got["gathers"] == "gathers":
            self.assertEqual(got["auto"], "gathers" if "GenuineIntel" in info else "scalar")
        else:
            self.assertEqual(got["gathers"], "scalar")
            self.assertEqual(got["auto"], "scalar")

    def test_usage_errors_exit_2_naming_the_option(self):
        for args, words in [(["--only", "cavities"], "--only takes cavity"),
                            (["--access", "fast"], "--access takes auto, gathers or scalar"),
                            (["--size", "10"], "--size needs a whole number of at least 64"),
                            (["--threads", "0"], "--threads needs a whole number of at least 1"),
                            (["--threads", "4096"], "--threads 4096 is more than"),
                            (["--bogus"], "unknown argument '--bogus'")]:
            p = bench(*args)
            self.assertEqual(p.returncode, 2, (args, p.stdout, p.stderr))
            self.assertIn(words, p.stderr, args)
            self.assertEqual(p.stdout, "", args)


class ProtocolBench(unittest.TestCase):
    def test_one_line_a_transport_with_the_window_bytes(self):
        p = bench("--quick", "--particles", "100", program="protocol_bench")
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = [json.loads(line) for line in p.stdout.splitlines()]
        self.assertEqual([r["transport"] for r in rows], ["ipc", "tcp"])
        for r in rows:
            self.assertEqual(r["particles"], 100)
            # Kinematics out (id, position, velocity, angular velocity), force and torque back.
            self.assertEqual((r["bytes_out"], r["bytes_back"]), (100 * 44, 100 * 28))
            for key in ("median_us", "bare_zmq_median_us", "ratio"):
                self.assertTrue(positive(r[key]), (key, r))

    def test_usage_errors_exit_2_naming_the_option(self):
        for args, words in [(["--particles", "-5"], "--particles needs a whole number of at least 1"),
                            (["--particles", "x"], "--particles needs a whole number"),
                            (["--rounds", "2"], "--rounds needs a whole number of at least 5"),
                            (["--bogus"], "unknown argument '--bogus'")]:
            p = bench(*args, program="protocol_bench")
            self.assertEqual(p.returncode, 2, (args, p.stdout, p.stderr))
            self.assertIn(words, p.stderr, args)
            self.assertEqual(p.stdout, "", args)
        p = bench("--help", program="protocol_bench")
        self.assertEqual((p.returncode, p.stderr), (0, ""))
        self.assertIn("usage: protocol_bench", p.stdout)


class DemBench(unittest.TestCase):
    def test_quick_run_gives_its_three_cases(self):
        p = bench("--quick", program="dem_bench")
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = [json.loads(line) for line in p.stdout.splitlines()]
        self.assertEqual([r["case"] for r in rows],
                         ["compression_10k", "bonded_rock_7317", "neighbor_build_10k"])
        for r in rows:
            self.assertTrue(positive(r["particle_steps_per_s"]), r)
        self.assertTrue(rows[2]["same_pairs"], "the two neighbour builds find the same pairs")

    def test_unknown_argument_exits_2_and_help_0(self):
        p = bench("--bogus", program="dem_bench")
        self.assertEqual((p.returncode, p.stdout), (2, ""))
        self.assertIn("usage: dem_bench", p.stderr)
        p = bench("--help", program="dem_bench")
        self.assertEqual(p.returncode, 0)
        self.assertIn("usage: dem_bench", p.stdout)


if __name__ == "__main__":
    BIN = sys.argv.pop(1)
    unittest.main()
