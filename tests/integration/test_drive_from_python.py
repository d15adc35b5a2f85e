"""dem_solver and lbm_solver as protocol participants driven by a bare Python orchestrator side
(coupler_protocol/python): HELLO, CONFIG, STATIC, STEP/RESULT, OUTPUT, CHECKPOINT refused, FINISH.

    test_drive_from_python.py BIN_DIR REPO_ROOT
"""
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import zmq

BIN = ROOT = None
WAIT = 20000


class Router:
    def __init__(self, endpoint):
        self.ctx = zmq.Context()
        self.sock = self.ctx.socket(zmq.ROUTER)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.bind(endpoint)

    def send(self, role, msg):
        self.sock.send_multipart([role.encode()] + hfcp.encode(msg))

    def receive(self):
        if not self.sock.poll(WAIT):
            raise AssertionError("no message within %d ms" % WAIT)
        frames = self.sock.recv_multipart()
        return frames[0].decode(), hfcp.decode(frames[1:], "solver")

    def close(self):
        self.sock.close()
        self.ctx.term()


def handshake(r, role, case_path, run_dir, overrides=""):
    got, hello = r.receive()
    assert got == role and hello.type == hfcp.HELLO and hello.text("role") == role
    r.send(role, hfcp.Message(hfcp.HELLO, reply=True, meta={"name": "test", "version": "1"}))
    with open(case_path) as f:
        text = f.read()
    meta = {"stage": "case", "case": text, "case_name": case_path, "run_dir": run_dir}
    if overrides:
        meta["overrides"] = overrides
    r.send(role, hfcp.Message(hfcp.CONFIG, meta=meta))
    _, reply = r.receive()
    assert reply.type == hfcp.CONFIG and reply.reply, reply.label
    return reply


class DriveSolvers(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.endpoint = "ipc://" + os.path.join(self.tmp.name, "sock")
        self.router = Router(self.endpoint)
        self.procs = []

    def tearDown(self):
        for proc in self.procs:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            proc.stderr.close()
        self.router.close()
        self.tmp.cleanup()

    def start(self, name):
        proc = subprocess.Popen([os.path.join(BIN, name), "--connect", self.endpoint],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self.procs.append(proc)
        return proc

    def finish(self, proc, role):
        r = self.router
        r.send(role, hfcp.Message(hfcp.CHECKPOINT, meta={"path": "x"}))
        _, refused = r.receive()
        self.assertEqual(refused.type, hfcp.ERROR)
        self.assertTrue(refused.text("reason").startswith("not supported"))
        r.send(role, hfcp.Message(hfcp.FINISH, meta={"reason": "done"}))
        _, done = r.receive()
        self.assertEqual((done.type, done.reply), (hfcp.FINISH, True))
        self.assertEqual(proc.wait(timeout=10), 0, proc.stderr.read())

    def configured_dem(self):
        """A dem_solver through HELLO and both CONFIGs on two_discs (windows of 10 steps of half
        its stable step); returns the process, that stable step and its STATIC message."""
        proc = self.start("dem_solver")
        r = self.router
        reply = handshake(r, "dem", os.path.join(ROOT, "cases", "two_discs", "case.toml"), self.tmp.name)
        dt = float(reply.text("dt_stable"))
        r.send("dem", hfcp.Message(hfcp.CONFIG, meta={"stage": "steps", "dt": repr(dt / 2),
                                                      "steps_per_window": "10", "windows": "3", "t0": "0"}))
        self.assertTrue(r.receive()[1].reply)
        _, static = r.receive()
        return proc, dt, static

    def test_dem_solver_takes_forces_and_returns_kinematics(self):
        proc, dt, static = self.configured_dem()
        r = self.router
        self.assertEqual((static.type, static.item_count), (hfcp.STATIC, 2))
        x0 = static.array("x", np.float64, 2).copy()
        # A fluid force pushing both discs along +y.
        force = np.array([[0.0, 1.0], [0.0, 1.0]])
        r.send("dem", hfcp.Message(hfcp.STEP, window=0, meta={"t": "0"}, arrays={
            "index": np.arange(2, dtype=np.uint32), "force": force, "torque": np.zeros(2)}))
        _, res = r.receive()
        self.assertEqual((res.type, res.window), (hfcp.RESULT, 0))
        self.assertEqual(int(res.text("steps")), 10)
        x1 = res.array("x", np.float64, 2)
        self.assertTrue(np.all(x1[:, 1] > x0[:, 1]))           # pushed up
        self.assertGreater(x1[0, 0], x0[0, 0])                   # still moving at +1 along x
        r.send("dem", hfcp.Message(hfcp.OUTPUT, window=1, meta={"t": repr(10 * dt / 2), "output_index": "0"}))
        _, out = r.receive()
        self.assertIn("Polyvertex", out.text("xdmf"))
        self.assertTrue(os.path.exists(os.path.join(self.tmp.name, "dem.h5")))
        self.finish(proc, "dem")

    def test_lbm_solver_takes_kinematics_and_returns_forces(self):
        proc = self.start("lbm_solver")
        r = self.router
        case = os.path.join(ROOT, "cases", "settling_disc", "case.toml")
        reply = handshake(r, "lbm", case, self.tmp.name)
        dt = float(reply.text("dt"))
        self.assertIn("derived.tau", reply.meta)
        r.send("lbm", hfcp.Message(hfcp.CONFIG, meta={"stage": "steps", "dt": repr(dt),
                                                      "steps_per_window": "5", "windows": "4", "t0": "0"}))
        self.assertTrue(r.receive()[1].reply)
        # One disc moving down through fluid at rest: the fluid pushes back up.
        r.send("lbm", hfcp.Message(hfcp.STATIC, meta={"reason": "initial"}, arrays={
            "id": np.zeros(1, dtype=np.uint64), "radius": np.array([0.1]),
            "x": np.array([[0.5, 2.0]]), "v": np.array([[0.0, -0.3]]), "omega": np.zeros(1)}))
        self.assertTrue(r.receive()[1].reply)
        for k in range(3):
            r.send("lbm", hfcp.Message(hfcp.STEP, window=k, meta={"t": repr(5 * k * dt)}, arrays={
                "index": np.zeros(1, dtype=np.uint32), "x": np.array([[0.5, 2.0 - 0.3 * 5 * k * dt]]),
                "v": np.array([[0.0, -0.3]]), "omega": np.zeros(1)}))
            _, res = r.receive()
            self.assertEqual((res.type, res.window), (hfcp.RESULT, k))
            self.assertEqual(int(res.text("steps")), 5 * (k + 1))
            force = res.array("force", np.float64, 2)
        self.assertGreater(force[0, 1], 0.0)
        self.assertLess(float(res.text("max_mach")), 0.3)
        r.send("lbm", hfcp.Message(hfcp.OUTPUT, window=3, meta={"t": repr(15 * dt), "output_index": "0"}))
        _, out = r.receive()
        self.assertIn("3DCoRectMesh", out.text("xdmf"))
        self.finish(proc, "lbm")

    def test_forces_of_a_window_before_the_first_are_refused(self):
        # Window 0 with forces_window = -1 passed the "this one or the one before" check and read
        # the velocities of a window start never stored (and broke bonds it should not have).
        proc, _, _ = self.configured_dem()
        r = self.router
        r.send("dem", hfcp.Message(hfcp.STEP, window=0, meta={"t": "0", "forces_window": "-1"}, arrays={
            "index": np.arange(2, dtype=np.uint32), "force": np.zeros((2, 2)), "torque": np.zeros(2),
            "drag": np.ones((2, 2))}))
        _, err = r.receive()
        self.assertEqual(err.type, hfcp.ERROR, err.label)
        self.assertIn("STEP: forces of window -1 for window 0", err.text("reason"))
        self.assertEqual(proc.wait(timeout=10), 1)

    def test_values_no_state_has_are_refused_as_the_messages_fault(self):
        # A NaN force was integrated and reported as the DEM's own instability ("lower the time
        # step"); a NaN spin as the lattice's ("density is NaN ... raise tau"); a NaN velocity in
        # STATIC as a bad case, exit 2.
        r = self.router
        for arrays, words in (({"force": np.array([[np.nan, 0.0], [0.0, 0.0]])},
                               "STEP: force of item 0 is nan, not a finite number"),
                              ({"drag": np.array([[1.0, 1.0], [-1.0, 1.0]])},
                               "STEP: drag of item 1 is -1, negative")):
            proc, _, _ = self.configured_dem()
            step = {"index": np.arange(2, dtype=np.uint32), "force": np.zeros((2, 2)),
                    "torque": np.zeros(2)}
            step.update(arrays)
            r.send("dem", hfcp.Message(hfcp.STEP, window=0, meta={"t": "0", "forces_window": "0"},
                                       arrays=step))
            self.assert_refused(proc, words)
        disc = {"id": np.zeros(1, dtype=np.uint64), "radius": np.array([0.1]),
                "x": np.array([[0.5, 2.0]]), "v": np.zeros((1, 2)), "omega": np.zeros(1)}
        proc, _ = self.configured_lbm({})
        self.assertTrue(r.receive()[1].reply)
        r.send("lbm", hfcp.Message(hfcp.STATIC, meta={"reason": "initial"},
                                   arrays=dict(disc, v=np.array([[np.nan, 0.0]]))))
        self.assert_refused(proc, "STATIC: v of item 0 is nan, not a finite number")
        proc, _ = self.configured_lbm({})
        self.assertTrue(r.receive()[1].reply)
        r.send("lbm", hfcp.Message(hfcp.STATIC, meta={"reason": "initial"}, arrays=disc))
        self.assertTrue(r.receive()[1].reply)
        r.send("lbm", hfcp.Message(hfcp.STEP, window=0, meta={"t": "0"}, arrays={
            "index": np.zeros(1, dtype=np.uint32), "x": np.array([[0.5, 2.0]]),
            "v": np.zeros((1, 2)), "omega": np.array([1e6])}))
        self.assert_refused(proc, "moves at 0 and spins at 1e+06, its surface at Mach")

    def test_a_solver_deadline_below_a_millisecond_is_refused(self):
        # 1e-9 s was taken and counted down to 0 ms: the solver gave up 8 ms after its reply, "no
        # message within 0 ms".
        proc = self.start("dem_solver")
        r = self.router
        got, _ = r.receive()
        r.send(got, hfcp.Message(hfcp.HELLO, reply=True, meta={"name": "test", "version": "1"}))
        path = os.path.join(ROOT, "cases", "two_discs", "case.toml")
        with open(path) as f:
            text = f.read()
        r.send("dem", hfcp.Message(hfcp.CONFIG, meta={
            "stage": "case", "case": text, "case_name": path, "run_dir": self.tmp.name,
            "solver_deadline": "1e-9"}))
        self.assert_refused(proc, "CONFIG: solver_deadline = 1e-9 is not a number of seconds in "
                                  "[0.001, 1e6]")

    def test_a_message_out_of_order_is_answered_with_an_error(self):
        for name, role in (("dem_solver", "dem"), ("lbm_solver", "lbm")):
            proc = self.start(name)
            r = self.router
            got, hello = r.receive()
            r.send(role, hfcp.Message(hfcp.HELLO, reply=True, meta={"name": "test", "version": "1"}))
            r.send(role, hfcp.Message(hfcp.STEP, window=0, arrays={
                "index": np.zeros(1, dtype=np.uint32), "force": np.zeros((1, 2)), "torque": np.zeros(1)}))
            _, err = r.receive()
            self.assertEqual(err.type, hfcp.ERROR)
            self.assertIn("unexpected STEP in state greeted", err.text("reason"))
            self.assertEqual(proc.wait(timeout=10), 1)

    def test_a_required_key_or_a_wrong_flag_is_refused_by_every_participant(self):
        # PROTOCOL.md sections 6 and 9. Each was taken: a HELLO|REPLY with no name, a second one,
        # a request carrying the REPLY flag, a FINISH with no reason (read as done).
        alt_dem = [sys.executable, os.path.join(ROOT, "coupler_protocol", "python", "alt_dem.py")]
        greet = hfcp.Message(hfcp.HELLO, reply=True, meta={"name": "test", "version": "1"})
        cases = [([hfcp.Message(hfcp.HELLO, reply=True, meta={"version": "1"})],
                  "HELLO|REPLY: required key 'name' is missing"),
                 ([greet, greet], "unexpected HELLO|REPLY in state greeted"),
                 ([greet, hfcp.Message(hfcp.CONFIG, reply=True, meta={"stage": "case"})],
                  "unexpected CONFIG|REPLY in state greeted"),
                 ([greet, hfcp.Message(hfcp.FINISH)], "FINISH: required key 'reason' is missing"),
                 ([greet, hfcp.Message(hfcp.FINISH, meta={"reason": "later"})],
                  "FINISH: reason 'later' is none of done, interrupted and abort")]
        for command, role in (([os.path.join(BIN, "dem_solver")], "dem"),
                              ([os.path.join(BIN, "lbm_solver")], "lbm"), (alt_dem, "dem")):
            for messages, words in cases:
                with self.subTest(command=command[-1], words=words):
                    proc = subprocess.Popen(command + ["--connect", self.endpoint],
                                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                    self.procs.append(proc)
                    self.router.receive()  # HELLO
                    for m in messages:
                        self.router.send(role, m)
                    self.assert_refused(proc, words)

    def test_a_bad_case_is_answered_with_an_error_of_kind_usage(self):
        proc = self.start("lbm_solver")
        r = self.router
        got, hello = r.receive()
        r.send("lbm", hfcp.Message(hfcp.HELLO, reply=True, meta={"name": "test", "version": "1"}))
        r.send("lbm", hfcp.Message(hfcp.CONFIG, meta={"stage": "case", "case": "[lbm]\nnx = 1\n",
                                                      "case_name": "bad.toml", "run_dir": self.tmp.name}))
        _, err = r.receive()
        self.assertEqual(err.type, hfcp.ERROR)
        self.assertEqual(err.text("kind"), "usage")
        self.assertIn("bad.toml", err.text("reason"))
        self.assertEqual(proc.wait(timeout=10), 2)

    def configured_lbm(self, steps_meta):
        """An lbm_solver through HELLO and CONFIG case on settling_disc, then CONFIG steps with
        steps_meta over the lattice's own dt; returns the process and the dt."""
        proc = self.start("lbm_solver")
        case = os.path.join(ROOT, "cases", "settling_disc", "case.toml")
        dt = float(handshake(self.router, "lbm", case, self.tmp.name).text("dt"))
        meta = {"stage": "steps", "dt": repr(dt), "steps_per_window": "5", "windows": "2", "t0": "0"}
        meta.update(steps_meta)
        self.router.send("lbm", hfcp.Message(hfcp.CONFIG, meta=meta))
        return proc, dt

    def assert_refused(self, proc, words):
        _, err = self.router.receive()
        self.assertEqual(err.type, hfcp.ERROR, err.label)
        self.assertIn(words, err.text("reason"))
        self.assertEqual(proc.wait(timeout=10), 1)

    def test_config_steps_that_no_run_can_take_are_refused(self):
        # Each was taken before: a NaN step, no steps or windows, a NaN start.
        for meta, words in [({"dt": "nan"}, "CONFIG steps: dt = nan is not a positive step"),
                            ({"steps_per_window": "0"}, "steps_per_window = 0 and windows = 2"),
                            ({"windows": "-3"}, "must both be at least 1"),
                            ({"t0": "nan"}, "CONFIG steps: t0 = nan is not a time")]:
            proc, _ = self.configured_lbm(meta)
            self.assert_refused(proc, words)

    def test_a_step_out_of_turn_and_a_disc_off_the_lattice_are_refused(self):
        disc = {"id": np.zeros(1, dtype=np.uint64), "radius": np.array([0.1]),
                "x": np.array([[0.5, 2.0]]), "v": np.zeros((1, 2)), "omega": np.zeros(1)}
        kinematics = {"index": np.zeros(1, dtype=np.uint32), "x": np.array([[0.5, 2.0]]),
                      "v": np.zeros((1, 2)), "omega": np.zeros(1)}
        r = self.router
        for window in (1, 2):  # window 0 is due; 2 is past the two windows as well
            proc, _ = self.configured_lbm({})
            self.assertTrue(r.receive()[1].reply)
            r.send("lbm", hfcp.Message(hfcp.STATIC, meta={"reason": "initial"}, arrays=disc))
            self.assertTrue(r.receive()[1].reply)
            r.send("lbm", hfcp.Message(hfcp.STEP, window=window, meta={"t": "0"}, arrays=kinematics))
            self.assert_refused(proc, "STEP for window %d where window 0 of 2 is due" % window)
        proc, _ = self.configured_lbm({})  # a STEP without its start time (section 6)
        self.assertTrue(r.receive()[1].reply)
        r.send("lbm", hfcp.Message(hfcp.STATIC, meta={"reason": "initial"}, arrays=disc))
        self.assertTrue(r.receive()[1].reply)
        r.send("lbm", hfcp.Message(hfcp.STEP, window=0, arrays=kinematics))
        self.assert_refused(proc, "STEP: required key 't' is missing")
        proc, _ = self.configured_lbm({})
        self.assertTrue(r.receive()[1].reply)
        huge = dict(disc, radius=np.array([1e300]))
        r.send("lbm", hfcp.Message(hfcp.STATIC, meta={"reason": "initial"}, arrays=huge))
        self.assert_refused(proc, "STATIC: particle 0 of radius")

    def test_the_python_participant_refuses_the_same(self):
        alt_dem = os.path.join(ROOT, "coupler_protocol", "python", "alt_dem.py")
        case = os.path.join(ROOT, "cases", "two_discs", "case.toml")
        r = self.router
        for meta, window, words in [({"dt": "nan"}, None, "CONFIG steps: dt = nan is not a positive step"),
                                    ({"windows": "0"}, None, "must both be at least 1"),
                                    ({}, 1, "STEP for window 1 where window 0 of 2 is due")]:
            proc = subprocess.Popen([sys.executable, alt_dem, "--connect", self.endpoint],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            self.procs.append(proc)
            dt = float(handshake(r, "dem", case, self.tmp.name).text("dt_stable"))
            steps = {"stage": "steps", "dt": repr(dt / 2), "steps_per_window": "10", "windows": "2",
                     "t0": "0"}
            steps.update(meta)
            r.send("dem", hfcp.Message(hfcp.CONFIG, meta=steps))
            if window is not None:
                self.assertTrue(r.receive()[1].reply)
                self.assertEqual(r.receive()[1].type, hfcp.STATIC)
                r.send("dem", hfcp.Message(hfcp.STEP, window=window, meta={"t": "0"}, arrays={
                    "index": np.zeros(0, dtype=np.uint32), "force": np.zeros((0, 2)),
                    "torque": np.zeros(0)}))
            self.assert_refused(proc, words)


if __name__ == "__main__":
    BIN, ROOT = sys.argv.pop(1), sys.argv.pop(1)
    sys.path.insert(0, os.path.join(ROOT, "coupler_protocol", "python"))
    import hfcp  # noqa: E402
    unittest.main()
