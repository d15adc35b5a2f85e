// An LBM case: the [lbm] section in model units, read through its schema and converted to the
// lattice units the library works in.
#pragma once
#include "hf/case_file.hpp"
#include "hf/lbm/lattice.hpp"
#include "hf/lbm/units.hpp"
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hf::lbm {

struct LbmCase {
  LatticeParams params;
  std::unique_ptr<UnitConverter> units;
  std::array<SideBoundary, 4> sides;
  std::vector<Disc> discs;                      // lattice units
  Injection injection;                          // lattice units
  std::vector<std::uint8_t> solid;              // nx * ny, i fastest; empty for none
  std::array<double, 2> initial_velocity{0, 0}; // lattice units
  bool parabolic_start = false;                 // initial_velocity is the peak of a channel profile
  double taylor_green = 0;                      // initial vortex amplitude, lattice units
  double x0 = 0, y0 = 0;                        // model position of the domain's lower-left corner
  double end_time = 0;
  std::int64_t series_every = 100;
  bool single_precision = false;

  // Model coordinates to lattice coordinates (node (i, j) sits at (i + 1/2, j + 1/2)).
  double to_lattice_x(double x) const { return (x - x0) / units->dx(); }
  double to_lattice_y(double y) const { return (y - y0) / units->dx(); }
  // Gauge pressure in model units from a lattice density.
  double gauge_pressure(double rho) const {
    return units->pressure_to_model(d2q9::cs2 * (rho - params.rho0));
  }
};

Schema lbm_schema();
// [lbm] and every table in it, for --keys (a side's table stands for all four).
std::vector<Schema> lbm_schemas();
LbmCase read_lbm_case(const CaseFile& c);
// Applies boundaries, mask, discs and injection to a new lattice and sets the initial state.
template <typename T> std::unique_ptr<Lattice<T>> build_lattice(const LbmCase& lc);
// Equilibrium at the case's initial flow on every fluid node.
template <typename T> void set_initial_state(Lattice<T>& lat, const LbmCase& lc);

} // namespace hf::lbm
