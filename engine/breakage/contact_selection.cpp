#include "breakage/contact_selection.hpp"

#include <array>
#include <utility>

namespace millkin::breakage {

namespace {
using dem::ContactKind;
const std::array<std::pair<std::string_view, ContactKind>, 4> kKinds = {{
    {"ball_particle", ContactKind::BallParticle},
    {"particle_particle", ContactKind::ParticleParticle},
    {"particle_plate", ContactKind::ParticlePlate},
    {"particle_wall", ContactKind::ParticleWall},
}};
}  // namespace

ContactSelection ContactSelection::all() {
  ContactSelection s = none();
  for (const auto& [name, kind] : kKinds) s.add(kind);
  return s;
}

bool ContactSelection::add(std::string_view name) {
  for (const auto& [known, kind] : kKinds)
    if (known == name) {
      add(kind);
      return true;
    }
  return false;
}

std::vector<std::string> ContactSelection::names() const {
  std::vector<std::string> out;
  for (const auto& [name, kind] : kKinds)
    if (counts(kind)) out.emplace_back(name);
  return out;
}

const std::vector<std::string>& ContactSelection::known_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& [name, kind] : kKinds) v.emplace_back(name);
    return v;
  }();
  return names;
}

}  // namespace millkin::breakage
