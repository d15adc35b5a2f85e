"""One side of the scripted HFCP run of tests/protocol/hfcp_peer.cpp, in pure Python.

    peer.py orchestrator ENDPOINT ITEMS WINDOWS   (prints "endpoint=..." once bound)
    peer.py solver ENDPOINT ITEMS WINDOWS
"""
import os
import sys

import numpy as np
import zmq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import hfcp  # noqa: E402
from pattern import pattern, same_bits  # noqa: E402

CASE = "[lbm]\ntau = 0.8 # a \\ backslash\n\n[dem]\nseed = 7\n"
WAIT = 10000


def expect(ok, what):
    if not ok:
        raise hfcp.ProtocolError("check failed: " + what)


def kinematics(n, k):
    return {"index": np.arange(n, dtype=np.uint32), "x": pattern(n, 2, k, 1),
            "v": pattern(n, 2, k, 2), "omega": pattern(n, 1, k, 3)}


def forces(n, k):
    return {"index": np.arange(n, dtype=np.uint32), "force": pattern(n, 2, k, 4),
            "torque": pattern(n, 1, k, 5)}


class Router:
    """A bare orchestrator end for the test: a ROUTER with deadlines."""

    def __init__(self, endpoint):
        self.ctx = zmq.Context()
        self.sock = self.ctx.socket(zmq.ROUTER)
        self.sock.setsockopt(zmq.LINGER, 1000)
        self.sock.bind(endpoint)
        self.endpoint = self.sock.getsockopt_string(zmq.LAST_ENDPOINT)

    def send(self, role, msg):
        self.sock.send_multipart([role.encode()] + hfcp.encode(msg))

    def receive(self):
        if not self.sock.poll(WAIT):
            raise hfcp.TimeoutError_("no message within %d ms" % WAIT)
        frames = self.sock.recv_multipart()
        role = frames[0].decode()
        return role, hfcp.decode(frames[1:], "solver %r" % role)


def run_orchestrator(endpoint, n, windows):
    r = Router(endpoint)
    print("endpoint=" + r.endpoint, flush=True)
    role, hello = r.receive()
    expect(hello.type == hfcp.HELLO and hello.text("role") == role, "HELLO from its role")
    r.send(role, hfcp.Message(hfcp.HELLO, reply=True, meta={"name": "peer.py", "version": "1.0"}))
    r.send(role, hfcp.Message(hfcp.CONFIG, meta={"stage": "case", "case": CASE,
                                                 "case_name": "pair"}))
    _, answer = r.receive()
    expect(answer.type == hfcp.CONFIG and answer.reply, "CONFIG|REPLY")
    expect(answer.text("derived.case_echo") == CASE, "case text survives the escapes")
    expect(answer.number("dt") == 0.125, "dt")
    r.send(role, hfcp.Message(hfcp.CONFIG, meta={"stage": "steps", "dt": "0.125",
                                                 "steps_per_window": "3",
                                                 "windows": str(windows), "t0": "0"}))
    expect(r.receive()[1].reply, "CONFIG steps answered")
    r.send(role, hfcp.Message(hfcp.STATIC, meta={"reason": "initial"}, arrays={
        "id": np.arange(n, dtype=np.uint64) * 3 + 1, "radius": pattern(n, 1, 0, 6),
        "x": pattern(n, 2, 0, 7), "v": pattern(n, 2, 0, 8), "omega": pattern(n, 1, 0, 9)}))
    expect(r.receive()[1].type == hfcp.STATIC, "STATIC|REPLY")
    for k in range(windows):
        r.send(role, hfcp.Message(hfcp.STEP, window=k, meta={"t": repr(0.375 * k)},
                                  arrays=kinematics(n, k)))
        _, res = r.receive()
        expect(res.type == hfcp.RESULT and res.window == k, "RESULT of window %d" % k)
        want = forces(n, k)
        for name, comps in (("index", 1), ("force", 2), ("torque", 1)):
            dt = np.uint32 if name == "index" else np.float64
            expect(same_bits(res.array(name, dt, comps), want[name].reshape(n, comps)),
                   "RESULT %s bit for bit" % name)
        expect(same_bits(res.array("x_echo", np.float64, 2), kinematics(n, k)["x"]),
               "echo of STEP x bit for bit")
    r.send(role, hfcp.Message(hfcp.CHECKPOINT))
    _, refused = r.receive()
    expect(refused.type == hfcp.ERROR and refused.text("reason").startswith("not supported"),
           "CHECKPOINT answered with ERROR not supported")
    r.send(role, hfcp.Message(hfcp.FINISH, meta={"reason": "done"}))
    expect(r.receive()[1].type == hfcp.FINISH, "FINISH|REPLY")


def run_solver(endpoint, n, windows):
    s = hfcp.SolverEndpoint(endpoint, "lbm")
    s.send(hfcp.Message(hfcp.HELLO, meta={"role": "lbm", "name": "peer.py", "version": "1.0",
                                          "capabilities": ""}))
    expect(s.receive(WAIT).reply, "HELLO|REPLY")
    config = s.receive(WAIT)
    expect(config.text("stage") == "case", "CONFIG stage=case")
    s.send(hfcp.Message(hfcp.CONFIG, reply=True, meta={"dt": "0.125",
                                                        "derived.case_echo": config.text("case")}))
    steps = s.receive(WAIT)
    expect(steps.text("stage") == "steps" and int(steps.text("windows")) == windows, "steps")
    s.send(hfcp.Message(hfcp.CONFIG, reply=True, meta={"stage": "steps"}))
    static = s.receive(WAIT)
    expect(static.item_count == n, "STATIC item count")
    expect(same_bits(static.array("x", np.float64, 2), pattern(n, 2, 0, 7)), "STATIC x bits")
    expect(int(static.array("id", np.uint64, 1)[-1, 0]) == (n - 1) * 3 + 1, "STATIC ids")
    s.send(hfcp.Message(hfcp.STATIC, reply=True))
    for k in range(windows):
        step = s.receive(WAIT)
        expect(step.type == hfcp.STEP and step.window == k, "STEP of window %d" % k)
        want = kinematics(n, k)
        for name, comps in (("x", 2), ("v", 2), ("omega", 1)):
            expect(same_bits(step.array(name, np.float64, comps), want[name]),
                   "STEP %s bit for bit" % name)
        result = hfcp.Message(hfcp.RESULT, window=k, arrays=forces(n, k))
        result.add_array("x_echo", step.array("x", np.float64, 2))
        s.send(result)
    while True:
        m = s.receive(WAIT)
        if m.type == hfcp.CHECKPOINT:
            s.send(hfcp.Message(hfcp.ERROR, meta={"reason": "not supported: CHECKPOINT"}))
        elif m.type == hfcp.FINISH:
            s.send(hfcp.Message(hfcp.FINISH, reply=True))
            break
        else:
            raise hfcp.ProtocolError("unexpected " + m.label)
    s.close()


def main():
    if len(sys.argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    mode, endpoint, n, windows = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    try:
        (run_orchestrator if mode == "orchestrator" else run_solver)(endpoint, n, windows)
    except Exception as e:  # noqa: BLE001 - reported and turned into the exit code
        print("peer.py %s: %s" % (mode, e), file=sys.stderr)
        return 1
    print("peer.py %s: ok" % mode)
    return 0


if __name__ == "__main__":
    sys.exit(main())
