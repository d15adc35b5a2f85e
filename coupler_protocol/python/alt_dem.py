#!/usr/bin/python3
"""An alternate DEM participant in pure Python: free rigid discs under gravity with frictionless
wall contact, no bonds and no disc-disc contact. It reads the [dem] keys it understands from the
case the orchestrator sends (density, gravity, [dem.contact] kn and damping_ratio, [[dem.particle]],
fixed [[dem.wall]]) and takes the place of dem_solver:

    [coupling]
    dem_command = "/usr/bin/python3 coupler_protocol/python/alt_dem.py"

It writes alt_dem.csv (time, particle, x, y, vx, vy, omega) in the run folder at every OUTPUT.
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hfcp  # noqa: E402

SAFETY = 0.8


def number(table, key, where, default=None, low=None, open_low=False, high=None):
    """table[key] as a finite float in [low, high] (low excluded with open_low); a bad or missing
    value is a usage error naming `where` (file and section) and the key."""
    value = table.get(key, default)
    if value is None:
        raise hfcp.UsageError("%s %s is missing" % (where, key))
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise hfcp.UsageError("%s %s = %r must be a finite number" % (where, key, value))
    if low is not None and (value <= low if open_low else value < low):
        raise hfcp.UsageError("%s %s = %r must be %s %g" % (
            where, key, value, "above" if open_low else "at least", low))
    if high is not None and value >= high:
        raise hfcp.UsageError("%s %s = %r must be below %g" % (where, key, value, high))
    return float(value)


def pair(table, key, where, default=None):
    """table[key] as two finite numbers, else a usage error naming the key."""
    value = table.get(key, default)
    if not isinstance(value, list) or len(value) != 2:
        raise hfcp.UsageError("%s %s = %r must be two numbers [x, y]" % (where, key, value))
    return np.array([number({key: v}, key, where) for v in value])


class AltDem(hfcp.Participant):
    role = "dem"
    name = "alt_dem.py"
    owns_particles = True

    def configure(self, case, reply):
        case_name, run_dir = case.name, case.run_dir
        dem = case.parsed().get("dem")
        if dem is None:
            raise hfcp.UsageError("%s: the case has no [dem] section" % case_name)
        particles = dem.get("particle", [])
        if not particles:
            raise hfcp.UsageError("%s: [dem] alt_dem.py needs [[dem.particle]] entries" % case_name)
        where = "%s: [dem]" % case_name
        rho = number(dem, "density", where, low=0, open_low=True)
        self.g = pair(dem, "gravity", where, [0.0, 0.0])
        contact = dem.get("contact", {})
        if not isinstance(contact, dict):
            raise hfcp.UsageError("%s contact must be a table [dem.contact]" % where)
        where_contact = "%s: [dem.contact]" % case_name
        self.kn = number(contact, "kn", where_contact, 0.0, low=0, open_low=True)
        zeta = number(contact, "damping_ratio", where_contact, 0.0, low=0, high=1)
        if not isinstance(particles, list) or not all(isinstance(q, dict) for q in particles):
            raise hfcp.UsageError("%s particle must be an array of tables [[dem.particle]]" % where)
        where_particle = "%s: [[dem.particle]]" % case_name
        self.x = np.array([pair(q, "x", where_particle) for q in particles])
        self.r = np.array([number(q, "r", where_particle, low=0, open_low=True) for q in particles])
        self.v = np.array([pair(q, "v", where_particle, [0.0, 0.0]) for q in particles])
        self.omega = np.array([number(q, "omega", where_particle, 0.0) for q in particles])
        self.m = rho * math.pi * self.r ** 2
        self.inertia = 0.5 * self.m * self.r ** 2
        self.cn = 2 * zeta * np.sqrt(self.kn * self.m)
        self.walls = []
        for w in dem.get("wall", []):
            if w.get("mode", "fixed") != "fixed":
                raise hfcp.UsageError("%s: alt_dem.py handles fixed walls only" % case_name)
            where_wall = "%s: [[dem.wall]]" % case_name
            n = pair(w, "normal", where_wall)
            if not np.linalg.norm(n) > 0:
                raise hfcp.UsageError("%s normal must not be zero" % where_wall)
            self.walls.append((pair(w, "point", where_wall), n / np.linalg.norm(n)))
        self.fluid_f = np.zeros_like(self.x)
        self.fluid_t = np.zeros_like(self.r)
        self.steps = 0
        self.run_dir = run_dir
        # A disc on a wall spring: omega dt < 2 (REFERENCES.md, explicit stability).
        reply["dt_stable"] = repr(SAFETY * 2.0 / math.sqrt(self.kn / self.m.min()))
        reply["derived.particles"] = str(len(self.r))

    def set_steps(self, dt, steps_per_window, windows, t0):
        self.dt, self.per_window, self.t0 = dt, steps_per_window, t0
        # The output starts with the run, not at CONFIG case: a --check must write nothing.
        os.makedirs(self.run_dir, exist_ok=True)
        with open(os.path.join(self.run_dir, "alt_dem.csv"), "w") as f:
            f.write("time,particle,x,y,vx,vy,omega\n")

    def particles(self):
        n = len(self.r)
        return {"id": np.arange(n, dtype=np.uint64), "radius": self.r, "x": self.x, "v": self.v,
                "omega": self.omega}

    def forces(self):
        """Gravity, the fluid force of the window, and linear spring-dashpot wall contacts."""
        f = self.m[:, None] * self.g + self.fluid_f
        for point, n in self.walls:
            overlap = self.r - (self.x - point) @ n
            touching = overlap > 0
            vn = self.v @ n
            fn = np.where(touching, self.kn * overlap - self.cn * vn, 0.0)
            f += fn[:, None] * n
        return f

    def step(self, msg):
        index = msg.array("index", np.uint32, 1)[:, 0]
        # PROTOCOL.md section 6: rows in increasing index order, each a particle of STATIC.
        if len(index) and (np.any(np.diff(index.astype(np.int64)) <= 0) or index[-1] >= len(self.r)):
            raise hfcp.ProtocolError("%s: index rows must increase within the %d particles, got %s"
                                     % (msg.label, len(self.r), index.tolist()[:10]))
        if "drag" in msg.arrays:  # not used here, but a value no state has (section 9)
            drag = msg.array("drag", np.float64, 2)
            hfcp.require_finite(msg.label, "drag", drag)
            if np.any(drag < 0):
                raise hfcp.ProtocolError("%s: drag of item %d is negative" % (
                    msg.label, int(np.argwhere(drag < 0)[0][0])))
        self.fluid_f[:] = 0
        self.fluid_t[:] = 0
        force, torque = msg.array("force", np.float64, 2), msg.array("torque", np.float64, 1)
        hfcp.require_finite(msg.label, "force", force)
        hfcp.require_finite(msg.label, "torque", torque)
        self.fluid_f[index] = force
        self.fluid_t[index] = torque[:, 0]
        dt = self.dt
        f = self.forces()
        for _ in range(self.per_window):  # velocity Verlet
            self.v += 0.5 * dt * f / self.m[:, None]
            self.omega += 0.5 * dt * self.fluid_t / self.inertia
            self.x += dt * self.v
            f = self.forces()
            self.v += 0.5 * dt * f / self.m[:, None]
            self.omega += 0.5 * dt * self.fluid_t / self.inertia
        self.steps += self.per_window
        n = len(self.r)
        kinetic = 0.5 * float(np.sum(self.m * np.sum(self.v ** 2, axis=1)))
        return hfcp.Message(hfcp.RESULT, window=msg.window, arrays={
            "index": np.arange(n, dtype=np.uint32), "x": self.x, "v": self.v,
            "omega": self.omega}, meta={"t": repr(self.t0 + self.steps * dt),
                                        "steps": str(self.steps), "broken_bonds": "0",
                                        "kinetic_energy": repr(kinetic)})

    def output(self, window, t, index):
        with open(os.path.join(self.run_dir, "alt_dem.csv"), "a") as f:
            for i in range(len(self.r)):
                f.write("%.10g,%d,%.10g,%.10g,%.10g,%.10g,%.10g\n" % (
                    t, i, self.x[i, 0], self.x[i, 1], self.v[i, 0], self.v[i, 1], self.omega[i]))
        return ""


if __name__ == "__main__":
    args = sys.argv[1:]
    if args in (["--help"], ["-h"]):
        print(__doc__ + "\nusage: alt_dem.py --connect ENDPOINT")
        sys.exit(0)
    if len(args) != 2 or args[0] != "--connect" or not args[1]:
        print("alt_dem.py: usage: alt_dem.py --connect ENDPOINT (got %s)" % (" ".join(args) or "nothing"),
              file=sys.stderr)
        sys.exit(2)
    sys.exit(hfcp.run_participant(AltDem(), args[1]))
