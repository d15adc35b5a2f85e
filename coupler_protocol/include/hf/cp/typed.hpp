// Typed views of the messages that carry arrays (PROTOCOL.md section 6). Vectors of two components
// are interleaved (x0, y0, x1, y1, ...), as they travel.
#pragma once
#include "hf/cp/message.hpp"
#include <cstdint>
#include <string>
#include <vector>

namespace hf::cp {

struct Hello {
  std::string role, name, version, capabilities;
};
Message to_message(const Hello& h);
Hello hello_from(const Message& m);

// The particle set, sent once by the DEM and forwarded to the LBM.
struct ParticleSet {
  std::vector<std::uint64_t> id;
  std::vector<double> radius, x, v, omega;
  std::size_t size() const { return id.size(); }
};
Message to_message(const ParticleSet& p, const std::string& reason = "initial");
ParticleSet particle_set_from(const Message& m);

// Particle state: orchestrator to LBM in STEP, DEM to orchestrator in RESULT.
struct Kinematics {
  std::vector<std::uint32_t> index;
  std::vector<double> x, v, omega;
  std::size_t size() const { return index.size(); }
};
Message to_message(const Kinematics& k, MessageType type, std::uint64_t window);
Kinematics kinematics_from(const Message& m);
void kinematics_from(const Message& m, Kinematics& into);

// Fluid force and torque per particle: LBM to orchestrator in RESULT, orchestrator to DEM in STEP.
// `drag` (optional, empty when absent): per particle the translational and rotational coefficients
// of the fluid's instantaneous response to the particle's motion (PROTOCOL.md section 6).
struct Forces {
  std::vector<std::uint32_t> index;
  std::vector<double> force, torque, drag;
  std::size_t size() const { return index.size(); }
};
Message to_message(const Forces& f, MessageType type, std::uint64_t window);
Forces forces_from(const Message& m);
void forces_from(const Message& m, Forces& into);

// A value no physical state has (NaN, infinite; a negative drag): the message at fault, refused
// by a solver where the message is known (PROTOCOL.md section 9), not met steps later as an
// instability it would blame on its own time step. The decoders above carry any value, as the
// transport must. `label`: the message's (STEP, STATIC, ...).
void require_state(const std::string& label, const ParticleSet& p);
void require_state(const std::string& label, const Kinematics& k);
void require_state(const std::string& label, const Forces& f);

} // namespace hf::cp
