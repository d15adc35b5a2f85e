// A 2-D DEM system: particles, contact law, bonds, walls; advances in time with velocity Verlet.
#pragma once
#include <cstdint>
#include <vector>

#include "hf/dem/bonds.hpp"
#include "hf/dem/contact_law.hpp"
#include "hf/dem/energy.hpp"
#include "hf/dem/fracture_events.hpp"
#include "hf/dem/integrator.hpp"
#include "hf/dem/particles.hpp"
#include "hf/dem/walls.hpp"

namespace hf::dem {

struct SimulationParams {
  double time_step = 0.0;     // 0: safety_factor times the critical step, fixed at the first step
  double safety_factor = 0.8; // a step above safety_factor * critical_time_step() is refused
  double local_damping = 0.0; // Cundall's alpha in [0, 1); 0 is undamped
  double skin = 0.0;          // Verlet skin; 0: 0.3 r_min
  std::int64_t energy_every = 0; // record an EnergySample every this many steps; 0: never
  void validate() const;
};

// Everything a run needs to go on exactly where it stopped (a checkpoint): plain data for the
// front-end to write and read back.
struct SystemState {
  Particles particles; // forces of the last step included
  ContactLaw law;
  SimulationParams params;
  std::vector<Bond> bonds;
  std::vector<ContactPair> pairs; // the Verlet list with its tangential history
  std::vector<Wall> walls;
  std::vector<std::vector<WallContact>> wall_contacts;
  std::vector<FractureEvent> events;
  std::vector<EnergySample> energy_history;
  std::vector<double> x_ref, y_ref, wall_ref_x, wall_ref_y; // positions at the last list build
  double skin = 0.0, dt = 0.0, time_base = 0.0;
  std::int64_t step = 0, step_base = 0;
  double dissipated = 0.0, released = 0.0, formed = 0.0, external_work = 0.0;
  bool forces_ready = false; // lists and forces are those of the present state
};

class System {
public:
  System(Particles particles, ContactLaw law, SimulationParams params = {});
  // Restarts from a checkpoint; continuing gives the same numbers as the uninterrupted run.
  explicit System(SystemState state);
  SystemState state() const;

  // Set-up. Bonds all pairs closer than gap_tolerance min(r_i, r_j); returns how many.
  std::size_t bond_close_pairs(const BondParams& params, double gap_tolerance);
  void set_bonds(std::vector<Bond> bonds);
  void add_wall(const Wall& wall);

  // Stable step from the present bonds, contacts and walls (see critical_step.hpp).
  double critical_time_step();
  // Throws UsageError if dt > safety_factor * critical_time_step(), naming both numbers.
  void set_time_step(double dt);
  double time_step();

  // Advances n steps; the fluid force and torque in particles() are held constant meanwhile.
  // Throws RunError if the state becomes non-finite.
  void step(std::int64_t n = 1);

  // To call after changing positions or fixities from outside: rebuilds the lists and recomputes
  // the forces before the next step (tangential springs keep their history). Radii and masses
  // are set-up data: contact constants derive from them when a pair first enters the list.
  void particles_changed() { dirty_ = true; }

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  const std::vector<Bond>& bonds() const { return bonds_; }
  // The Verlet list: candidate pairs (touching when d < r_i + r_j) with their tangential history.
  const std::vector<ContactPair>& contact_pairs() const { return pairs_; }
  std::vector<Wall>& walls() { return walls_; }
  const ContactLaw& contact_law() const { return law_; }
  const SimulationParams& params() const { return params_; }
  const std::vector<FractureEvent>& fracture_events() const { return events_; }
  const std::vector<EnergySample>& energy_history() const { return energy_history_; }
  std::int64_t broken_bonds() const { return static_cast<std::int64_t>(events_.size()); }
  double time() const { return time_base_ + static_cast<double>(step_ - step_base_) * dt_; }
  std::int64_t step_count() const { return step_; }
  std::size_t neighbor_rebuilds() const { return rebuilds_; }

  EnergyBudget energy() const;
  // Touching particle pairs and bonds per particle.
  double coordination_number() const;
  std::size_t touching_pairs() const;

private:
  void prepare();
  void rebuild_lists();
  // Forces at the present state; dt_increment is the time over which the tangential springs and
  // the dissipation tallies advance (0 when recomputing an unmoved state).
  void compute_forces(double dt_increment);

  Particles p_;
  ContactLaw law_;
  SimulationParams params_;
  std::vector<Bond> bonds_;
  std::vector<ContactPair> pairs_;
  std::vector<Wall> walls_;
  std::vector<std::vector<WallContact>> wall_contacts_;
  std::vector<FractureEvent> events_;
  std::vector<EnergySample> energy_history_;
  std::vector<std::uint64_t> keys_, bonded_keys_;
  std::vector<double> x_ref_, y_ref_;
  std::vector<double> wall_ref_x_, wall_ref_y_;
  double skin_ = 0.0;
  double dt_ = 0.0;
  double time_base_ = 0.0;
  std::int64_t step_ = 0, step_base_ = 0;
  std::size_t rebuilds_ = 0;
  bool dirty_ = true;
  bool pairs_sorted_ = true; // contact list in key order (broken bonds are appended)
  double dissipated_ = 0.0, released_ = 0.0, formed_ = 0.0, external_work_ = 0.0;
};

} // namespace hf::dem
