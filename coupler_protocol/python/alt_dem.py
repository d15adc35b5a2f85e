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
        rho = float(dem["density"])
        self.g = np.array(dem.get("gravity", [0.0, 0.0]), dtype=float)
        contact = dem.get("contact", {})
        self.kn = float(contact.get("kn", 0.0))
        if self.kn <= 0:
            raise hfcp.UsageError("%s: [dem.contact] kn must be positive for alt_dem.py" % case_name)
        zeta = float(contact.get("damping_ratio", 0.0))
        self.x = np.array([p["x"] for p in particles], dtype=float)
        self.r = np.array([float(p["r"]) for p in particles])
        self.v = np.array([p.get("v", [0.0, 0.0]) for p in particles], dtype=float)
        self.omega = np.array([float(p.get("omega", 0.0)) for p in particles])
        self.m = rho * math.pi * self.r ** 2
        self.inertia = 0.5 * self.m * self.r ** 2
        self.cn = 2 * zeta * np.sqrt(self.kn * self.m)
        self.walls = []
        for w in dem.get("wall", []):
            if w.get("mode", "fixed") != "fixed":
                raise hfcp.UsageError("%s: alt_dem.py handles fixed walls only" % case_name)
            n = np.array(w["normal"], dtype=float)
            self.walls.append((np.array(w["point"], dtype=float), n / np.linalg.norm(n)))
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
        self.fluid_f[:] = 0
        self.fluid_t[:] = 0
        self.fluid_f[index] = msg.array("force", np.float64, 2)
        self.fluid_t[index] = msg.array("torque", np.float64, 1)[:, 0]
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
