"""The solver side of a whole run (PROTOCOL.md section 7), as in the C++ library.

Subclass Participant, then call run_participant(p, endpoint). The loop answers HELLO, CONFIG,
STATIC, STEP, OUTPUT and FINISH, refuses CHECKPOINT, and reports every failure as ERROR.
"""
import math
import sys
import time
import tomllib

from .endpoint import SolverEndpoint, TimeoutError_
from .messages import (CHECKPOINT, CONFIG, ERROR, FINISH, HELLO, OUTPUT, STATIC, STEP,
                       Message, ProtocolError, VersionError)


class UsageError(Exception):
    """A bad case: the run stops with exit code 2."""


class CaseText:
    """The case as CONFIG carries it: text, name, run folder and --set overrides."""

    def __init__(self, text, name, run_dir, overrides):
        self.text, self.name, self.run_dir, self.overrides = text, name, run_dir, overrides

    def parsed(self):
        """The case as a dict (tomllib), with the overrides applied."""
        try:
            root = tomllib.loads(self.text)
        except tomllib.TOMLDecodeError as e:
            raise UsageError("%s: %s" % (self.name, e)) from None
        for spec in self.overrides:
            key, _, value = spec.partition("=")
            try:
                parsed = tomllib.loads("v = " + value)["v"]
            except tomllib.TOMLDecodeError:
                parsed = value  # a bare word is meant as text
            *path, last = key.split(".")
            table = root
            for part in path:
                table = table.setdefault(part, {})
            table[last] = parsed
        return root


class Participant:
    role = "dem"
    name = "python-participant"
    version = "1.0"
    owns_particles = False

    def configure(self, case, reply_meta):
        """Reads the case (a CaseText); puts 'dt' (lbm) or 'dt_stable' (dem) into reply_meta."""
        raise NotImplementedError

    def set_steps(self, dt, steps_per_window, windows, t0):
        raise NotImplementedError

    def particles(self):
        """The STATIC arrays: id (u64), radius, x (n,2), v (n,2), omega."""
        return {}

    def receive_particles(self, msg):
        pass

    def step(self, msg):
        """Advances one window; returns the RESULT Message."""
        raise NotImplementedError

    def output(self, window, t, index):
        """Writes this instant; returns its XDMF grid or ''."""
        return ""

    def finish(self, reason):
        pass


def run_participant(p, endpoint):
    """Returns the exit code: 0 after FINISH, 1 on a failure, 2 for a bad case or endpoint."""
    try:
        ep = SolverEndpoint(endpoint, p.role)
    except ValueError as e:
        print("%s participant: %s" % (p.role, e), file=sys.stderr)
        return 2
    deadline_ms = 120000
    started = False
    windows = next_window = 0  # the windows configured, and the STEP due (they come 0, 1, ...)
    # PROTOCOL.md section 7: hello sent -> greeted -> configured -> started -> ready (windows may
    # run).
    state = ["hello sent"]

    def unexpected(m, why=""):
        return ProtocolError("unexpected %s in state %s%s" % (m.label, state[0], why))

    def require(wanted, m):
        if state[0] != wanted:
            raise unexpected(m, " (it belongs in state %s)" % wanted)

    def fail(reason, kind, code):
        print("%s participant: %s" % (p.role, reason), file=sys.stderr)
        try:
            ep.send(Message(ERROR, meta={"reason": reason, "kind": kind}), 1000)
        except Exception:  # noqa: BLE001 - the run is ending anyway
            pass
        if started:
            p.finish("abort")
        return code

    try:
        ep.send(Message(HELLO, meta={"role": p.role, "name": p.name, "version": p.version,
                                     "capabilities": ""}))
        while True:
            m = ep.receive(deadline_ms)
            # The orchestrator answers HELLO and asks everything else (section 6).
            if m.reply != (m.type == HELLO):
                raise unexpected(m)
            if m.type == HELLO:
                require("hello sent", m)
                m.text("name")
                m.text("version")
                state[0] = "greeted"
            elif m.type == CONFIG:
                stage = m.text("stage")
                meta = {"stage": stage}
                if stage == "case":
                    require("greeted", m)
                    if "solver_deadline" in m.meta:
                        seconds = m.number("solver_deadline")
                        # Counted in whole milliseconds: below one it would be no wait at all.
                        if not 1e-3 <= seconds <= 1e6:
                            raise ProtocolError("CONFIG: solver_deadline = %s is not a number of "
                                                "seconds in [0.001, 1e6]" % m.text("solver_deadline"))
                        deadline_ms = int(math.ceil(seconds * 1000))
                    overrides = [o for o in m.meta.get("overrides", "").split("\n") if o]
                    p.configure(CaseText(m.text("case"), m.text("case_name"), m.text("run_dir"),
                                         overrides), meta)
                    state[0] = "configured"
                    ep.send(Message(CONFIG, reply=True, meta=meta))
                elif stage == "steps":
                    require("configured", m)
                    dt, t0 = m.number("dt"), m.number("t0")
                    per_window, windows = m.integer("steps_per_window"), m.integer("windows")
                    if not (math.isfinite(dt) and dt > 0):
                        raise ProtocolError("CONFIG steps: dt = %s is not a positive step" % m.text("dt"))
                    if per_window < 1 or windows < 1:
                        raise ProtocolError("CONFIG steps: steps_per_window = %s and windows = %s "
                                            "must both be at least 1" % (
                                                m.text("steps_per_window"), m.text("windows")))
                    if not math.isfinite(t0):
                        raise ProtocolError("CONFIG steps: t0 = %s is not a time" % m.text("t0"))
                    p.set_steps(dt, per_window, windows, t0)
                    started = True
                    state[0] = "started"
                    ep.send(Message(CONFIG, reply=True, meta=meta))
                    if p.owns_particles:
                        ep.send(Message(STATIC, meta={"reason": "initial"}, arrays=p.particles()))
                        state[0] = "ready"
                else:
                    raise ProtocolError("CONFIG stage %r is neither case nor steps" % stage)
            elif m.type == STATIC:
                if p.owns_particles:
                    raise unexpected(m, " (this participant owns the particles)")
                require("started", m)
                m.text("reason")
                p.receive_particles(m)
                state[0] = "ready"
                ep.send(Message(STATIC, reply=True))
            elif m.type == STEP:
                require("ready", m)
                if m.window != next_window or m.window >= windows:
                    raise ProtocolError("STEP for window %d where window %d of %d is due" % (
                        m.window, next_window, windows))
                m.number("t")
                next_window += 1
                t0 = time.perf_counter()
                r = p.step(m)
                r.meta["compute_s"] = repr(time.perf_counter() - t0)
                ep.send(r)
            elif m.type == OUTPUT:
                require("ready", m)
                grid = p.output(m.window, m.number("t"), m.integer("output_index"))
                ep.send(Message(OUTPUT, reply=True, window=m.window,
                                meta={"xdmf": grid} if grid else {}))
            elif m.type == CHECKPOINT:
                ep.send(Message(ERROR, meta={"reason": "not supported: CHECKPOINT"}))
            elif m.type == FINISH:
                reason = m.text("reason")
                if reason not in ("done", "interrupted", "abort"):
                    raise ProtocolError("FINISH: reason %r is none of done, interrupted and abort"
                                        % reason)
                if started:
                    p.finish(reason)
                ep.send(Message(FINISH, reply=True))
                return 0
            elif m.type == ERROR:
                print("%s participant: the orchestrator reported: %s" % (
                    p.role, m.meta.get("reason", "?")), file=sys.stderr)
                if started:
                    p.finish("abort")
                return 1
            else:
                raise unexpected(m)
    except TimeoutError_ as e:
        return fail(str(e) + "; stopping", "run", 1)
    except (UsageError, VersionError) as e:
        return fail(str(e), "usage", 2)
    except Exception as e:  # noqa: BLE001 - every failure becomes an ERROR message
        return fail("%s: %s" % (type(e).__name__, e), "run", 1)
    finally:
        ep.close()


__all__ = ["CaseText", "Participant", "UsageError", "run_participant"]
