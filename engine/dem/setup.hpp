#pragma once
// Turning a Scene and a set of bed particles into the simulation's state and configuration.
#include <cstdint>
#include <vector>

#include "dem/particles.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"

namespace millkin::dem {

// Positions and sizes of a bed (settled or not), by particle.
struct BedParticles {
  std::vector<double> x, y, z, radius;  // m
  std::vector<std::int32_t> klass;
  std::size_t size() const { return x.size(); }
  double top() const;                   // highest particle surface, m
};

Particles make_particles(const Scene& scene, const BedParticles& bed);

// The bed reordered along a Morton (Z-order) curve of cells `cell` wide, so that particles close in space
// are close in memory: the pair loop then reads its partners from cache. Indices of an ImpactRecord refer
// to this order.
BedParticles spatially_sorted(const BedParticles& bed, double cell);
SimulationConfig make_simulation_config(const Scene& scene, double dt, bool record_events);

}  // namespace millkin::dem
