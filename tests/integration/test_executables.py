"""The executables as a user meets them: bad cases refused with exit code 2 and a message naming
the key and line, standalone runs writing HDF5 and XDMF that open, and a coupled run surviving a
dead or stopped real solver with the other solver's output intact.

    test_executables.py BIN_DIR REPO_ROOT
"""
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

import h5py
import numpy as np

BIN = ROOT = None


def exe(name):
    return os.path.join(BIN, name)


def case(*parts):
    return os.path.join(ROOT, "cases", *parts)


def run(cmd, timeout=120, cwd=None):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=cwd)


def read(path):
    with open(path) as f:
        return f.read()


def write(folder, name, text):
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write(text)
    return path


class LbmSolver(unittest.TestCase):
    def test_a_case_with_tau_switches_to_dt_by_set(self):
        # tau = 0 is "not given" (KEYS.md), but a given 0 was refused as "must be above 1/2".
        p = run([exe("lbm_solver"), case("schaefer_turek_2d1", "case.toml"), "--check",
                 "--set", "lbm.tau=0", "--set", "lbm.dt=4e-4"])
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("tau = 0.548", p.stdout)

    def test_tau_at_one_half_is_refused_naming_the_key(self):
        p = run([exe("lbm_solver"), case("poiseuille", "case.toml"), "--set", "lbm.tau=0.5"])
        self.assertEqual(p.returncode, 2)
        self.assertIn("--set lbm.tau=0.5: [lbm] tau", p.stderr)

    def test_unknown_key_is_refused_with_file_and_line(self):
        with tempfile.TemporaryDirectory() as d:
            text = read(case("poiseuille", "case.toml")).replace("nu = 0.1", "nu = 0.1\nviscosity = 2")
            p = run([exe("lbm_solver"), write(d, "bad.toml", text)])
            self.assertEqual(p.returncode, 2)
            self.assertRegex(p.stderr, r"bad\.toml:\d+: \[lbm\] viscosity unknown key")

    def test_disc_outside_the_domain_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            text = read(case("schaefer_turek_2d1", "case.toml")).replace("x = [0.2, 0.2]", "x = [2.19, 0.2]")
            p = run([exe("lbm_solver"), write(d, "bad.toml", text), "--check"])
            self.assertEqual(p.returncode, 2)
            self.assertRegex(p.stderr, r"bad\.toml:\d+: \[lbm\.disc\] x puts the disc .* outside the domain")

    def test_check_refuses_a_bad_output_section_as_the_run_does(self):
        check_refuses_bad_output(self, "lbm_solver", case("poiseuille", "case.toml"))

    def test_an_end_time_beyond_any_step_count_is_refused(self):
        check_refuses_endless_run(self, "lbm_solver", case("poiseuille", "case.toml"), "lbm")

    def test_check_refuses_what_the_lattice_would(self):
        # Each of these passed --check and was refused only by the run, without file or line.
        borehole = [case("borehole_small", "case.toml"), "--check", "--set", "lbm.end_time=1"]
        for args, words in [
                ([case("poiseuille", "case.toml"), "--check", "--set",
                  "lbm.disc=[{x=[0.06,50.0],r=0.01}]"],  # periodic sides: no edge check
                 "[lbm.disc] x puts the disc's centre outside the domain [0, 0.125] x [0, 1]"),
                (borehole + ["--set", "lbm.injection.center=[30.0,12.5]"],
                 "[lbm.injection] center lies outside the domain [0, 25]"),
                (borehole + ["--set", "lbm.injection.radius=1e-9"],
                 "[lbm.injection] radius = 1e-09 holds no lattice node (dx = 0.0625)"),
                ([case("poiseuille", "case.toml"), "--check", "--set", "lbm.gravity=[inf, 0.0]"],
                 "[lbm] gravity = inf must be a finite number")]:
            p = run([exe("lbm_solver"), *args])
            self.assertEqual(p.returncode, 2, (args, p.stderr))
            self.assertIn(words, p.stderr, args)
        p = run([exe("lbm_solver"), *borehole, "--set", "lbm.injection.radius=0.05"])
        self.assertEqual(p.returncode, 0, p.stderr)  # the nearest node is 0.0442 away

    def test_check_prints_the_derived_quantities_and_runs_nothing(self):
        with tempfile.TemporaryDirectory() as d:
            p = run([exe("lbm_solver"), case("poiseuille", "case.toml"), "--check", "--set", "output.folder=" + d])
            self.assertEqual(p.returncode, 0, p.stderr)
            for word in ("tau = 0.8", "Mach", "Reynolds", "dt = "):
                self.assertIn(word, p.stdout)
            self.assertFalse(os.path.exists(os.path.join(d, "lbm.h5")))

    def test_standalone_run_writes_fields_that_open(self):
        with tempfile.TemporaryDirectory() as d:
            p = run([exe("lbm_solver"), case("couette", "case.toml"), "--set", "output.folder=" + d,
                     "--set", "lbm.end_time=4.0", "--set", "output.interval=1.0"])
            self.assertEqual(p.returncode, 0, p.stderr)
            with h5py.File(os.path.join(d, "lbm.h5"), "r") as f:
                groups = sorted(f["fields"])
                self.assertEqual(len(groups), 5)
                u = f["fields"][groups[-1]]["u"]
                self.assertEqual(u.shape, (32, 4, 3))
                self.assertGreater(u[-1, 0, 0], u[0, 0, 0])  # the top wall drags the fluid
            root = ET.parse(os.path.join(d, "lbm.xmf")).getroot()
            self.assertEqual(len(root.findall(".//Grid[@GridType='Uniform']")), 5)


    def test_the_channel_cases_give_their_analytic_profiles_in_model_units(self):
        # The cases' READMEs (REFERENCES.md): between halfway bounce-back walls H = 1 apart, at
        # nu = 0.1, a body force g = 0.01 gives u = g / (2 nu) y (H - y) and a top wall at
        # U = 0.01 gives u = U y / H, both steady after 4 to 6 diffusion times H^2 / nu. TRT at
        # its magic parameter gives the parabola to round-off, and either the line; so the
        # case reading, the units and the output are checked to 1e-9 of the peak.
        for name, exact in (("poiseuille", lambda y: 0.01 / 0.2 * y * (1.0 - y)),
                            ("couette", lambda y: 0.01 * y)):
            with self.subTest(name), tempfile.TemporaryDirectory() as d:
                p = run([exe("lbm_solver"), case(name, "case.toml"), "--set", "output.folder=" + d])
                self.assertEqual(p.returncode, 0, p.stderr)
                with h5py.File(os.path.join(d, "lbm.h5"), "r") as f:
                    dx, y0 = f.attrs["dx"], f.attrs["y0"]
                    u = f["fields"][sorted(f["fields"])[-1]]["u"][...]
                y = y0 + (np.arange(u.shape[0]) + 0.5) * dx
                want = exact(y)
                for i in range(u.shape[1]):
                    np.testing.assert_allclose(u[:, i, 0], want, rtol=0, atol=1e-9 * want.max())
                np.testing.assert_allclose(u[:, :, 1], 0.0, atol=1e-12)

    def test_solid_mask_from_hdf5_becomes_wall_nodes(self):
        with tempfile.TemporaryDirectory() as d:
            mask = np.zeros((32, 4))
            mask[10:14, 1:3] = 1
            with h5py.File(os.path.join(d, "mask.h5"), "w") as f:
                f["solid"] = mask
            text = read(case("poiseuille", "case.toml")).replace(
                "end_time = 60.0", 'end_time = 1.0\nsolid_mask = "mask.h5:/solid"')
            p = run([exe("lbm_solver"), write(d, "case.toml", text), "--set", "output.folder=" + d])
            self.assertEqual(p.returncode, 0, p.stderr)
            with h5py.File(os.path.join(d, "lbm.h5"), "r") as f:
                kind = f["fields"][sorted(f["fields"])[-1]]["kind"][...]
            self.assertTrue(np.array_equal(kind == 1, mask == 1))

    def test_compact_steps_give_the_dense_fields(self):
        # A channel 60 % solid: stepped over its fluid nodes alone (the default) or in dense rows,
        # the written fields agree bit for bit, and so does the series, row by row (between
        # outputs the compact steps keep the fluid in their own array).
        with tempfile.TemporaryDirectory() as d:
            mask = (np.random.default_rng(3).random((32, 4)) < 0.6).astype(float)
            with h5py.File(os.path.join(d, "mask.h5"), "w") as f:
                f["solid"] = mask
            text = read(case("poiseuille", "case.toml")).replace(
                "end_time = 60.0", 'end_time = 5.0\nsolid_mask = "mask.h5:/solid"')
            path = write(d, "case.toml", text)
            fields, series = [], []
            for compact in ("true", "false"):
                out = os.path.join(d, compact)
                p = run([exe("lbm_solver"), path, "--set", "output.folder=" + out,
                         "--set", "lbm.compact_steps=" + compact, "--set", "lbm.series_every=7"])
                self.assertEqual(p.returncode, 0, p.stderr)
                with h5py.File(os.path.join(out, "lbm.h5"), "r") as f:
                    last = f["fields"][sorted(f["fields"])[-1]]
                    fields.append((last["p"][...], last["u"][...]))
                series.append(read(os.path.join(out, "lbm_series.csv")))
            self.assertGreater(np.abs(fields[1][1]).max(), 0.0)  # the fluid moves
            self.assertGreater(series[0].count("\n"), 5)
            self.assertEqual(series[0], series[1])
            self.assertTrue(np.array_equal(fields[0][0], fields[1][0]))
            self.assertTrue(np.array_equal(fields[0][1], fields[1][1]))

    def test_mask_of_the_wrong_shape_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            with h5py.File(os.path.join(d, "mask.h5"), "w") as f:
                f["solid"] = np.zeros((4, 32))
            text = read(case("poiseuille", "case.toml")).replace(
                "end_time = 60.0", 'end_time = 1.0\nsolid_mask = "mask.h5:/solid"')
            p = run([exe("lbm_solver"), write(d, "case.toml", text)])
            self.assertEqual(p.returncode, 2)
            self.assertIn("solid_mask must be a (ny, nx) = (32, 4) array", p.stderr)
            # A mask of another, far larger lattice is refused from its shape, unread: read
            # first, its 160 GB gave a bare std::bad_alloc, exit 1 (the file holds no values).
            with h5py.File(os.path.join(d, "mask.h5"), "w") as f:
                f.create_dataset("solid", shape=(400000, 400000), dtype="u1", chunks=(1000, 1000),
                                 compression="gzip")
            p = run([exe("lbm_solver"), os.path.join(d, "case.toml"), "--check"])
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("solid_mask must be a (ny, nx) = (32, 4) array", p.stderr)
            # A mask file not there, or not HDF5: "<path>: cannot open as HDF5", with no key or line.
            os.mkdir(os.path.join(d, "folder.h5"))
            for name, words in (("none.h5", "none.h5: no such file"),
                                ("case.toml", "case.toml: cannot open as HDF5 (not an HDF5 file"),
                                ("folder.h5", "folder.h5: is not a file")):
                p = run([exe("lbm_solver"), os.path.join(d, "case.toml"), "--check",
                         "--set", "lbm.solid_mask=%s:/solid" % os.path.join(d, name)])
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn('[lbm] solid_mask = "%s:/solid": ' % os.path.join(d, name), p.stderr)
                self.assertIn(words, p.stderr)

    def test_a_section_given_a_value_is_named_as_such(self):
        # It was "unknown section or top-level key 'lbm'", though [lbm] is a section it knows.
        p = run([exe("lbm_solver"), case("couette", "case.toml"), "--check", "--set", "lbm=5"])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("--set lbm=5: 'lbm' must be a section, [lbm], not a value", p.stderr)

    def test_a_run_folder_that_cannot_be_made_is_named(self):
        # A file where the folder goes ended in "run failed: filesystem error: cannot create
        # directories: Not a directory".
        with tempfile.TemporaryDirectory() as d:
            blocker = write(d, "taken", "")
            for program, path in (("lbm_solver", case("couette", "case.toml")),
                                  ("dem_solver", case("two_discs", "case.toml")),
                                  ("orchestrator", case("settling_disc", "case.toml"))):
                p = run([exe(program), path, "--set", "output.folder=" + os.path.join(blocker, "run")])
                self.assertEqual(p.returncode, 1, program + ": " + p.stderr)
                self.assertIn(os.path.join(blocker, "run") + ": cannot create the run folder (Not a "
                              "directory); name another with [output] folder", p.stderr)

    def test_a_start_faster_than_the_lattice_carries_is_refused_naming_the_key(self):
        # Only the sides' velocities were checked: these ran and stopped at step 1 with a NaN.
        tg = case("taylor_green", "case.toml")
        for sets, words in ((["--set", "lbm.initial_velocity=[1e300, 0.0]"], "[lbm] initial_velocity gives"),
                            (["--set", "lbm.taylor_green=1e300"], "[lbm] taylor_green gives")):
            p = run([exe("lbm_solver"), tg, "--check"] + sets)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(words + " a lattice Mach number of", p.stderr)
        # A side's speed and pressure passed --check, and the run refused them naming no key, the
        # speed in lattice units ("boundary left: velocity 0.833333 exceeds the Mach limit 0.3").
        st = case("schaefer_turek_2d1", "case.toml")
        for sets, words in ((["--set", "lbm.left.velocity=[10,0]"],
                             "--set lbm.left.velocity=[10,0]: [lbm.left] velocity gives a lattice Mach number of"),
                            (["--set", "lbm.right.pressure=-1e9"],
                             "--set lbm.right.pressure=-1e9: [lbm.right] pressure = -1e+09 leaves the fluid "
                             "no density: a gauge pressure must be above")):
            for check in (["--check"], []):
                with tempfile.TemporaryDirectory() as d:
                    p = run([exe("lbm_solver"), st, "--set", "output.folder=" + d] + check + sets)
                    self.assertEqual(p.returncode, 2, p.stderr)
                    self.assertIn(words, p.stderr)
        with tempfile.TemporaryDirectory() as d:
            text = read(case("schaefer_turek_2d1", "case.toml"))
            for line, key in (("r = 0.05\n", "v"), ("r = 0.05\nomega = 1e6\n", "omega")):
                bad = text.replace("r = 0.05\n", line if key == "omega" else "r = 0.05\nv = [1e3, 0.0]\n")
                p = run([exe("lbm_solver"), write(d, "case.toml", bad), "--check"])
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertRegex(p.stderr, r"case\.toml:\d+: \[lbm\.disc\] %s gives a lattice Mach" % key)

    def test_a_lattice_past_the_machines_memory_is_refused_before_it_is_built(self):
        # The check passed it, and the run failed with a bare std::bad_alloc, exit 1.
        for args in (["--check"], []):
            p = run([exe("lbm_solver"), case("poiseuille", "case.toml"), "--set", "lbm.nx=2000000000",
                     "--set", "lbm.ny=2000000000"] + args)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("[lbm] nx = 2000000000 by ny = 2000000000: the lattice's arrays alone need",
                          p.stderr)
            self.assertIn("GB of memory", p.stderr)

    def test_a_refused_request_for_memory_is_named(self):
        # Under a limit on the process's address space the lattice passes the check against the
        # machine's memory, and its allocation fails: the run said only "std::bad_alloc".
        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (400 << 20, 400 << 20))
        p = subprocess.run([exe("lbm_solver"), case("poiseuille", "case.toml"), "--set", "lbm.nx=3000",
                            "--set", "lbm.ny=3000"], capture_output=True, text=True, timeout=120,
                           preexec_fn=limit)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn("lbm_solver: run failed: out of memory: the system refused a request for memory",
                      p.stderr)


def check_refuses_bad_output(test, solver, case_file):
    """--check refuses an out-of-range [output] value and an unknown [output] key, with exit code 2
    and the key named, as the run itself does."""
    for args in (["--check"], []):
        p = run([exe(solver), case_file, *args, "--set", "output.interval=-1"])
        test.assertEqual(p.returncode, 2, (args, p.stderr))
        test.assertIn("--set output.interval=-1: [output] interval = -1 is out of range", p.stderr)
    text = read(case_file)
    test.assertIn("[output]", text)
    with tempfile.TemporaryDirectory() as d:
        bad = write(d, "bad.toml", text.replace("[output]", "[output]\nevery = 3"))
        p = run([exe(solver), bad, "--check"])
        test.assertEqual(p.returncode, 2, p.stderr)
        test.assertRegex(p.stderr, r"bad\.toml:\d+: \[output\] every unknown key")


def check_refuses_endless_run(test, solver, case_file, section):
    """An end time whose step count no integer holds is refused with exit code 2 (it used to
    overflow to a negative count and run nothing, with exit code 0)."""
    p = run([exe(solver), case_file, "--check", "--set", section + ".end_time=1e300"])
    test.assertEqual(p.returncode, 2, p.stderr)
    test.assertRegex(p.stderr, r"\[" + section + r"\] end_time = 1e\+300 takes .* steps of .*, more than")


class DemSolver(unittest.TestCase):
    def test_check_refuses_a_bad_output_section_as_the_run_does(self):
        check_refuses_bad_output(self, "dem_solver", case("two_discs", "case.toml"))

    def test_an_end_time_beyond_any_step_count_is_refused(self):
        check_refuses_endless_run(self, "dem_solver", case("two_discs", "case.toml"), "dem")

    def test_a_disc_in_two_grips_is_refused(self):
        # It ran: the disc moved as the later grip, and its reaction counted in both grips' forces.
        p = run([exe("dem_solver"), case("triangular_tension", "case.toml"), "--check", "--set",
                 "dem.grip=[{box=[-1.0,100.0,-1.0,0.6],velocity=[0.0,0.0]},"
                 "{box=[-1.0,100.0,-1.0,100.0],velocity=[0.0,1.0e-3]}]"])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("[dem.grip] box holds particle 0 at (0.5, 0.5), which grip 0 holds already",
                      p.stderr)

    def test_two_listed_discs_on_one_centre_are_refused(self):
        # No contact between them has a direction, so no stiffness bounds the step: with the step
        # derived it came out infinite, and with dem.time_step set --check passed ("critical step
        # inf") and the run stopped as unstable, exit 1. A particles file was refused so already.
        for step in (["--set", "dem.time_step=0"], []):
            p = run([exe("dem_solver"), case("two_discs", "case.toml"), "--check", "--set",
                     "dem.particle=[{x=[0.0,0.0],r=0.5},{x=[0.0,0.0],r=0.4}]"] + step)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("[dem.particle] x is the centre of particle 0 too", p.stderr)

    def test_step_above_the_critical_one_is_refused_with_both_numbers(self):
        p = run([exe("dem_solver"), case("two_discs", "case.toml"), "--set", "dem.time_step=0.1"])
        self.assertEqual(p.returncode, 2)
        self.assertIn("--set dem.time_step=0.1: [dem] time_step", p.stderr)
        self.assertIn("critical step", p.stderr)

    def test_bad_key_names_file_and_line(self):
        with tempfile.TemporaryDirectory() as d:
            text = read(case("two_discs", "case.toml")).replace("damping_ratio = 0.1", "damping = 0.1")
            p = run([exe("dem_solver"), write(d, "bad.toml", text)])
            self.assertEqual(p.returncode, 2)
            self.assertRegex(p.stderr, r"bad\.toml:\d+: \[dem\.contact\] damping unknown key")

    def test_a_rock_too_large_to_build_is_refused_before_it_is_built(self):
        # Each took minutes and gigabytes before it gave up or was killed.
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "never_written.h5")
            for args, words in (
                    ([case("triangular_tension", "case.toml"), "--check", "--set",
                      "dem.lattice.nx=100000", "--set", "dem.lattice.ny=100000"],
                     "[dem.lattice] nx times ny is more than the 1e7 discs"),
                    ([case("borehole_small", "case.toml"), "--check", "--set",
                      "dem.packing.r_min=1e-300"],
                     "--set dem.packing.r_min=1e-300: [dem.packing] r_min 1e-300 in a 25 x 25 "
                     "rectangle allows up to inf discs"),
                    # These named neither the case nor the key ("packing: hole_radius must be >= 0").
                    ([case("servo_compression", "case.toml"), "--check", "--set",
                      "dem.packing.hole=[5.0,10.0,-3.0]"],
                     "--set dem.packing.hole=[5.0,10.0,-3.0]: [dem.packing] hole radius must be >= 0"),
                    ([case("servo_compression", "case.toml"), "--check", "--set", "dem.packing.r_max=100"],
                     "[dem.packing] r_max 100 is too large for the 10 x 20 rectangle"),
                    (["pack", "--width", "25", "--height", "25", "--r-min", "1e-3", "--r-max", "1",
                      "--out", out],
                     "allows up to 1.98944e+08 discs, more than the 1e8")):
                p = run([exe("dem_solver"), *args], timeout=20)
                self.assertEqual(p.returncode, 2, (args, p.stderr))
                self.assertIn(words, p.stderr)
            self.assertFalse(os.path.exists(out))

    def test_pack_refuses_what_it_cannot_take(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "p.h5")
            base = [exe("dem_solver"), "pack", "--width", "10", "--height", "10", "--r-min", "0.3",
                    "--r-max", "1", "--out", out]
            for extra, words in [(["--seed", "-1"], "--seed -1 is not a whole number"),
                                 (["--seed", "1.7"], "--seed 1.7 is not a whole number"),
                                 (["--hole", "5,5,2xyz"], "--hole takes X,Y,R"),
                                 (["--hole", "5,5,inf"], "--hole takes X,Y,R"),
                                 (["--width", "12"], "--width given twice"),
                                 (["--r-max", "inf"], "--r-max given twice"),
                                 (["--size-exponent", "nan"], "--size-exponent nan is not a finite number"),
                                 (["--hole", "5,5,100"], "no disc fits in the rectangle outside the hole"),
                                 (["--check"], "pack takes only its own options"),
                                 (["extra"], "not 'extra'")]:
                p = run(base + extra)
                self.assertEqual(p.returncode, 2, (extra, p.stderr))
                self.assertIn(words, p.stderr, extra)
                self.assertFalse(os.path.exists(out), extra)

    def test_pack_writes_a_packing_that_a_case_reads(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "rock.h5")
            p = run([exe("dem_solver"), "pack", "--width", "10", "--height", "10", "--r-min", "0.2",
                     "--r-max", "1", "--seed", "4", "--out", out])
            self.assertEqual(p.returncode, 0, p.stderr)
            with h5py.File(out, "r") as f:
                n = f["x"].shape[0]
            self.assertGreater(n, 20)
            text = ("[dem]\ndensity = 1.0\nend_time = 1.0\nparticles_file = \"rock.h5\"\n"
                    "[dem.contact]\nkn = 100.0\n[output]\nfolder = \"%s\"\n" % os.path.join(d, "run"))
            p = run([exe("dem_solver"), write(d, "case.toml", text)])
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("dem: %d particles" % n, p.stdout)

    def test_a_particles_file_no_rock_can_hold_is_refused_naming_the_disc(self):
        # Each failed later: as an unstable run (exit 1), a vector too large, or a critical step of
        # inf that --check passed; none named the file or the disc.
        good = {"x": [1.0, 3.0, 5.0], "y": [1.0, 1.0, 1.0], "r": [0.5, 0.5, 0.5]}
        for field, value, words in (("x", float("nan"), "disc 1 (x = nan, y = 1, r = 0.5): the centre is not finite"),
                                    ("y", float("inf"), "the centre is not finite"),
                                    ("r", -0.5, "disc 1 (x = 3, y = 1, r = -0.5): the radius must be positive"),
                                    ("x", 1.7e308, "more than a double can span"),
                                    ("x", 5.0, "disc 2 (x = 5, y = 1, r = 0.5): the same centre as disc 1")):
            with tempfile.TemporaryDirectory() as d:
                with h5py.File(os.path.join(d, "rock.h5"), "w") as f:
                    for k, v in good.items():
                        f[k] = np.array(v)
                    values = np.array(good[field])
                    values[1] = value
                    del f[field]
                    f[field] = values
                    if value == 1.7e308:
                        f["x"][0] = -1.7e308
                text = ("[dem]\ndensity = 1.0\nend_time = 1.0\nparticles_file = \"rock.h5\"\n"
                        "[dem.contact]\nkn = 100.0\n")
                p = run([exe("dem_solver"), write(d, "case.toml", text), "--check"])
                self.assertEqual(p.returncode, 2, (field, value, p.stderr))
                self.assertIn("rock.h5: ", p.stderr)
                self.assertIn(words, p.stderr)

    def test_standalone_run_writes_particles_bonds_and_events(self):
        with tempfile.TemporaryDirectory() as d:
            p = run([exe("dem_solver"), case("triangular_tension", "case.toml"), "--set", "output.folder=" + d])
            self.assertEqual(p.returncode, 0, p.stderr)
            with h5py.File(os.path.join(d, "dem.h5"), "r") as f:
                first = f["particles"][sorted(f["particles"])[0]]
                last = f["particles"][sorted(f["particles"])[-1]]
                self.assertGreater(first["bonds"].shape[0], last["bonds"].shape[0])
                events = f["events"]
                broken = first["bonds"].shape[0] - last["bonds"].shape[0]
                self.assertEqual(events["time"].shape[0], broken)
                self.assertTrue(set(events["mode"][...]) <= {0, 1})
            root = ET.parse(os.path.join(d, "dem.xmf")).getroot()
            self.assertTrue(root.findall(".//Topology[@TopologyType='Polyvertex']"))
            self.assertTrue(root.findall(".//Topology[@TopologyType='Polyline']"))

    def test_a_rock_with_no_bonds_has_no_empty_grid(self):
        # ParaView 5.11's XDMF reader failed on the bonds grid of no elements at every step
        # ("Error in Update() of Topology") and loaded no particles with it.
        with tempfile.TemporaryDirectory() as d:
            p = run([exe("dem_solver"), case("two_discs", "case.toml"), "--set", "output.folder=" + d])
            self.assertEqual(p.returncode, 0, p.stderr)
            root = ET.parse(os.path.join(d, "dem.xmf")).getroot()
            self.assertEqual(len(root.findall(".//Topology[@TopologyType='Polyvertex']")), 5)
            self.assertFalse(root.findall(".//Topology[@TopologyType='Polyline']"))
            for item in root.iter("DataItem"):
                self.assertNotIn("0", item.get("Dimensions").split(), item.text)


class Checks(unittest.TestCase):
    def test_a_check_writes_nothing(self):
        # The run folder defaults to runs/NAME below the working directory; a check, passing or
        # refused, must not create it (the orchestrator did, and the Python DEM wrote its CSV).
        alt_dem = "/usr/bin/python3 " + os.path.join(ROOT, "coupler_protocol", "python", "alt_dem.py")
        for cmd, code in [
                ([exe("orchestrator"), case("borehole_small", "case.toml"), "--check"], 0),
                ([exe("orchestrator"), case("settling_disc", "case.toml"), "--check", "--set",
                  "coupling.dem_command=" + alt_dem], 0),
                ([exe("orchestrator"), case("borehole_small", "case.toml"), "--check", "--set",
                  "lbm.dx=10"], 2),
                ([exe("lbm_solver"), case("poiseuille", "case.toml"), "--check"], 0),
                ([exe("dem_solver"), case("two_discs", "case.toml"), "--check"], 0)]:
            with tempfile.TemporaryDirectory() as d:
                p = run(cmd, cwd=d)
                self.assertEqual(p.returncode, code, (cmd, p.stderr))
                self.assertEqual(os.listdir(d), [], cmd)


    def test_the_orchestrators_check_prints_what_both_solvers_derive(self):
        # Issue 5: both solvers' derived quantities, the sub-cycling, and the breakdown pressure
        # the rock needs against the lattice's weakly compressible limit. borehole_small: sigma_t
        # 1e-3; the limit is 10 % of rho0 c_s^2 in model pressure, 0.02488.
        p = run([exe("orchestrator"), case("borehole_small", "case.toml"), "--check"])
        self.assertEqual(p.returncode, 0, p.stderr)
        for key in ("dem.critical_step", "dem.safety_factor", "dem.particles", "dem.bonds",
                    "lbm.dx", "lbm.tau", "lbm.mach", "lbm.reynolds", "lbm.pressure_limit"):
            self.assertRegex(p.stdout, r"\n  %s +[0-9]" % key.replace(".", r"\."))
        self.assertRegex(p.stdout, r"sub-cycling: window [0-9.e-]+ = 1 LBM steps of [0-9.e-]+ = "
                                   r"1 DEM steps of [0-9.e-]+ \(stable DEM step [0-9.e-]+")
        self.assertIn("breakdown pressure about 0.001 (the bonds' tensile strength) against the "
                      "lattice's weakly compressible limit 0.02488 (10 % density change): "
                      "ratio 0.040", p.stdout)


class PlotRun(unittest.TestCase):
    def plot(self, *args):
        return run(["/usr/bin/python3", os.path.join(ROOT, "tools", "plot_run.py"), *args])

    def test_discs_are_drawn_in_the_lattices_box(self):
        # Framed by the discs alone, settling_disc's one disc filled every panel, so its fall
        # could not be seen.
        import importlib.util
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        spec = importlib.util.spec_from_file_location("plot_run", os.path.join(ROOT, "tools", "plot_run.py"))
        plot_run = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(plot_run)
        fig, ax = plt.subplots()
        plot_run.discs(ax, np.array([[0.5, 3.0]]), np.array([0.1]), (0.0, 1.0, 0.0, 4.0))
        self.assertEqual(ax.get_xlim(), (0.0, 1.0))
        self.assertEqual(ax.get_ylim(), (0.0, 4.0))
        plot_run.discs(ax, np.array([[0.5, 3.95]]), np.array([0.1]), (0.0, 1.0, 0.0, 4.0))
        self.assertAlmostEqual(ax.get_ylim()[1], 4.05)  # a disc past the box is not cut
        plt.close(fig)

    def test_a_run_gets_its_four_pictures_and_a_broken_one_a_clear_error(self):
        with tempfile.TemporaryDirectory() as d:
            good = os.path.join(d, "good")
            p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--set",
                     "output.folder=" + good, "--set", "coupling.end_time=0.05"])
            self.assertEqual(p.returncode, 0, p.stderr)
            # The DEM's series ends at the run's end, as the run's does: it had a row every
            # series_every steps only, and this run, of fewer, left it an empty file.
            with open(os.path.join(good, "dem_series.csv")) as f:
                dem_rows = [line.split(",") for line in f.read().splitlines()]
            with open(os.path.join(good, "series.csv")) as f:
                run_rows = [line.split(",") for line in f.read().splitlines()]
            self.assertEqual(dem_rows[0][:2], ["time", "step"])
            self.assertGreater(len(dem_rows), 1)
            self.assertAlmostEqual(float(dem_rows[-1][0]), float(run_rows[-1][1]), delta=1e-9)
            p = self.plot(good)
            self.assertEqual(p.returncode, 0, p.stderr)
            for name in ("fig3_displacement", "fig4_events", "fig5_pressure", "timeseries"):
                with open(os.path.join(good, name + ".png"), "rb") as f:
                    self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
            # Stopped before its first output: the DEM refuses a particle outside its walls.
            early = os.path.join(d, "early")
            p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--set",
                     "output.folder=" + early, "--set", "dem.particle=[{x=[0.5,30.0],r=0.1}]"])
            self.assertNotEqual(p.returncode, 0)
            p = self.plot(early)
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("dem.h5 has nothing to draw (a run stopped before its first output", p.stderr)
            with open(os.path.join(good, "lbm.h5"), "r+b") as f:
                f.truncate(os.path.getsize(os.path.join(good, "lbm.h5")) // 2)
            p = self.plot(good)
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("lbm.h5 has nothing to draw", p.stderr)
            for args, words in (([good, "--instants", "0"], "--instants: must be at least 1"),
                                ([os.path.join(d, "none")], "is missing: is")):
                p = self.plot(*args)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn(words, p.stderr)


class PlotRunSeries(unittest.TestCase):
    def test_a_series_with_no_row_or_of_another_kind(self):
        plot = os.path.join(ROOT, "tools", "plot_run.py")
        with tempfile.TemporaryDirectory() as d:
            folder = os.path.join(d, "run")
            p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--set",
                     "output.folder=" + folder, "--set", "coupling.end_time=0.05"])
            self.assertEqual(p.returncode, 0, p.stderr)
            series = os.path.join(folder, "series.csv")
            with open(series) as f:
                header = f.readline()
            write(folder, "series.csv", header)  # a run stopped before its first window
            p = run(["/usr/bin/python3", plot, folder])
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("series.csv has no row yet: no timeseries.png", p.stdout)
            self.assertFalse(os.path.exists(os.path.join(folder, "timeseries.png")))
            write(folder, "series.csv", "garbage\n1,2\n")  # it drew an empty picture, exit 0
            p = run(["/usr/bin/python3", plot, folder])
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("series.csv is not a run's series", p.stderr)


class PythonDem(unittest.TestCase):
    def test_a_bad_command_line_or_endpoint_exits_2_with_a_message(self):
        alt_dem = os.path.join(ROOT, "coupler_protocol", "python", "alt_dem.py")
        for args, words in (([], "usage: alt_dem.py --connect ENDPOINT (got nothing)"),
                            (["--connect"], "usage: alt_dem.py --connect ENDPOINT (got --connect)"),
                            (["--connect", "foo://x"],
                             "cannot connect to coupling endpoint 'foo://x'")):
            p = run(["/usr/bin/python3", alt_dem, *args], timeout=30)
            self.assertEqual(p.returncode, 2, (args, p.stderr))
            self.assertIn(words, p.stderr)
            self.assertNotIn("Traceback", p.stderr)


class PythonDemCase(unittest.TestCase):
    def test_bad_dem_values_are_refused_naming_the_key(self):
        # They were Python exceptions (math domain error, KeyError) with exit code 1.
        alt_dem = "/usr/bin/python3 " + os.path.join(ROOT, "coupler_protocol", "python", "alt_dem.py")
        for value, words in (("dem.density=-1", "[dem] density = -1 must be above 0"),
                             ("dem.gravity=[1.0]", "[dem] gravity = [1.0] must be two numbers"),
                             ("dem.particle=[{x=[0.5,2.0]}]", "[[dem.particle]] r is missing"),
                             ("dem.contact.damping_ratio=1.5",
                              "[dem.contact] damping_ratio = 1.5 must be below 1")):
            p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--check", "--set",
                     "coupling.dem_command=" + alt_dem, "--set", value])
            self.assertEqual(p.returncode, 2, (value, p.stderr))
            self.assertIn(words, p.stderr)
            self.assertNotIn("Error:", p.stderr)


class KeysPage(unittest.TestCase):
    """cases/KEYS.md, the reference of every case key, is what the programs' --keys print."""

    def test_the_page_is_what_the_programs_print(self):
        sys.path.insert(0, os.path.join(ROOT, "tools"))
        import case_keys
        self.assertEqual(read(case("KEYS.md")), case_keys.reference(BIN),
                         "cases/KEYS.md is out of date: tools/case_keys.py build/bin > cases/KEYS.md")

    def test_every_key_of_every_case_is_on_the_page_under_its_table(self):
        import tomllib
        page = read(case("KEYS.md"))
        blocks = {}  # heading, e.g. "[lbm.<side>]" or "[[lbm.disc]]", to its rows
        for block in page.split("### `")[1:]:
            heading, rows = block.split("`", 1)
            blocks[heading] = rows
        sides = ("left", "right", "bottom", "top")

        def check(name, table, where):
            for key, value in table.items():
                path = name + "." + key
                if isinstance(value, dict):
                    check(name + ".<side>" if name == "lbm" and key in sides else path, value, where)
                elif isinstance(value, list) and value and isinstance(value[0], dict):
                    self.assertIn("[[" + path + "]]", blocks, where)
                    for item in value:
                        for k in item:
                            self.assertTrue("| `" + k + "` |" in blocks["[[" + path + "]]"],
                                            where + ": " + path + "." + k + " is not on the page")
                else:
                    self.assertIn("[" + name + "]", blocks, where)
                    self.assertTrue("| `" + key + "` |" in blocks["[" + name + "]"],
                                    where + ": " + path + " is not on the page")

        checked = 0
        for folder in sorted(os.listdir(case())):
            path = case(folder, "case.toml")
            if os.path.isfile(path):
                with open(path, "rb") as f:
                    for section, table in tomllib.load(f).items():
                        check(section, table, path)
                checked += 1
        self.assertGreater(checked, 10)


class Endpoints(unittest.TestCase):
    def test_an_endpoint_no_run_can_use_is_refused_at_once(self):
        # ZeroMQ took inproc:// and a port past 65535, and the solver waited 120 s for nobody.
        for endpoint, words in (("inproc://x", "must start with tcp:// or ipc://"),
                                ("tcp://127.0.0.1:99999", "port 99999 is not a number from 0 to 65535"),
                                ("tcp://127.0.0.1:*", "needs a port to connect to, not *"),
                                ("tcp://localhost", "needs tcp://HOST:PORT")):
            for solver in ("dem_solver", "lbm_solver"):
                p = run([exe(solver), "--connect", endpoint], timeout=10)
                self.assertEqual(p.returncode, 2, (solver, endpoint, p.stderr))
                self.assertIn("--connect %s: %s" % (endpoint, words), p.stderr)
        for solver in ("dem_solver", "lbm_solver"):
            p = run([exe(solver), "--connect", "tcp://127.0.0.1:0"], timeout=10)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("needs a port to connect to, not 0", p.stderr)
        p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--check",
                 "--set", "coupling.endpoint=\"tcp://127.0.0.1:70000\""])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("[coupling] endpoint = \"tcp://127.0.0.1:70000\" port 70000 is not", p.stderr)
        # Where the orchestrator binds, 0 and * take any free port.
        for endpoint in ("tcp://127.0.0.1:0", "tcp://127.0.0.1:*"):
            p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--check",
                     "--set", "coupling.endpoint=\"%s\"" % endpoint])
            self.assertEqual(p.returncode, 0, (endpoint, p.stderr))


class CoupledKeys(unittest.TestCase):
    def test_deadlines_beyond_a_count_of_milliseconds_are_refused(self):
        for key in ("step_deadline", "connect_deadline"):
            # Below a millisecond it was counted as none, and every run failed at once.
            for value, words in (("1e300", "is out of range [0.001, 1000000]"),
                                 ("0.0001", "is out of range [0.001, 1000000]"),
                                 ("inf", "must be a finite number")):
                p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--check",
                         "--set", "coupling.%s=%s" % (key, value)])
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn("[coupling] %s = " % key, p.stderr)
                self.assertIn(words, p.stderr)

    def test_the_longest_step_deadline_the_case_takes_a_run_takes(self):
        # Twice it, plus 10 s, went to the solvers as their deadline, past the 1e6 s they take.
        p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--check",
                 "--set", "coupling.step_deadline=1e6"])
        self.assertEqual(p.returncode, 0, p.stderr)

    def test_the_cases_dem_step_bounds_the_step_a_coupled_run_imposes(self):
        # The DEM offered its stable step, 0.0045, and the run took one step of 0.004 a window,
        # 40 times the case's own.
        p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--check",
                 "--set", "dem.time_step=1e-4"])
        self.assertEqual(p.returncode, 0, p.stderr)
        m = re.search(r"= (\d+) DEM steps of ([0-9.e+-]+) ", p.stdout)
        self.assertIsNotNone(m, p.stdout)
        self.assertLessEqual(float(m.group(2)), 1e-4)
        self.assertGreater(float(m.group(2)), 0.97e-4)  # the window cut as finely as it needs

    def test_a_case_whose_path_is_not_utf8_is_refused_before_the_solvers_start(self):
        # CONFIG carries the path as metadata, which is UTF-8 (PROTOCOL.md section 5): it failed
        # to encode, exit code 1, once both solvers had started.
        with tempfile.TemporaryDirectory() as d:
            folder = os.path.join(os.fsencode(d), b"caf\xe9")
            os.mkdir(folder)
            path = os.path.join(folder, b"case.toml")
            with open(path, "wb") as f:
                f.write(read(case("settling_disc", "case.toml")).encode())
            # Given whole, and relative from inside the folder (that passed, the path being
            # checked before it was made absolute).
            for args, cwd in (([path], None), ([b"case.toml", b"--set", b"output.folder=" +
                                                os.path.join(os.fsencode(d), b"out")], folder)):
                p = subprocess.run([os.fsencode(exe("orchestrator"))] + args + [b"--check"],
                                   capture_output=True, timeout=120, cwd=cwd)
                err = p.stderr.decode("utf-8")  # the message is UTF-8 too
                self.assertEqual(p.returncode, 2, err)
                self.assertIn("caf\ufffd/case.toml: the solvers are sent this path", err)
                self.assertNotIn("lbm is ", err)  # refused before the handshake

    def test_an_end_time_past_any_window_count_is_refused_with_its_place(self):
        # It was refused naming no file, line or --set.
        with tempfile.TemporaryDirectory() as d:
            text = read(case("settling_disc", "case.toml"))
            text, n = re.subn(r"(?m)^end_time = .*$", "end_time = 1e300", text, count=1)
            self.assertEqual(n, 1)
            path = write(d, "case.toml", text)
            line = text[:text.index("end_time = 1e300")].count("\n") + 1
            for args, at in (([path], "%s:%d" % (path, line)),
                             ([case("settling_disc", "case.toml"), "--set", "coupling.end_time=1e300"],
                              "--set coupling.end_time=1e300")):
                p = run([exe("orchestrator"), *args, "--check"])
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn(at + ": [coupling] end_time 1e+300 gives", p.stderr)


class StandaloneStops(unittest.TestCase):
    """A standalone run ends on Ctrl-C or SIGTERM with a final output and exit 0 (they were killed
    with exit 130 or 143, the LBM's series cut off in a row); an output interval past the run's end
    writes the first and the last output only (1e300 overflowed the stride to one a step)."""

    def interrupted(self, program, case_path, sets, h5_name, group, series_name, sig):
        with tempfile.TemporaryDirectory() as d:
            proc = subprocess.Popen([exe(program), case_path, "--set", "output.folder=" + d] + sets,
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            h5 = os.path.join(d, h5_name)
            deadline = time.monotonic() + 30
            while not os.path.exists(h5) and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(1.0)
            proc.send_signal(sig)
            out, err = proc.communicate(timeout=60)
            self.assertEqual(proc.returncode, 0, err)
            self.assertIn("interrupted at step", out)
            with h5py.File(h5, "r") as f:
                frames = sorted(f[group])
                last = f[group][frames[-1]].attrs["time"]
            self.assertGreaterEqual(len(frames), 2)  # the first output and the final one
            self.assertGreater(last, 0.0)
            with open(os.path.join(d, series_name)) as f:
                rows = [line.rstrip("\n").split(",") for line in f]
            self.assertGreater(len(rows), 1)
            self.assertTrue(all(len(r) == len(rows[0]) for r in rows), rows[-1])
            self.assertAlmostEqual(float(rows[-1][0]), last, delta=1e-6 * max(1.0, last))

    def test_an_interrupted_lbm_run_ends_with_a_final_output(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            self.interrupted("lbm_solver", case("taylor_green", "case.toml"),
                             ["--set", "lbm.nx=256", "--set", "lbm.ny=256", "--set", "lbm.dx=0.00390625",
                              "--set", "lbm.series_every=10", "--set", "lbm.end_time=1000",
                              "--set", "output.interval=100"], "lbm.h5", "fields", "lbm_series.csv", sig)

    def test_an_interrupted_dem_run_ends_with_a_final_output(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            self.interrupted("dem_solver", case("triangular_tension", "case.toml"),
                             ["--set", "dem.end_time=100000", "--set", "output.interval=50000"],
                             "dem.h5", "particles", "dem_series.csv", sig)

    def test_a_reader_that_goes_away_ends_a_standalone_run_with_exit_0(self):
        # `lbm_solver ... | head -3`: the run wrote its final output, then its last line, flushed
        # at exit once SIGPIPE had its default back, killed it (exit 141).
        for program, case_path, sets, h5_name, group in (
                ("lbm_solver", case("taylor_green", "case.toml"),
                 ["--set", "lbm.nx=256", "--set", "lbm.ny=256", "--set", "lbm.dx=0.00390625",
                  "--set", "lbm.end_time=1000", "--set", "output.interval=100"], "lbm.h5", "fields"),
                ("dem_solver", case("triangular_tension", "case.toml"),
                 ["--set", "dem.end_time=100000", "--set", "output.interval=50000"], "dem.h5",
                 "particles")):
            with self.subTest(program), tempfile.TemporaryDirectory() as d:
                proc = subprocess.Popen([exe(program), case_path, "--set", "output.folder=" + d] + sets,
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                for _ in range(3):
                    proc.stdout.readline()
                proc.stdout.close()
                err = proc.stderr.read()
                self.assertEqual(proc.wait(timeout=60), 0, err)
                with h5py.File(os.path.join(d, h5_name), "r") as f:
                    self.assertGreaterEqual(len(f[group]), 2)  # the first output and the final one

    def test_a_second_interrupt_stops_a_long_step_at_once(self):
        # The first waits for the steps at hand (here far too many); the second must not.
        with tempfile.TemporaryDirectory() as d:
            proc = subprocess.Popen([exe("lbm_solver"), case("taylor_green", "case.toml"),
                                     "--set", "output.folder=" + d, "--set", "lbm.nx=256",
                                     "--set", "lbm.ny=256", "--set", "lbm.dx=0.00390625",
                                     "--set", "lbm.series_every=100000000", "--set", "lbm.end_time=1e5",
                                     "--set", "output.interval=1e4"],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            h5 = os.path.join(d, "lbm.h5")
            deadline = time.monotonic() + 30
            while not os.path.exists(h5) and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(1.0)
            proc.send_signal(signal.SIGINT)
            time.sleep(0.5)
            self.assertIsNone(proc.poll())  # still on its steps
            proc.send_signal(signal.SIGINT)
            proc.communicate(timeout=10)
            self.assertEqual(proc.returncode, -signal.SIGINT)
            with h5py.File(h5, "r") as f:
                self.assertEqual(len(f["fields"]), 1)  # the first output, whole

    def test_a_killed_run_leaves_whole_rows_in_its_series(self):
        # The rows went through a stdio buffer, written out whenever it filled: a run that died
        # between two outputs left its series cut in a row.
        with tempfile.TemporaryDirectory() as d:
            proc = subprocess.Popen([exe("lbm_solver"), case("schaefer_turek_2d1", "case.toml"),
                                     "--set", "output.folder=" + d, "--set", "lbm.series_every=1",
                                     "--set", "output.interval=100", "--set", "lbm.end_time=100"],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            series = os.path.join(d, "lbm_series.csv")
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline and (
                    not os.path.exists(series) or os.path.getsize(series) < 20000):
                time.sleep(0.05)
            proc.kill()
            proc.wait(timeout=10)
            with open(series) as f:
                text = f.read()
            self.assertGreater(len(text), 20000)
            self.assertTrue(text.endswith("\n"), text[-200:])
            rows = [line.split(",") for line in text.splitlines()]
            self.assertTrue(all(len(r) == len(rows[0]) for r in rows), rows[-1])

    def test_an_interval_past_the_end_writes_the_first_and_last_outputs(self):
        for program, path, sets, h5_name, group in (
                ("lbm_solver", case("poiseuille", "case.toml"), ["--set", "lbm.end_time=0.1"], "lbm.h5",
                 "fields"),
                ("dem_solver", case("two_discs", "case.toml"), [], "dem.h5", "particles")):
            with tempfile.TemporaryDirectory() as d:
                p = run([exe(program), path, "--set", "output.folder=" + d,
                         "--set", "output.interval=1e300"] + sets)
                self.assertEqual(p.returncode, 0, p.stderr)
                with h5py.File(os.path.join(d, h5_name), "r") as f:
                    self.assertEqual(len(f[group]), 2, program)


class CoupledFaults(unittest.TestCase):
    """A real solver dies or hangs mid-run; the survivor's files stay valid."""

    def start(self, d, *extra):
        cmd = [exe("orchestrator"), case("settling_disc", "case.toml"), "--set", "output.folder=" + d,
               "--set", "coupling.end_time=400.0", "--set", "output.interval=0.2"] + list(extra)
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def pid_of(self, proc, name, d):
        """The pid of this orchestrator's own `name` child (other tests may run the same one)."""
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            out = subprocess.run(["pgrep", "-P", str(proc.pid), "-f", name], capture_output=True,
                                 text=True).stdout.split()
            if out and os.path.exists(os.path.join(d, "lbm.h5")):
                return int(out[0])
            time.sleep(0.1)
        self.fail("%s did not start" % name)

    def test_a_reader_that_goes_away_ends_the_run_as_an_interrupt_does(self):
        # `orchestrator ... | head -3`: SIGPIPE killed it (exit 141), with no run.json.
        with tempfile.TemporaryDirectory() as d:
            proc = self.start(d, "--set", "coupling.progress_interval=0.2")
            for _ in range(3):
                proc.stdout.readline()
            proc.stdout.close()
            err = proc.stderr.read()
            self.assertEqual(proc.wait(timeout=60), 0, err)
            with open(os.path.join(d, "run.json")) as f:
                self.assertIn('"status": "interrupted"', f.read())

    def test_an_interrupt_while_waiting_for_the_solvers_ends_the_wait_at_once(self):
        # It was seen only after the window loop began, so a solver that never said HELLO held
        # Ctrl-C off for the whole connect deadline.
        with tempfile.TemporaryDirectory() as d:
            hang = write(d, "hang.sh", "#!/bin/sh\nexec sleep 100\n")
            os.chmod(hang, 0o755)
            proc = self.start(d, "--set", "coupling.dem_command=" + hang,
                              "--set", "coupling.connect_deadline=60")
            time.sleep(1.5)
            proc.send_signal(signal.SIGINT)
            t0 = time.monotonic()
            out, err = proc.communicate(timeout=30)
            self.assertLess(time.monotonic() - t0, 5.0)
            self.assertEqual(proc.returncode, 1, err)
            self.assertIn("interrupted (Ctrl-C, SIGTERM or a closed output pipe) during set-up", err)

    def test_killed_dem_ends_the_run_within_2_s_and_lbm_output_stays_valid(self):
        with tempfile.TemporaryDirectory() as d:
            proc = self.start(d)
            pid = self.pid_of(proc, "dem_solver", d)
            time.sleep(1.5)
            os.kill(pid, signal.SIGKILL)
            t0 = time.monotonic()
            out, err = proc.communicate(timeout=30)
            self.assertLess(time.monotonic() - t0, 2.0)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("solver 'dem'", err)
            self.assertIn("killed by signal 9", err)
            with h5py.File(os.path.join(d, "lbm.h5"), "r") as f:
                groups = sorted(f["fields"])
                self.assertGreater(len(groups), 1)
                for g in groups:
                    self.assertEqual(f["fields"][g]["p"].shape, (200, 50))
            # run.xmf lists the outputs both solvers finished: all of the LBM's but the one in
            # flight when the DEM died, if any, and every field it points to exists.
            root = ET.parse(os.path.join(d, "run.xmf")).getroot()
            listed = len(root.findall("./Domain/Grid/Grid"))
            self.assertIn(listed, (len(groups) - 1, len(groups)))
            for item in root.iter("DataItem"):
                path = (item.text or "").strip()
                if path.startswith("lbm.h5:"):
                    self.assertIn(path.split(":", 1)[1].split("/")[2], groups, path)

    def test_stopped_lbm_is_caught_by_the_step_deadline(self):
        with tempfile.TemporaryDirectory() as d:
            proc = self.start(d, "--set", "coupling.step_deadline=1.0")
            pid = self.pid_of(proc, "lbm_solver", d)
            time.sleep(1.0)
            os.kill(pid, signal.SIGSTOP)
            out, err = proc.communicate(timeout=30)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("solver 'lbm' sent nothing within 1000 ms", err)
            with h5py.File(os.path.join(d, "dem.h5"), "r") as f:
                self.assertGreater(len(f["particles"]), 1)

    def test_solver_error_reaches_the_user(self):
        with tempfile.TemporaryDirectory() as d:
            # A Mach limit the settling disc's wake must exceed: the LBM stops and says where.
            p = run([exe("orchestrator"), case("settling_disc", "case.toml"), "--set", "output.folder=" + d,
                     "--set", "lbm.max_mach=0.02"])
            self.assertEqual(p.returncode, 1)
            self.assertRegex(p.stderr, r"solver 'lbm' reported an error in window \d+: .*Mach")


if __name__ == "__main__":
    BIN, ROOT = sys.argv.pop(1), sys.argv.pop(1)
    unittest.main()
