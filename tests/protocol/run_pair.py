"""Runs an orchestrator-side peer and a solver-side peer as two processes and checks both succeed.

    run_pair.py TRANSPORT ITEMS WINDOWS -- ORCHESTRATOR_CMD... -- SOLVER_CMD...

TRANSPORT is ipc or tcp. Each command gets MODE ENDPOINT ITEMS WINDOWS appended; the orchestrator
prints the endpoint it bound (tcp port picked by the system) before the solver starts.
"""
import os
import subprocess
import sys
import tempfile

TIMEOUT = 60


def main():
    args = sys.argv[1:]
    transport, items, windows = args[0], args[1], args[2]
    rest = args[4:]
    split = rest.index("--")
    orch_cmd, solver_cmd = rest[:split], rest[split + 1:]
    tmp = tempfile.mkdtemp(prefix="hfcp_")
    endpoint = "ipc://" + os.path.join(tmp, "coupler") if transport == "ipc" else "tcp://127.0.0.1:0"
    orch = subprocess.Popen(orch_cmd + ["orchestrator", endpoint, items, windows],
                            stdout=subprocess.PIPE, text=True)
    line = orch.stdout.readline().strip()
    if not line.startswith("endpoint="):
        orch.kill()
        sys.exit("orchestrator side did not report its endpoint: %r" % line)
    solver = subprocess.Popen(solver_cmd + ["solver", line[len("endpoint="):], items, windows])
    codes = []
    for name, p in (("solver", solver), ("orchestrator", orch)):
        try:
            p.wait(TIMEOUT)
        except subprocess.TimeoutExpired:
            p.kill()
            sys.exit("%s side hung past %d s" % (name, TIMEOUT))
        codes.append((name, p.returncode))
    print(orch.stdout.read(), end="")
    bad = [(n, c) for n, c in codes if c != 0]
    if bad:
        sys.exit("failed: %s" % bad)
    print("both sides ok over %s" % transport)


if __name__ == "__main__":
    main()
