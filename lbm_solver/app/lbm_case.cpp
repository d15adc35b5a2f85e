#include "lbm_case.hpp"
#include "hf/errors.hpp"
#include "hf/h5_read.hpp"
#include "hf/memory_limit.hpp"
#include "hf/number_text.hpp"
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace hf::lbm {
namespace {

const char* const kSides[] = {"left", "right", "bottom", "top"};

Schema side_schema(const std::string& side) {
  Schema s;
  s.name = "lbm." + side;
  s.params = {
      Param::text("kind",
                  "periodic, wall (halfway bounce-back), velocity (inlet) or pressure (constant)",
                  {"periodic", "wall", "velocity", "pressure"})
          .def("\"periodic\""),
      Param::reals("velocity", "velocity",
                   "wall or inlet velocity [ux, uy] (peak value if parabolic)", 2)
          .def("[0.0, 0.0]"),
      Param::text("profile", "inlet profile", {"uniform", "parabolic"}).def("\"uniform\""),
      Param::real("pressure", "pressure", "gauge pressure of a pressure side").def("0.0"),
  };
  return s;
}

Schema disc_schema() {
  Schema s;
  s.name = "lbm.disc";
  s.params = {Param::reals("x", "length", "centre [x, y]", 2),
              Param::real("r", "length", "radius").above(0),
              Param::reals("v", "velocity", "velocity [vx, vy]", 2).def("[0.0, 0.0]"),
              Param::real("omega", "1/time", "angular velocity, counter-clockwise").def("0.0"),
              Param::text("motion",
                          "fixed (stays, its velocity drives the fluid) or moving (advances)",
                          {"fixed", "moving"})
                  .def("\"fixed\""),
              Param::boolean("inverse", "the fluid is inside the circle").def("false")};
  return s;
}

Schema injection_schema() {
  Schema s;
  s.name = "lbm.injection";
  s.params = {
      Param::text("mode",
                  "pressure_ramp (rate in pressure/time up to ceiling) or mass_rate (mass/time)",
                  {"pressure_ramp", "mass_rate"}),
      Param::reals("center", "length", "centre of the source region [x, y]", 2),
      Param::real("radius", "length", "radius of the source region").above(0),
      Param::real("rate", "pressure/time or mass/time", "pressure rise or mass per unit time")
          .at_least(0),
      Param::real("ceiling", "pressure", "gauge pressure where the ramp stops")
          .def("0.0")
          .at_least(0),
  };
  return s;
}

// "[x0, x1] x [y0, y1]", the domain in model units.
std::string domain_text(const LbmCase& lc, double width, double height) {
  return "[" + number_text(lc.x0) + ", " + number_text(lc.x0 + width) + "] x [" +
         number_text(lc.y0) + ", " + number_text(lc.y0 + height) + "]";
}

} // namespace

Schema lbm_schema() {
  Schema s;
  s.name = "lbm";
  s.params = {
      Param::integer("nx", "lattice nodes along x").at_least(2),
      Param::integer("ny", "lattice nodes along y").at_least(2),
      Param::real("dx", "length", "lattice spacing").above(0),
      Param::reals("origin", "length", "lower-left corner of the lattice [x0, y0]", 2)
          .def("[0.0, 0.0]"),
      Param::real("rho", "mass/area", "fluid density").def("1.0").above(0),
      Param::real("nu", "length^2/time", "kinematic viscosity").above(0),
      Param::real("tau", "1", "relaxation time (give tau or dt); > 1/2").def("0.0").at_least(0),
      Param::real("dt", "time", "time step (give tau or dt)").def("0.0").at_least(0),
      Param::text("collision", "collision operator", {"bgk", "trt"}).def("\"trt\""),
      Param::real("magic", "1", "TRT magic parameter Lambda").def("0.1875").above(0),
      Param::text("precision", "population storage", {"double", "float"}).def("\"double\""),
      Param::integer("threads", "OpenMP threads; 0 for the default").def("0").at_least(0),
      Param::real("velocity", "velocity", "characteristic velocity, for Mach and Reynolds")
          .def("0.0")
          .at_least(0),
      Param::real("length", "length", "characteristic length, for Reynolds").def("0.0").at_least(0),
      Param::real("mach_limit", "1",
                  "refuse a case whose characteristic lattice Mach number exceeds this")
          .def("0.1")
          .above(0)
          .at_most(0.5),
      Param::real("max_mach", "1", "stop a run where any node exceeds this lattice Mach number")
          .def("0.3")
          .above(0)
          .at_most(1),
      Param::real("tau_min", "1", "refuse tau below this").def("0.51").above(0.5),
      Param::reals("gravity", "acceleration", "body acceleration of the fluid [gx, gy]", 2)
          .def("[0.0, 0.0]"),
      Param::reals("initial_velocity", "velocity", "initial fluid velocity [ux, uy]", 2)
          .def("[0.0, 0.0]"),
      Param::text("initial_profile",
                  "uniform: initial_velocity everywhere; parabolic: its peak on a "
                  "parabola between bottom and top (a channel started developed)",
                  {"uniform", "parabolic"})
          .def("\"uniform\""),
      Param::real("taylor_green", "velocity",
                  "amplitude U of an initial Taylor-Green vortex filling the domain; 0 for none")
          .def("0.0")
          .at_least(0),
      Param::boolean("interpolated_walls",
                     "Yu et al. 2003 curved walls; false for staircase bounce-back")
          .def("true"),
      Param::boolean("skip_closed_pores",
                     "leave out fluid at rest that no source, open side or moving wall reaches "
                     "until a connection opens (it then starts again at rest); for the pores of "
                     "a bonded rock, whose grains barely move: a disc free to move in a closed "
                     "box must keep it false")
          .def("false"),
      Param::boolean("compact_steps",
                     "step only the fluid nodes, in one list, while the geometry stays put and "
                     "at most half the lattice is fluid (porous media from a solid mask or fixed "
                     "discs); the same results bit for bit")
          .def("true"),
      Param::real("pore_wake", "1",
                  "lattice spacings a disc beside a closed pore may move (net, since the pores "
                  "were found or it last woke those beside it) before they wake and the "
                  "lattice takes over")
          .def("0.01")
          .above(0)
          .at_most(0.5),
      Param::text("solid_mask", "HDF5 file:/dataset of (ny, nx) values, nonzero solid").def("\"\""),
      Param::real("end_time", "time",
                  "simulated time of a standalone run; it ends with the first step that reaches it")
          .def("0.0")
          .at_least(0),
      Param::integer("series_every", "steps between rows of the force and health series")
          .def("100")
          .at_least(1),
  };
  s.tables = {"left", "right", "bottom", "top", "injection"};
  s.table_arrays = {"disc"};
  return s;
}

std::vector<Schema> lbm_schemas() {
  return {lbm_schema(), side_schema("<side>"), injection_schema(), disc_schema()};
}

LbmCase read_lbm_case(const CaseFile& c) {
  const Section s = c.section("lbm", lbm_schema());
  LbmCase lc;
  ModelUnits mu;
  mu.dx = s.real("dx");
  mu.tau = s.real("tau");
  mu.dt = s.real("dt");
  if ((mu.tau > 0) == (mu.dt > 0)) s.fail("tau", "or dt: give exactly one of them");
  // 0 is "not given" (the schema's default), so a case with tau can switch to dt by --set.
  if (mu.tau != 0.0 && !(mu.tau > 0.5))
    s.fail("tau", "= " + number_text(mu.tau) + " must be above 1/2");
  mu.nu = s.real("nu");
  mu.rho = s.real("rho");
  mu.velocity = s.real("velocity");
  mu.length = s.real("length");
  mu.mach_max = s.real("mach_limit");
  mu.tau_min = s.real("tau_min");
  try {
    lc.units = std::make_unique<UnitConverter>(mu);
  } catch (const UsageError& e) {
    throw UsageError(s.where(mu.tau > 0 ? "tau" : "dt") + ": [lbm] " + e.what());
  }
  const UnitConverter& u = *lc.units;

  LatticeParams& p = lc.params;
  p.nx = int(s.integer("nx"));
  p.ny = int(s.integer("ny"));
  p.collision = s.text("collision") == "bgk" ? Collision::Bgk : Collision::Trt;
  p.tau = u.tau();
  p.magic = s.real("magic");
  p.max_mach = s.real("max_mach");
  p.interpolated_walls = s.flag("interpolated_walls");
  p.skip_closed = s.flag("skip_closed_pores");
  p.pore_wake = s.real("pore_wake");
  p.compact_steps = s.flag("compact_steps");
  p.threads = int(s.integer("threads"));
  const auto g = s.reals("gravity");
  // Guo forcing takes a force per unit volume: rho0 times the lattice acceleration.
  p.body_force = {p.rho0 * u.acceleration_to_lattice(g[0]),
                  p.rho0 * u.acceleration_to_lattice(g[1])};
  lc.single_precision = s.text("precision") == "float";
  const double node_bytes =
      lc.single_precision ? Lattice<float>::bytes_per_node() : Lattice<double>::bytes_per_node();
  const std::string short_of =
      memory_shortfall(node_bytes * (double(p.nx) + 2) * (double(p.ny) + 2));
  if (!short_of.empty())
    s.fail("nx", "= " + std::to_string(p.nx) + " by ny = " + std::to_string(p.ny) +
                     ": the lattice's arrays alone need " + short_of);
  const auto origin = s.reals("origin");
  lc.x0 = origin[0], lc.y0 = origin[1];
  lc.end_time = s.real("end_time");
  lc.series_every = s.integer("series_every");
  // A speed the lattice cannot carry is refused here, as a side's is (Lattice::set_boundary):
  // past max_mach the first step stopped with a NaN density.
  auto require_subsonic = [&](const Section& sec, const std::string& key, double lattice_speed) {
    const double mach = d2q9::mach_number(lattice_speed);
    if (mach < p.max_mach) return;
    std::ostringstream m;
    m << "gives a lattice Mach number of " << mach << ", past max_mach = " << p.max_mach
      << ": lower it, or the time step";
    sec.fail(key, m.str());
  };
  const auto v0 = s.reals("initial_velocity");
  lc.initial_velocity = {u.velocity_to_lattice(v0[0]), u.velocity_to_lattice(v0[1])};
  require_subsonic(s, "initial_velocity",
                   std::hypot(lc.initial_velocity[0], lc.initial_velocity[1]));
  lc.parabolic_start = s.text("initial_profile") == "parabolic";
  lc.taylor_green = u.velocity_to_lattice(s.real("taylor_green"));
  require_subsonic(s, "taylor_green", lc.taylor_green); // the vortex's fastest speed

  for (int k = 0; k < 4; ++k) {
    const Section b = s.table(kSides[k], side_schema(kSides[k]));
    SideBoundary& sb = lc.sides[k];
    const std::string kind = b.text("kind");
    sb.kind = kind == "periodic"   ? BoundaryKind::Periodic
              : kind == "wall"     ? BoundaryKind::Wall
              : kind == "velocity" ? BoundaryKind::Velocity
                                   : BoundaryKind::Pressure;
    const auto v = b.reals("velocity");
    sb.velocity = {u.velocity_to_lattice(v[0]), u.velocity_to_lattice(v[1])};
    sb.profile = b.text("profile") == "parabolic" ? Profile::Parabolic : Profile::Uniform;
    sb.rho = p.rho0 + u.pressure_to_lattice(b.real("pressure")) / d2q9::cs2;
    // What the lattice would refuse when the run starts (Lattice::set_boundary), refused here with
    // its place, so that --check does too.
    if (sb.kind == BoundaryKind::Periodic) continue;
    require_subsonic(b, "velocity", std::hypot(sb.velocity[0], sb.velocity[1]));
    if (sb.kind == BoundaryKind::Pressure && !(sb.rho > 0.0))
      b.fail("pressure", "= " + number_text(b.real("pressure")) +
                             " leaves the fluid no density: a gauge pressure must be above " +
                             number_text(-u.pressure_to_model(d2q9::cs2 * p.rho0)));
  }
  for (int k = 0; k < 4; k += 2)
    if ((lc.sides[k].kind == BoundaryKind::Periodic) !=
        (lc.sides[k + 1].kind == BoundaryKind::Periodic))
      throw UsageError(s.where(kSides[k]) + ": [lbm] " + kSides[k] + " and " + kSides[k + 1] +
                       " must both be periodic or neither");

  const double width = p.nx * u.dx(), height = p.ny * u.dx();
  for (const Section& d : s.table_array("disc", disc_schema())) {
    const auto x = d.reals("x"), v = d.reals("v");
    const double r = d.real("r");
    const bool inverse = d.flag("inverse");
    // A disc touching an edge is inside: allow round-off.
    const double tol = 1e-9 * (width + height);
    // Beside periodic sides a disc may reach across them, but its centre lies in the domain.
    if (x[0] < lc.x0 - tol || x[0] > lc.x0 + width + tol || x[1] < lc.y0 - tol ||
        x[1] > lc.y0 + height + tol)
      d.fail("x", "puts the disc's centre outside the domain " + domain_text(lc, width, height));
    if (!inverse &&
        (x[0] - r < lc.x0 - tol || x[0] + r > lc.x0 + width + tol || x[1] - r < lc.y0 - tol ||
         x[1] + r > lc.y0 + height + tol) &&
        !(lc.sides[0].kind == BoundaryKind::Periodic || lc.sides[2].kind == BoundaryKind::Periodic))
      d.fail("x", "puts the disc (radius " + number_text(r) + ") outside the domain " +
                      domain_text(lc, width, height));
    Disc disc;
    disc.x = lc.to_lattice_x(x[0]);
    disc.y = lc.to_lattice_y(x[1]);
    disc.vx = u.velocity_to_lattice(v[0]);
    disc.vy = u.velocity_to_lattice(v[1]);
    disc.omega = d.real("omega") * u.dt();
    disc.radius = r / u.dx();
    disc.inverse = inverse;
    disc.motion = d.text("motion") == "moving" ? Motion::Moving : Motion::Fixed;
    // Its surface's fastest point: the centre's speed and the spin's at the rim.
    require_subsonic(d, std::abs(disc.omega) > 0.0 ? "omega" : "v",
                     std::hypot(disc.vx, disc.vy) + std::abs(disc.omega) * disc.radius);
    lc.discs.push_back(disc);
  }

  if (s.has_table("injection")) {
    const Section in = s.table("injection", injection_schema());
    const auto ctr = in.reals("center");
    Injection& j = lc.injection;
    j.x = lc.to_lattice_x(ctr[0]);
    j.y = lc.to_lattice_y(ctr[1]);
    j.radius = in.real("radius") / u.dx();
    if (!(j.x >= 0 && j.x <= p.nx && j.y >= 0 && j.y <= p.ny))
      in.fail("center", "lies outside the domain " + domain_text(lc, width, height));
    // The region is the nodes within radius of the centre (set_injection): the nearest node
    // centre, at (i + 1/2, j + 1/2), must be one of them.
    const double ni = std::clamp(std::floor(j.x), 0.0, double(p.nx - 1)) + 0.5;
    const double nj = std::clamp(std::floor(j.y), 0.0, double(p.ny - 1)) + 0.5;
    if (std::hypot(ni - j.x, nj - j.y) > j.radius) {
      std::ostringstream m;
      m << "= " << in.real("radius") << " holds no lattice node (dx = " << u.dx()
        << "): give at least " << std::hypot(ni - j.x, nj - j.y) * u.dx();
      in.fail("radius", m.str());
    }
    if (in.text("mode") == "pressure_ramp") {
      j.mode = InjectionMode::PressureRamp;
      j.rate = u.pressure_to_lattice(in.real("rate") * u.dt());
      j.ceiling = d2q9::cs2 * p.rho0 + u.pressure_to_lattice(in.real("ceiling"));
      if (!(in.real("ceiling") > 0)) in.fail("ceiling", "must be positive for a pressure ramp");
    } else {
      j.mode = InjectionMode::MassRate;
      j.rate = in.real("rate") * u.dt() / (mu.rho * u.dx() * u.dx());
    }
  }

  const std::string mask = s.text("solid_mask");
  if (!mask.empty()) {
    const auto colon = mask.rfind(':');
    if (colon == std::string::npos) s.fail("solid_mask", "must be FILE:/DATASET");
    std::filesystem::path file(mask.substr(0, colon));
    if (file.is_relative()) file = std::filesystem::path(c.name()).parent_path() / file;
    // The shape before the values: a mask of another lattice may be far too large to read.
    bool shape_refused = false;
    H5Array a;
    try {
      a = read_h5_array(
          file.string(), mask.substr(colon + 1), [&](const std::vector<std::size_t>& d) {
            if (d.size() == 2 && d[0] == std::size_t(p.ny) && d[1] == std::size_t(p.nx)) return;
            shape_refused = true;
            s.fail("solid_mask", "must be a (ny, nx) = (" + std::to_string(p.ny) + ", " +
                                     std::to_string(p.nx) + ") array");
          });
    } catch (const UsageError& e) {
      if (shape_refused) throw;
      s.fail("solid_mask", std::string("= \"") + mask + "\": " + e.what()); // with its place
    }
    lc.solid.resize(a.values.size());
    for (std::size_t k = 0; k < a.values.size(); ++k) lc.solid[k] = a.values[k] != 0;
  }
  return lc;
}

template <typename T> void set_initial_state(Lattice<T>& lat, const LbmCase& lc) {
  lat.set_equilibrium(lc.params.rho0, lc.initial_velocity[0], lc.initial_velocity[1]);
  const int nx = lc.params.nx, ny = lc.params.ny;
  for (int j = 0; j < ny && (lc.parabolic_start || lc.taylor_green > 0); ++j)
    for (int i = 0; i < nx; ++i) {
      if (lat.kind(i, j) != NodeKind::Fluid) continue;
      const double x = i + 0.5, y = j + 0.5;
      if (lc.parabolic_start) {
        const double shape = 4.0 * y * (ny - y) / (double(ny) * ny);
        lat.set_node_equilibrium(i, j, lc.params.rho0, shape * lc.initial_velocity[0],
                                 shape * lc.initial_velocity[1]);
      } else {
        // REFERENCES.md: u = -U cos kx sin ky, v = U sin kx cos ky, p = -rho U^2 / 4 (cos 2kx + cos
        // 2ky).
        const double kx = 2 * M_PI / nx, ky = 2 * M_PI / ny, U = lc.taylor_green;
        const double p = -U * U / 4 * (std::cos(2 * kx * x) + std::cos(2 * ky * y));
        lat.set_node_equilibrium(i, j, lc.params.rho0 + p / d2q9::cs2,
                                 -U * std::cos(kx * x) * std::sin(ky * y),
                                 U * std::sin(kx * x) * std::cos(ky * y));
      }
    }
}

template <typename T> std::unique_ptr<Lattice<T>> build_lattice(const LbmCase& lc) {
  auto lat = std::make_unique<Lattice<T>>(lc.params);
  const Side sides[] = {Side::Left, Side::Right, Side::Bottom, Side::Top};
  for (int k = 0; k < 4; ++k)
    if (lc.sides[k].kind != BoundaryKind::Periodic) lat->set_boundary(sides[k], lc.sides[k]);
  for (int j = 0; j < lc.params.ny && !lc.solid.empty(); ++j)
    for (int i = 0; i < lc.params.nx; ++i)
      if (lc.solid[std::size_t(j) * lc.params.nx + i]) lat->set_solid(i, j, true);
  for (const Disc& d : lc.discs) lat->add_disc(d);
  set_initial_state(*lat, lc);
  // The ramp starts from the region's pressure when it is set: after the initial state.
  if (lc.injection.mode != InjectionMode::None) lat->set_injection(lc.injection);
  return lat;
}

template void set_initial_state<float>(Lattice<float>&, const LbmCase&);
template void set_initial_state<double>(Lattice<double>&, const LbmCase&);
template std::unique_ptr<Lattice<float>> build_lattice<float>(const LbmCase&);
template std::unique_ptr<Lattice<double>> build_lattice<double>(const LbmCase&);

} // namespace hf::lbm
