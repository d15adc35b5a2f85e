// A DEM case: the [dem] section and its tables, read through their schemas into a ready System.
#pragma once
#include "hf/case_file.hpp"
#include "hf/dem/simulation.hpp"
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace hf::dem {

// Particles whose velocity is prescribed (a grip pulling a sample); the series reports the force
// the sample exerts on them.
struct Grip {
  std::vector<std::uint32_t> particles;
};

struct DemCase {
  std::unique_ptr<System> system;
  double end_time = 0;
  std::array<double, 2> gravity{0, 0};
  std::int64_t series_every = 100; // steps between rows of the time series
  std::size_t bonds_made = 0;
  double bond_tensile_strength = 0;
  double density = 0;
  std::vector<Grip> grips;
};

// Reads [dem] of `c`; throws UsageError with the file, line and key for anything wrong.
DemCase read_dem_case(const CaseFile& c);

Schema dem_schema();
// [dem] and every table in it, for --keys.
std::vector<Schema> dem_schemas();

} // namespace hf::dem
