#pragma once
// Which contact kinds stress a particle for breakage. Default: every kind that touches a particle
// (ball–particle, particle–particle, particle–plate, particle–wall); BallPlate never stresses one.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dem/contact_event.hpp"

namespace millkin::breakage {

class ContactSelection {
 public:
  static ContactSelection all();
  static ContactSelection none() { return ContactSelection(0u); }

  // Names: "ball_particle", "particle_particle", "particle_plate", "particle_wall".
  // Returns false (and leaves *this unchanged) on an unknown name.
  bool add(std::string_view name);
  void add(dem::ContactKind kind) { mask_ |= bit(kind); }
  bool counts(dem::ContactKind kind) const { return (mask_ & bit(kind)) != 0; }
  std::vector<std::string> names() const;

  static const std::vector<std::string>& known_names();

 private:
  explicit ContactSelection(std::uint32_t mask) : mask_(mask) {}
  static std::uint32_t bit(dem::ContactKind kind) { return 1u << static_cast<unsigned>(kind); }
  std::uint32_t mask_;
};

}  // namespace millkin::breakage
