#include "dem_case.hpp"
#include "hf/dem/packing.hpp"
#include "hf/errors.hpp"
#include "hf/h5_file.hpp"
#include "hf/number_text.hpp"
#include "particles_file.hpp"
#include <cmath>

namespace hf::dem {
namespace {

Schema contact_schema() {
  Schema s;
  s.name = "dem.contact";
  s.params = {
      Param::real("kn", "force/length", "normal contact stiffness (used when modulus is 0)")
          .def("0.0")
          .at_least(0),
      Param::real("modulus", "pressure", "contact modulus E_c: kn = E_c 2 min(r) / (r_i + r_j)")
          .def("0.0")
          .at_least(0),
      Param::real("ks_over_kn", "1", "tangential over normal contact stiffness")
          .def("1.0")
          .at_least(0),
      Param::real("damping_ratio", "1", "normal dashpot damping ratio zeta")
          .def("0.0")
          .at_least(0)
          .below(1),
      Param::real("friction", "1", "Coulomb friction coefficient").def("0.5").at_least(0),
  };
  return s;
}

Schema bonds_schema() {
  Schema s;
  s.name = "dem.bonds";
  s.params = {
      Param::real("modulus", "pressure", "bond Young's modulus E (2-D beam, REFERENCES.md)")
          .above(0),
      Param::real("ks_over_kn", "1", "bond shear over axial stiffness").def("0.5").at_least(0),
      Param::real("lambda", "1", "bond radius multiplier: R = lambda min(r_i, r_j)")
          .def("1.0")
          .above(0)
          .at_most(1),
      Param::real("tensile_strength", "pressure", "bond tensile strength sigma_t").above(0),
      Param::real("shear_strength", "pressure", "bond shear strength tau_s").above(0),
      Param::real("gap_tolerance", "1",
                  "pairs with a gap below this times the smaller radius are bonded")
          .def("0.05")
          .at_least(0),
  };
  return s;
}

Schema packing_schema() {
  Schema s;
  s.name = "dem.packing";
  s.params = {
      Param::real("width", "length", "rectangle width").above(0),
      Param::real("height", "length", "rectangle height").above(0),
      Param::real("r_min", "length", "smallest radius").above(0),
      Param::real("r_max", "length", "largest radius").above(0),
      Param::real("size_exponent", "1", "radii drawn with number density ~ r^-size_exponent")
          .def("0.0"),
      Param::reals("hole", "length", "hole centre [x, y] and radius; radius 0 for no hole", 3)
          .def("[0.0, 0.0, 0.0]"),
      Param::integer("seed", "random seed: the same seed gives the same packing")
          .def("1")
          .at_least(0),
      Param::reals("crop_circle", "length",
                   "keep only the discs inside [x, y, radius]; radius 0 keeps all", 3)
          .def("[0.0, 0.0, 0.0]"),
  };
  return s;
}

Schema lattice_schema() {
  Schema s;
  s.name = "dem.lattice";
  s.params = {Param::integer("nx", "discs per row").at_least(1),
              Param::integer("ny", "rows").at_least(1),
              Param::real("radius", "length", "disc radius").above(0)};
  return s;
}

Schema particle_schema() {
  Schema s;
  s.name = "dem.particle";
  s.params = {Param::reals("x", "length", "centre [x, y]", 2),
              Param::real("r", "length", "radius").above(0),
              Param::reals("v", "velocity", "initial velocity [vx, vy]", 2).def("[0.0, 0.0]"),
              Param::real("omega", "1/time", "initial angular velocity").def("0.0")};
  return s;
}

Schema wall_schema() {
  Schema s;
  s.name = "dem.wall";
  s.params = {
      Param::reals("point", "length", "a point of the wall line [x, y]", 2),
      Param::reals("normal", "1", "normal towards the particles [nx, ny] (normalised)", 2),
      Param::text("mode", "fixed, velocity (prescribed) or servo (holds target_stress)",
                  {"fixed", "velocity", "servo"})
          .def("\"fixed\""),
      Param::reals("velocity", "velocity", "wall velocity [vx, vy] in velocity mode", 2)
          .def("[0.0, 0.0]"),
      Param::real("target_stress", "pressure", "servo: compressive normal stress to hold")
          .def("0.0")
          .at_least(0),
      Param::real("length", "length", "loaded length, to turn force into stress")
          .def("0.0")
          .at_least(0),
      Param::real("servo_gain", "velocity/pressure",
                  "servo: wall speed per stress error; 0 automatic")
          .def("0.0")
          .at_least(0),
      Param::real("max_speed", "velocity", "servo: largest wall speed (needed for a servo wall)")
          .def("0.0")
          .at_least(0),
      Param::real("kn", "force/length", "normal stiffness; 0 takes the contact law's")
          .def("0.0")
          .at_least(0),
      Param::real("friction", "1", "Coulomb friction; 0 is frictionless").def("0.0").at_least(0),
  };
  return s;
}

Schema grip_schema() {
  Schema s;
  s.name = "dem.grip";
  s.params = {Param::reals("box", "length", "[xmin, xmax, ymin, ymax] of the gripped discs", 4),
              Param::reals("velocity", "velocity", "prescribed velocity [vx, vy]", 2)};
  return s;
}

Packing read_packing(const Section& s) {
  PackingParams pp;
  pp.width = s.real("width");
  pp.height = s.real("height");
  pp.r_min = s.real("r_min");
  pp.r_max = s.real("r_max");
  if (pp.r_max < pp.r_min) s.fail("r_max", "must be at least r_min");
  pp.size_exponent = s.real("size_exponent");
  const auto hole = s.reals("hole");
  pp.hole_x = hole[0], pp.hole_y = hole[1], pp.hole_radius = hole[2];
  pp.seed = std::uint64_t(s.integer("seed"));
  // At its place in the case, where the hole's radius is the third of `hole`.
  if (const PackingParams::Fault f = pp.fault(); !f.name.empty()) {
    if (f.name == "hole_radius") s.fail("hole", "radius " + f.why);
    s.fail(f.name, f.why);
  }
  Packing pk = generate_packing(pp);
  const auto crop = s.reals("crop_circle");
  if (crop[2] > 0) pk = crop_to_circle(pk, crop[0], crop[1], crop[2]);
  return pk;
}

Wall read_wall(const Section& s) {
  Wall w;
  const auto pt = s.reals("point"), n = s.reals("normal");
  const double len = std::hypot(n[0], n[1]);
  if (!(len > 0)) s.fail("normal", "must not be zero");
  w.px = pt[0], w.py = pt[1], w.nx = n[0] / len, w.ny = n[1] / len;
  const std::string mode = s.text("mode");
  w.mode = mode == "fixed"      ? WallMode::Fixed
           : mode == "velocity" ? WallMode::Velocity
                                : WallMode::Servo;
  const auto v = s.reals("velocity");
  w.vx = v[0], w.vy = v[1];
  w.target_stress = s.real("target_stress");
  w.length = s.real("length");
  if (w.mode == WallMode::Servo && !(w.length > 0))
    s.fail("length", "must be positive for a servo wall");
  w.servo_gain = s.real("servo_gain");
  if (s.real("max_speed") > 0)
    w.max_speed = s.real("max_speed");
  else if (w.mode == WallMode::Servo)
    s.fail("max_speed", "must be positive for a servo wall");
  w.kn = s.real("kn");
  w.friction = s.real("friction");
  return w;
}

} // namespace

Schema dem_schema() {
  Schema s;
  s.name = "dem";
  s.params = {
      Param::real("density", "mass/area",
                  "solid density rho_s (mass pi r^2 rho_s per unit thickness)")
          .above(0),
      Param::real("end_time", "time",
                  "simulated time of a standalone run; it ends with the first step that reaches it")
          .def("0.0")
          .at_least(0),
      Param::real("time_step", "time",
                  "step; 0 takes safety_factor times the critical step; coupled, the largest step "
                  "the window is cut into")
          .def("0.0")
          .at_least(0),
      Param::real("safety_factor", "1", "largest step as a fraction of the critical one")
          .def("0.8")
          .above(0)
          .at_most(1),
      Param::real("local_damping", "1",
                  "local non-viscous damping alpha (Cundall) for quasi-static loading; brakes any "
                  "loaded disc's own velocity, a moving fragment's too")
          .def("0.0")
          .at_least(0)
          .below(1),
      Param::real("skin", "length", "Verlet skin; 0 takes 0.3 r_min").def("0.0").at_least(0),
      Param::reals("gravity", "acceleration", "body acceleration [gx, gy]", 2).def("[0.0, 0.0]"),
      Param::integer("series_every", "steps between rows of the energy and wall time series")
          .def("100")
          .at_least(1),
      Param::text("particles_file",
                  "HDF5 file with /x, /y, /r (from dem_solver pack), relative to the case")
          .def("\"\""),
  };
  s.tables = {"contact", "bonds", "packing", "lattice"};
  s.table_arrays = {"particle", "wall", "grip"};
  return s;
}

std::vector<Schema> dem_schemas() {
  return {dem_schema(),     contact_schema(),  bonds_schema(), packing_schema(),
          lattice_schema(), particle_schema(), wall_schema(),  grip_schema()};
}

DemCase read_dem_case(const CaseFile& c) {
  const Section s = c.section("dem", dem_schema());
  DemCase dc;
  dc.density = s.real("density");
  dc.end_time = s.real("end_time");
  const auto g = s.reals("gravity");
  dc.gravity = {g[0], g[1]};
  dc.series_every = s.integer("series_every");

  Packing pk;
  int sources = 0;
  if (s.has_table("packing")) pk = read_packing(s.table("packing", packing_schema())), ++sources;
  if (s.has_table("lattice")) {
    const Section l = s.table("lattice", lattice_schema());
    if (double(l.integer("nx")) * double(l.integer("ny")) > 1e7)
      l.fail("nx", "times ny is more than the 1e7 discs a lattice may have");
    pk = triangular_lattice(int(l.integer("nx")), int(l.integer("ny")), l.real("radius"));
    ++sources;
  }
  if (!s.text("particles_file").empty()) {
    pk = read_particles_file(s.text("particles_file"), c.name());
    ++sources;
  }
  const auto listed = s.table_array("particle", particle_schema());
  if (!listed.empty()) ++sources;
  for (const Section& q : listed) {
    const auto x = q.reals("x");
    pk.x.push_back(x[0]), pk.y.push_back(x[1]), pk.r.push_back(q.real("r"));
  }
  if (sources != 1)
    throw UsageError(c.name() +
                     ": [dem] needs exactly one particle source ([dem.packing], [dem.lattice], "
                     "particles_file or [[dem.particle]]), found " +
                     std::to_string(sources));
  if (pk.x.empty()) throw UsageError(c.name() + ": [dem] the particle source gives no particles");
  if (!listed.empty()) {
    const auto [later, earlier] = shared_centre(pk);
    if (later >= 0)
      listed[std::size_t(later)].fail("x", "is the centre of particle " + std::to_string(earlier) +
                                               " too: two discs on one centre have no contact");
  }

  Particles p = Particles::from_discs(pk.x, pk.y, pk.r, dc.density);
  for (std::size_t k = 0; k < listed.size(); ++k) {
    const auto v = listed[k].reals("v");
    p.vx[k] = v[0], p.vy[k] = v[1], p.omega[k] = listed[k].real("omega");
  }

  const Section cs = s.table("contact", contact_schema());
  ContactLaw law;
  law.kn = cs.real("kn");
  law.modulus = cs.real("modulus");
  if (law.kn == 0 && law.modulus == 0) cs.fail("kn", "or modulus must be given (both are 0)");
  law.ks_over_kn = cs.real("ks_over_kn");
  law.damping_ratio = cs.real("damping_ratio");
  law.friction = cs.real("friction");

  SimulationParams sp;
  sp.time_step = s.real("time_step");
  sp.safety_factor = s.real("safety_factor");
  sp.local_damping = s.real("local_damping");
  sp.skin = s.real("skin");
  sp.energy_every = dc.series_every;

  // A disc in two grips would move as the later and count in both grips' forces.
  std::vector<int> gripped_by(p.size(), -1);
  for (const Section& gs : s.table_array("grip", grip_schema())) {
    const auto b = gs.reals("box"), v = gs.reals("velocity");
    Grip grip;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.x[i] >= b[0] && p.x[i] <= b[1] && p.y[i] >= b[2] && p.y[i] <= b[3]) {
        if (gripped_by[i] >= 0)
          gs.fail("box", "holds particle " + std::to_string(i) + " at (" + number_text(p.x[i]) +
                             ", " + number_text(p.y[i]) + "), which grip " +
                             std::to_string(gripped_by[i]) + " holds already");
        gripped_by[i] = int(dc.grips.size());
        p.fixed[i] = kFixAll;
        p.vx[i] = v[0], p.vy[i] = v[1], p.omega[i] = 0;
        grip.particles.push_back(std::uint32_t(i));
      }
    if (grip.particles.empty()) gs.fail("box", "holds no particle");
    dc.grips.push_back(std::move(grip));
  }

  dc.system = std::make_unique<System>(std::move(p), law, sp);
  if (s.has_table("bonds")) {
    const Section bs = s.table("bonds", bonds_schema());
    BondParams bp;
    bp.modulus = bs.real("modulus");
    bp.ks_over_kn = bs.real("ks_over_kn");
    bp.lambda = bs.real("lambda");
    bp.tensile_strength = bs.real("tensile_strength");
    bp.shear_strength = bs.real("shear_strength");
    dc.bond_tensile_strength = bp.tensile_strength;
    dc.bonds_made = dc.system->bond_close_pairs(bp, bs.real("gap_tolerance"));
  }
  for (const Section& ws : s.table_array("wall", wall_schema())) {
    const Wall wall = read_wall(ws);
    try {
      dc.system->add_wall(wall);
    } catch (const UsageError& e) {
      throw UsageError(ws.where("point") + ": [dem.wall] " + e.what());
    }
  }
  if (sp.time_step > 0) {
    try {
      dc.system->set_time_step(sp.time_step);
    } catch (const UsageError& e) {
      throw UsageError(s.where("time_step") + ": [dem] time_step: " + e.what());
    }
  }
  return dc;
}

} // namespace hf::dem
