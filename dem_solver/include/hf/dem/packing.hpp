// Dense random polydisperse disc packings in a rectangle, with an optional circular hole. Plain
// arrays in and out: the caller writes them to a file or builds Particles from them.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace hf::dem {

struct PackingParams {
  double width = 0.0, height = 0.0; // the rectangle [0, width] x [0, height]
  double r_min = 0.0, r_max = 0.0;  // radii in [r_min, r_max]
  // Radii offered to the gaps are drawn with number density proportional to r^-size_exponent;
  // a gap too small for the draw takes the largest disc that fits, so the final distribution is
  // richer in small discs than the draw.
  double size_exponent = 0.0;
  double hole_x = 0.0, hole_y = 0.0, hole_radius = 0.0; // hole_radius 0: no hole
  std::uint64_t seed = 1;
  // The fill stops after this many consecutive random points that could take no disc (a point
  // beyond the reach of two obstacles, in room the fill has not grown into yet, does not count).
  int max_failures = 3000;
  // Pairs with a gap below this times the smaller radius count as touching (coordination).
  double contact_tolerance = 1e-6;
  // What no packing can be made from: the parameter at fault and why, or an empty name.
  struct Fault {
    std::string name, why;
  };
  Fault fault() const;
  void validate() const; // UsageError "packing: NAME WHY" at a fault
};

struct Packing {
  std::vector<double> x, y, r; // sorted by rows of cells, for memory locality
  double porosity = 0.0;       // 1 - disc area / (rectangle - hole) area
  double coordination = 0.0;   // 2 touching pairs / discs
};

// The reference paper's rock (REFERENCES.md, the seed's scene): a square of side 60.5
// (1210 lattice spacings of 0.05 = r_min / 2), radii 0.1 to 1 drawn with size_exponent 0.55, and a
// central hole of radius 5 (the boundary 6 hole radii from its centre). Seeds 1-5 give 7265-7427
// discs, porosity about 0.088. borehole_rock_params(25, 2) is the small case: about 1270 discs.
PackingParams borehole_rock_params(double side = 60.5, double hole_radius = 5.0,
                                   std::uint64_t seed = 1);

// Constructive (geometric) fill: a random point and a radius draw; among the positions touching
// two of the obstacles nearest the point (discs, the hole, the sides), the closest valid one takes
// the largest disc up to the draw that fits there without overlap. The fill ends after
// max_failures points in a row found no room. Every disc touches two obstacles when placed. The
// same params (seed included) give the same packing: the generator is its own (xoshiro256**), not
// an implementation-defined standard distribution.
Packing generate_packing(const PackingParams& params);

// Equal touching discs on a triangular lattice: nx per row, ny rows, lower-left disc at (r, r).
Packing triangular_lattice(int nx, int ny, double r);

// The discs lying wholly inside the circle (cx, cy, radius): a Brazilian disc from a rectangle.
Packing crop_to_circle(const Packing& packing, double cx, double cy, double radius,
                       double contact_tolerance = 1e-6);

// Porosity and coordination of given discs in a rectangle with an optional hole.
void packing_statistics(Packing& packing, double width, double height, double hole_radius,
                        double contact_tolerance);

} // namespace hf::dem
