// Which particles' state goes on towards the LBM each window: every particle that felt the fluid
// in the last LBM window, and any other that has moved by more than a tolerance since its state
// last went. A particle that borders no fluid then costs nothing on the wire, and the LBM's
// picture of it is never further than the tolerance from the DEM's. The DEM uses it for its
// RESULT (PROTOCOL.md, `send_moved`), the orchestrator for the LBM's STEP.
#pragma once
#include "typed.hpp"

#include <cstdint>
#include <vector>

namespace hf::cp {

// Copies the particles of `part` into `full`, which holds every particle (particle i in row i);
// false, with `full` unchanged, if an index in `part` is out of range.
bool merge_into(const Kinematics& part, Kinematics& full);

class KinematicsFilter {
public:
  // `initial`: the state the LBM has (the STATIC set); `limit`: the distance, in model units, a
  // particle that felt no fluid may move before its state is sent again; 0 sends every particle.
  void reset(const Kinematics& initial, double limit);
  // The particles in the LBM's last RESULT felt the fluid.
  void felt(const Forces& forces);
  // The subset of `all` to send this window; what it returns holds until the next call.
  const Kinematics& select(const Kinematics& all);

private:
  double limit2_ = 0;
  std::vector<double> sent_x_;     // position last sent, per particle
  std::vector<std::uint8_t> felt_; // felt the fluid in the last LBM window
  Kinematics out_;
};

} // namespace hf::cp
