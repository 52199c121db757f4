#pragma once
// Where one impact's collision energy went under an energy accounting (method.md §4.1): Σ_c E_c and
// the parts the particles, the ball, the plate and the walls were given. With the compliance or equal
// partition the parts add up to Σ_c E_c to round-off; whole_pair shows its double count as an excess.
//
// Contacts already touching before the ball reaches the bed (a settled bed is full of them) start with
// v_n ≈ 0 and count for almost nothing under normal_kinetic, however hard the ball then loads them;
// their share of the elastic work and of the dissipated energy says how much of the bed's loading that
// definition misses.
#include <cstddef>

#include <nlohmann/json.hpp>

#include "breakage/collision_energy.hpp"
#include "dem/contact_event.hpp"

namespace millkin::breakage {

struct EnergyBalance {
  double collision_energy = 0.0;  // J, Σ_c E_c over every event
  double particles = 0.0, ball = 0.0, plate = 0.0, walls = 0.0;  // J attributed to each kind of body
  // Events of contacts formed before the ball's first touch of a particle, and their shares (0–1) of
  // Σ E_c, of Σ elastic work at maximum overlap and of Σ dissipated energy over all events.
  double pre_existing_events = 0.0;
  double pre_existing_collision_share = 0.0;
  double pre_existing_elastic_work_share = 0.0;
  double pre_existing_dissipated_share = 0.0;

  double attributed() const { return particles + ball + plate + walls; }
};

EnergyBalance energy_balance(const dem::ImpactRecord& record, const EnergyAccounting& accounting);

// {"collision_energy_J", "attributed_energy_J": {particles, ball, plate, walls}, "attributed_over_collision",
//  "pre_existing_contacts": {events, collision_energy_share, elastic_work_share, dissipated_share}}
nlohmann::json to_json(const EnergyBalance& b);

// The mean balance over a bed's impacts (every field averaged).
class EnergyBalanceMean {
 public:
  void add(const EnergyBalance& b);
  EnergyBalance mean() const;
  std::size_t impacts() const { return n_; }

 private:
  EnergyBalance sum_;
  std::size_t n_ = 0;
};

}  // namespace millkin::breakage
