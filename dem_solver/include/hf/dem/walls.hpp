// Straight walls: fixed, moving at a prescribed velocity, or servo-controlled to hold a normal
// stress (confinement). A wall is an infinite line; particles on the side its normal points to.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "hf/dem/contact_law.hpp"
#include "hf/dem/particles.hpp"

namespace hf::dem {

enum class WallMode : std::uint8_t { Fixed, Velocity, Servo };

struct Wall {
  double px = 0.0, py = 0.0; // a point of the wall line
  double nx = 0.0, ny = 1.0; // unit normal towards the particles
  WallMode mode = WallMode::Fixed;
  double vx = 0.0, vy = 0.0; // velocity (Velocity mode); the servo sets it along the normal
  double kn = 0.0;           // normal stiffness; 0 takes the contact law's for an equal disc
  double friction = 0.0;     // Coulomb coefficient; 0 is frictionless
  // Servo: compressive normal stress (force per unit thickness per length of wall) to hold.
  double target_stress = 0.0;
  double length = 0.0;     // loaded length of the wall, to turn force into stress
  double servo_gain = 0.0; // normal speed per stress error; 0: automatic, 0.05 L / (sum kn dt)
  double max_speed = std::numeric_limits<double>::infinity();

  // Results of the last step.
  double force_x = 0.0, force_y = 0.0; // force of the particles on the wall
  double normal_stress = 0.0;          // compressive normal force / length (0 if length is 0)
  double shift_x = 0.0, shift_y = 0.0; // displacement since start

  void validate() const;
};

// A particle near a wall, with its constants and tangential history.
struct WallContact {
  std::uint32_t i;
  double kn, ks, cn;
  double xi;
  double fn;      // normal force of the last step, 0 when apart
  double vn_prev; // normal relative velocity of the last step, 0 when apart
};

// Candidate particles within skin of the wall, keeping the history of those already listed.
void build_wall_contacts(const Wall& w, const Particles& p, const ContactLaw& law, double skin,
                         std::vector<WallContact>& contacts);

// Adds wall forces into the particles, sets w.force_* and w.normal_stress. Returns the energy
// dissipated; `boundary_work` gains the work the moving wall did on the particles.
double add_wall_forces(Wall& w, std::vector<WallContact>& contacts, Particles& p, double dt,
                       double& boundary_work);

// Servo: sets the normal velocity from the stress error (the PFC servo law).
void update_servo(Wall& w, const std::vector<WallContact>& contacts, double dt);

double wall_contact_energy(const Wall& w, const std::vector<WallContact>& contacts,
                           const Particles& p);

} // namespace hf::dem
