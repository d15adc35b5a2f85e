// A broken bond, recorded when it breaks: what the fracture table and the event maps show.
#pragma once
#include <cstdint>

namespace hf::dem {

enum class FractureMode : std::uint8_t { Tensile, Shear };

inline const char* to_string(FractureMode m) {
  return m == FractureMode::Tensile ? "tensile" : "shear";
}

struct FractureEvent {
  double time;             // simulated time of the break
  double x, y;             // mid-point of the bond's gap
  std::int64_t id_i, id_j; // particle ids (Particles::id) of the two ends
  std::uint32_t i, j;      // particle indices at the time of the break
  FractureMode mode;       // which criterion broke it (Potyondy & Cundall 2004)
  double energy;           // stored energy released (axial + shear + bending)
  double normal_force;     // F_n at the break, compression positive
  double shear_force;      // F_s at the break
  double moment;           // M at the break
};

} // namespace hf::dem
