// Running a DEM case: standalone to its end time, or as the coupled "dem" participant that takes
// fluid forces and returns particle kinematics each window.
#pragma once
#include "dem_case.hpp"
#include "dem_output.hpp"
#include "hf/cp/kinematics_filter.hpp"
#include "hf/cp/participant.hpp"
#include <memory>

namespace hf::dem {

// Prints what the case derives (particles, bonds, critical step) for --check and the start of a
// run.
void print_derived(const DemCase& dc, std::ostream& out);

// Standalone: steps to [dem] end_time with output at the [output] interval. Returns the exit code.
int run_standalone(const CaseFile& c, bool check_only);

// Particle velocities at the start of a coupling window.
struct WindowStart {
  std::vector<double> vx, vy, omega;
};

class DemParticipant : public cp::Participant {
public:
  void configure(const cp::CaseText& text, cp::Message& reply) override;
  void set_steps(double dt, std::int64_t steps_per_window, std::int64_t windows,
                 double t0) override;
  bool owns_particles() const override { return true; }
  cp::ParticleSet particles() override;
  cp::Message step(const cp::Message& step) override;
  std::string output(std::uint64_t window, double t, std::int64_t index) override;
  void finish(const std::string& reason) override;

private:
  DemCase case_;
  std::unique_ptr<DemOutput> out_;
  std::string run_dir_, case_text_;
  std::int64_t steps_per_window_ = 0;
  std::vector<double> fluid_fx_, fluid_fy_, fluid_tq_;
  cp::Forces forces_;
  WindowStart starts_[2];
  cp::Kinematics kin_;
  // What of kin_ goes back when the orchestrator asks for the moved ones only (`send_moved`).
  cp::KinematicsFilter to_orchestrator_;
  cp::Kinematics initial_; // the state sent in STATIC
  bool filter_set_ = false;
};

} // namespace hf::dem
