"""The orchestrator against scripted participants: exact sub-cycling counts, both schemes, and
every fault ending the run with the right exit code and a message naming the solver and window.

    test_orchestrator.py ORCHESTRATOR_EXECUTABLE
"""
import fcntl
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTED = "/usr/bin/python3 " + os.path.join(HERE, "scripted_solver.py")
ORCHESTRATOR = None


def write_case(folder, dem="", lbm="", coupling="", step_deadline=20.0):
    path = os.path.join(folder, "case.toml")
    with open(path, "w") as f:
        f.write('[coupling]\nend_time = 0.1\nlbm_steps_per_window = 2\nstep_deadline = %r\n'
                % step_deadline +
                'dem_command = "%s --role dem --dt 3e-4 --counts %s/dem.json %s"\n'
                'lbm_command = "%s --role lbm --dt 1e-3 --counts %s/lbm.json %s"\n%s\n'
                '[output]\nfolder = "%s/run"\n' % (SCRIPTED, folder, dem, SCRIPTED, folder, lbm,
                                                   coupling, folder))
    return path


def load(*parts):
    with open(os.path.join(*parts)) as f:
        return json.load(f)


BINDING = ("OMP_PLACES", "OMP_PROC_BIND", "GOMP_CPU_AFFINITY", "KMP_AFFINITY", "OMP_WAIT_POLICY")


def run(case, *extra, timeout=60, env=None):
    """The orchestrator on `case`; `env`: variables set for it, the OpenMP bindings unset."""
    environment = {k: v for k, v in os.environ.items() if k not in BINDING}
    environment.update(env or {})
    t0 = time.monotonic()
    p = subprocess.run([ORCHESTRATOR, case] + list(extra), capture_output=True, text=True,
                       timeout=timeout, env=environment)
    return p, time.monotonic() - t0


class Counts(unittest.TestCase):
    def check_counts(self, scheme):
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, coupling='scheme = "%s"' % scheme))
            self.assertEqual(p.returncode, 0, p.stderr)
            dem = load(d, "dem.json")
            lbm = load(d, "lbm.json")
            # window 2e-3 = 2 LBM steps of 1e-3 = ceil(2e-3 / 3e-4) = 7 DEM steps; 50 windows.
            self.assertEqual((dem["windows"], dem["steps"]), (50, 50 * 7))
            self.assertEqual((lbm["windows"], lbm["steps"]), (50, 50 * 2))
            self.assertLessEqual(dem["dt"], 3e-4)
            self.assertEqual(dem["dt"] * 7, 2e-3)
            summary = load(d, "run", "run.json")
            self.assertEqual(summary["status"], "done")
            self.assertEqual((summary["dem_steps"], summary["lbm_steps"]), (350, 100))
            self.assertEqual(summary["subcycling"]["dem_steps_per_window"], 7)
            self.assertTrue(os.path.exists(os.path.join(d, "run", "run.xmf")))

    def test_serial(self):
        self.check_counts("serial")

    def test_parallel(self):
        self.check_counts("parallel")


class StaleSockets(unittest.TestCase):
    def test_sockets_of_runs_killed_before_they_could_remove_them_go(self):
        import socket
        with open("/proc/sys/kernel/pid_max") as f:
            dead = int(f.read()) + 1  # no process can have it
        # A PID that no process has, with nobody listening; a live PID; a PID not seen here (as
        # from a run in another PID namespace sharing /tmp) with a listener.
        paths = {kind: "/tmp/hydrofrac-%d.sock" % pid
                 for kind, pid in (("dead", dead), ("live", os.getpid()), ("listened", dead + 2))}
        not_a_socket = "/tmp/hydrofrac-%d.sock" % (dead + 1)
        held = []
        try:
            for kind, path in paths.items():
                s = socket.socket(socket.AF_UNIX)
                s.bind(path)
                if kind == "listened":
                    s.listen()
                held.append(s)
            open(not_a_socket, "w").close()
            with tempfile.TemporaryDirectory() as d:
                p, _ = run(write_case(d))
                self.assertEqual(p.returncode, 0, p.stderr)
            self.assertFalse(os.path.exists(paths["dead"]))
            self.assertTrue(os.path.exists(paths["live"]))
            self.assertTrue(os.path.exists(paths["listened"]))
            self.assertTrue(os.path.exists(not_a_socket))
        finally:
            for s in held:
                s.close()
            for path in list(paths.values()) + [not_a_socket]:
                if os.path.exists(path):
                    os.remove(path)


class Blame(unittest.TestCase):
    def test_a_bad_message_is_the_senders_fault_and_the_other_is_told_to_finish(self):
        # The DEM's garbage, sent unasked after an output and heard while the orchestrator waited
        # for the LBM, was blamed on the LBM, which was then killed with no FINISH.
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, dem="--fail-at 5 --mode garbage", lbm="--sleep 0.2"))
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("message from solver 'dem'", p.stderr)
            self.assertEqual(load(d, "lbm.json")["reason"], "abort")

    def test_a_dem_state_no_particle_has_is_the_dems_fault(self):
        # Forwarded unchecked, the LBM refused it as its own STATIC's or STEP's, and was blamed.
        for window, words in ((-1, "solver 'dem' sent a bad STATIC: STATIC: x of item 0 is nan"),
                              (3, "solver 'dem' sent a bad RESULT: RESULT: x of item 0 is nan")):
            with self.subTest(window=window), tempfile.TemporaryDirectory() as d:
                p, _ = run(write_case(d, dem="--nan-at %d" % window))
                self.assertEqual(p.returncode, 1, p.stderr)
                self.assertIn(words, p.stderr)
                self.assertEqual(load(d, "lbm.json")["reason"], "abort")


class Timings(unittest.TestCase):
    def test_the_output_row_is_part_of_the_window_loop(self):
        # The first output ran before the loop's clock started but counted in the output row, so
        # a short run showed output at over 100 % of the loop.
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, dem="--output-sleep 0.3"))
            self.assertEqual(p.returncode, 0, p.stderr)
            t = load(d, "run", "run.json")["timings_s"]
            self.assertGreater(t["output"], 0.3)
            self.assertLessEqual(t["output"], t["window_loop"])


class Schemes(unittest.TestCase):
    def test_parallel_finishes_faster_than_serial_for_a_balanced_case(self):
        walls = {}
        for scheme in ("serial", "parallel"):
            with tempfile.TemporaryDirectory() as d:
                # 50 windows, each solver busy 40 ms per window on its own core.
                p, _ = run(write_case(d, dem="--burn 0.04", lbm="--burn 0.04",
                                      coupling='scheme = "%s"' % scheme))
                self.assertEqual(p.returncode, 0, p.stderr)
                walls[scheme] = load(d, "run", "run.json")["timings_s"]["window_loop"]
        print("window loop: serial %.2f s, parallel %.2f s" % (walls["serial"], walls["parallel"]))
        self.assertLess(walls["parallel"], walls["serial"] / 1.3)


@unittest.skipIf(len(os.sched_getaffinity(0)) < 2, "pinning needs two cores")
class Placement(unittest.TestCase):
    """[coupling] pin: the orchestrator, the DEM and the LBM's first thread on one core."""

    cores = sorted(os.sched_getaffinity(0))

    def placed(self, coupling="", env=None, held=()):
        """A run whose core locks are its own (TMPDIR), those of `held` taken by another run."""
        with tempfile.TemporaryDirectory() as d:
            locks = [open(os.path.join(d, "hydrofrac-core-%d.lock" % c), "w") for c in held]
            for f in locks:
                fcntl.flock(f, fcntl.LOCK_EX)
            p, _ = run(write_case(d, coupling=coupling), env=dict(env or {}, TMPDIR=d))
            for f in locks:
                f.close()
            self.assertEqual(p.returncode, 0, p.stderr)
            return p.stdout, load(d, "dem.json"), load(d, "lbm.json")

    def test_serial_shares_one_core_and_gives_the_lbm_every_core(self):
        out, dem, lbm = self.placed()
        self.assertEqual(len(dem["cpus"]), 1)
        shared = dem["cpus"][0]  # the least busy core when the run started
        self.assertEqual(lbm["cpus"], self.cores)
        places = lbm["omp_places"].split(",")
        self.assertEqual(places[0], "{%d}" % shared)  # the LBM's first thread there too
        self.assertEqual(sorted(places), sorted("{%d}" % c for c in self.cores))
        self.assertEqual(lbm["omp_proc_bind"], "close")
        self.assertIsNone(dem["omp_places"])
        self.assertIn("the LBM's first thread on core %d" % shared, out)
        # Every thread of the orchestrator, its ZeroMQ I/O thread among them, on that core too.
        self.assertEqual(dem["orchestrator_threads_cpus"], [str(shared)])
        # Pinned, the LBM's workers wait passively as well: they cannot move off a busy core.
        self.assertEqual((dem["omp_wait_policy"], lbm["omp_wait_policy"]), ("passive", "passive"))

    def test_the_claim_on_the_core_lasts_the_whole_run(self):
        with tempfile.TemporaryDirectory() as d:
            first_dir, second_dir = os.path.join(d, "first"), os.path.join(d, "second")
            os.mkdir(first_dir)
            os.mkdir(second_dir)
            env = {k: v for k, v in os.environ.items() if k not in BINDING}
            env["TMPDIR"] = d
            # About 2.5 s of windows; the second run starts when the first is well into them.
            first = subprocess.Popen([ORCHESTRATOR, write_case(first_dir, dem="--sleep 0.05")],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     env=env)
            try:
                time.sleep(1.5)
                self.assertIsNone(first.poll())
                second, _ = run(write_case(second_dir), env={"TMPDIR": d})
                out, err = first.communicate(timeout=60)
            finally:
                first.kill()  # nothing left running when the test fails
                first.wait()
            self.assertEqual(first.returncode, 0, err)
            self.assertEqual(second.returncode, 0, second.stderr)
            self.assertIn("the LBM's first thread on core", out)
            self.assertIn("processes not pinned (another run has pinned its own to these cores)",
                          second.stdout)
            self.assertIn("another run has pinned",
                          load(second_dir, "run", "run.json")["placement"])

    def check_left_to_the_system(self, out, dem, lbm, why):
        self.assertEqual(dem["cpus"], self.cores)
        self.assertEqual(lbm["cpus"], self.cores)
        self.assertIn("processes not pinned (%s)" % why, out)
        self.assertEqual((dem["omp_wait_policy"], lbm["omp_wait_policy"]), ("passive", "passive"))

    def test_a_wait_policy_of_the_users_own_is_left_to_rule(self):
        _, dem, lbm = self.placed(env={"OMP_WAIT_POLICY": "active"})
        self.assertEqual((dem["omp_wait_policy"], lbm["omp_wait_policy"]), ("active", "active"))
        self.assertEqual(len(dem["cpus"]), 1)  # and still pinned

    def test_pin_false_leaves_the_processes_alone(self):
        out, dem, lbm = self.placed(coupling="pin = false")
        self.check_left_to_the_system(out, dem, lbm, "[coupling] pin = false")
        self.assertIsNone(lbm["omp_places"])

    def test_the_parallel_scheme_is_not_pinned(self):
        out, dem, lbm = self.placed(coupling='scheme = "parallel"')
        self.check_left_to_the_system(out, dem, lbm,
                                      "the parallel scheme computes both solvers at once")
        self.assertIsNone(lbm["omp_proc_bind"])

    def test_cores_another_run_has_pinned_are_left_to_the_system(self):
        out, dem, lbm = self.placed(held=self.cores[-1:])
        self.check_left_to_the_system(out, dem, lbm,
                                      "another run has pinned its own to these cores")
        self.assertIsNone(lbm["omp_places"])

    def test_a_binding_of_the_users_own_is_left_to_rule(self):
        out, dem, lbm = self.placed(env={"OMP_PLACES": "{%d}" % self.cores[-1]})
        self.check_left_to_the_system(out, dem, lbm, "OMP_PLACES is set")
        self.assertEqual(lbm["omp_places"], "{%d}" % self.cores[-1])
        self.assertIsNone(lbm["omp_proc_bind"])


class Faults(unittest.TestCase):
    def test_killed_solver_is_named_within_two_seconds(self):
        with tempfile.TemporaryDirectory() as d:
            p, wall = run(write_case(d, dem="--fail-at 5 --mode crash"))
            self.assertEqual(p.returncode, 1)
            self.assertIn("solver 'dem'", p.stderr)
            self.assertIn("killed by signal 9", p.stderr)
            self.assertIn("window 5", p.stderr)
            self.assertLess(wall, 2.0 + 1.5)  # start-up of two Python solvers included
            lbm = load(d, "lbm.json")
            self.assertEqual(lbm["reason"], "abort")  # the survivor was told to finish

    def test_hung_solver_is_caught_by_the_step_deadline(self):
        with tempfile.TemporaryDirectory() as d:
            p, wall = run(write_case(d, lbm="--fail-at 3 --mode hang",
                                     step_deadline=1.0))
            self.assertEqual(p.returncode, 1)
            self.assertIn("solver 'lbm' sent nothing within 1000 ms in window 3", p.stderr)
            self.assertLess(wall, 10)

    def test_stopped_solver_is_caught_by_the_step_deadline(self):
        with tempfile.TemporaryDirectory() as d:
            case = write_case(d, dem="--sleep 0.05", step_deadline=1.0)
            proc = subprocess.Popen([ORCHESTRATOR, case], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
            time.sleep(1.5)
            pids = subprocess.run(["pgrep", "-P", str(proc.pid), "-f", "role dem"],
                                  capture_output=True, text=True).stdout.split()
            self.assertTrue(pids)
            for pid in pids:
                os.kill(int(pid), signal.SIGSTOP)
            out, err = proc.communicate(timeout=20)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("solver 'dem' sent nothing within 1000 ms", err)

    def test_reported_error_reaches_the_user(self):
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, dem="--fail-at 3 --mode error"))
            self.assertEqual(p.returncode, 1)
            self.assertIn("solver 'dem' reported an error in window 3", p.stderr)
            self.assertIn("scripted failure in window 3", p.stderr)

    def test_a_wrong_step_count_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, dem="--steps-off 1"))
            self.assertEqual(p.returncode, 1)
            self.assertIn("solver 'dem' reports 8 steps after window 0; the sub-cycling gives 7", p.stderr)

    def test_a_result_for_another_window_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, lbm="--window-off 7", coupling='scheme = "parallel"'))
            self.assertEqual(p.returncode, 1)
            self.assertIn("solver 'lbm' answered with the RESULT of window 7 in window 0", p.stderr)

    def test_an_error_costs_no_wait_on_the_failed_solver(self):
        with tempfile.TemporaryDirectory() as d:
            p, wall = run(write_case(d, dem="--fail-at 3 --mode error"))
            self.assertEqual(p.returncode, 1)
            self.assertLess(wall, 4.0)

    def test_a_solver_that_never_says_hello_ends_the_run_at_the_connect_deadline(self):
        # The other solver, which did say HELLO, is told to finish; the silent one cannot be
        # told, so it is not waited for but killed.
        with tempfile.TemporaryDirectory() as d:
            p, wall = run(write_case(d, lbm="--silent", coupling="connect_deadline = 2"))
            self.assertEqual(p.returncode, 1)
            self.assertIn("no HELLO from solver 'lbm' within [coupling] connect_deadline = 2 s",
                          p.stderr)
            # Start-up of two Python solvers included; the old wait took at least 5 s.
            self.assertLess(wall, 2.0 + 2.5)
            left = subprocess.run(["pgrep", "-f", "counts %s/" % d], capture_output=True,
                                  text=True).stdout.split()
            self.assertEqual(left, [])

    def test_version_mismatch_exits_2_before_any_step(self):
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, lbm="--major 2"))
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("protocol version 2.0 is not compatible", p.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "dem.json")))

    def test_a_config_reply_no_run_can_take_is_refused_naming_the_solver(self):
        # A NaN step went on to a usage error naming neither solver nor key, a word to "stod".
        for role, meta, words in (("lbm", "dt=nan", "solver 'lbm' sent a CONFIG reply whose dt = nan"),
                                  ("dem", "dt_stable=-1", "solver 'dem' sent a CONFIG reply whose dt_stable = -1"),
                                  ("dem", "dt_stable=abc", "solver 'dem' sent a bad CONFIG reply"),
                                  ("lbm", "derived.dx=abc", "solver 'lbm' sent derived.dx = 'abc'")):
            with tempfile.TemporaryDirectory() as d:
                p, _ = run(write_case(d, **{role: "--config-meta " + meta}))
                self.assertEqual(p.returncode, 1, p.stderr)
                self.assertIn(words, p.stderr)

    def test_a_grid_that_is_not_xml_is_refused_and_run_xmf_stays_whole(self):
        # It went into run.xmf as it came, which no reader could then open, and the run exited 0.
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, lbm="--broken-xdmf"))
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("solver 'lbm' sent an OUTPUT reply whose xdmf grid is broken: "
                          "</Grid> closes <oops>", p.stderr)
            path = os.path.join(d, "run", "run.xmf")
            if os.path.exists(path):
                ET.parse(path)

    def test_version_mismatch_after_steps_have_run_exits_1(self):
        # PROTOCOL.md section 9: 2 before any step, else a run-time failure (it was 2 throughout).
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d, dem="--fail-at 2 --mode major"))
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("protocol version 2.0 is not compatible", p.stderr)

    def test_interrupt_writes_a_final_output_and_exits_cleanly(self):
        # Ctrl-C, and SIGTERM as a batch system sends it before it kills a job.
        for sig in (signal.SIGINT, signal.SIGTERM):
            with tempfile.TemporaryDirectory() as d:
                case = write_case(d, dem="--sleep 0.05")
                proc = subprocess.Popen([ORCHESTRATOR, case], stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True)
                time.sleep(2.0)
                proc.send_signal(sig)
                out, err = proc.communicate(timeout=20)
                self.assertEqual(proc.returncode, 0, (sig, err))
                summary = load(d, "run", "run.json")
                # The windows done, as run.json counts them (it printed the 0-based index).
                self.assertIn("interrupted after %d of " % summary["windows_done"], out)
                self.assertEqual(summary["status"], "interrupted")
                self.assertLess(summary["windows_done"], 50)
                self.assertEqual(load(d, "dem.json")["reason"], "interrupted")


class Attach(unittest.TestCase):
    def test_solvers_started_elsewhere_join_on_a_tcp_endpoint(self):
        import socket
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        with tempfile.TemporaryDirectory() as d:
            endpoint = "tcp://127.0.0.1:%d" % port
            case = write_case(d, coupling='endpoint = "%s"' % endpoint)
            orch = subprocess.Popen([ORCHESTRATOR, case, "--attach"], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
            solvers = [subprocess.Popen(SCRIPTED.split() + ["--role", role, "--dt", dt, "--counts",
                                                            os.path.join(d, role + ".json"),
                                                            "--connect", endpoint])
                       for role, dt in (("dem", "3e-4"), ("lbm", "1e-3"))]
            out, err = orch.communicate(timeout=60)
            for s in solvers:
                s.wait(timeout=10)
            self.assertEqual(orch.returncode, 0, err)
            self.assertIn("waiting for solvers", out)
            self.assertEqual(load(d, "dem.json")["steps"], 350)


class Usage(unittest.TestCase):
    def test_check_prints_subcycling_and_exits(self):
        with tempfile.TemporaryDirectory() as d:
            p, _ = run(write_case(d), "--check")
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("= 7 DEM steps", p.stdout)
            self.assertFalse(os.path.exists(os.path.join(d, "dem.json")))

    def test_bad_case_names_key_and_line(self):
        with tempfile.TemporaryDirectory() as d:
            case = write_case(d, coupling='scheme = "sideways"')
            p, _ = run(case)
            self.assertEqual(p.returncode, 2)
            self.assertIn("case.toml:7: [coupling] scheme", p.stderr)


if __name__ == "__main__":
    ORCHESTRATOR = sys.argv.pop(1)
    unittest.main()
