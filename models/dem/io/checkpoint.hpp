// Binary checkpoints: the complete engine state (particles, neighbour lists with contact history,
// wall poses and loads), so a restart continues bitwise identically with the same thread count.
// A checkpoint is restored into an engine built from the same case (materials, walls, time step);
// anything that does not match is an error that says what differs.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <stdexcept>
#include <string>

#include "models/dem/engine.hpp"

namespace afsd::dem::io {

inline constexpr std::uint32_t kCheckpointVersion = 2;

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What the particles of a checkpoint may be for the case it is restored into: radii within its size
// distribution, centres inside its domain (a box, m). Every particle is also checked for a finite
// position, velocity and angular velocity, a finite radius > 0 and a finite density > 0 (its mass
// over its volume), whatever the bounds.
struct ParticleBounds {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double min_radius_m = 0.0;
  double max_radius_m = kInf;
  Vec3 domain_min_m{-kInf, -kInf, -kInf};
  Vec3 domain_max_m{kInf, kInf, kInf};
};

void save_checkpoint(const Engine& engine, std::ostream& out);
void save_checkpoint(const Engine& engine, const std::string& path);
// `origin` names the source in error messages. A particle that breaks a rule of ParticleBounds is
// refused with a CheckpointError naming its index and field ("particle 17: radius ...").
void load_checkpoint(Engine& engine, std::istream& in, const std::string& origin, const ParticleBounds& bounds = {});
void load_checkpoint(Engine& engine, const std::string& path, const ParticleBounds& bounds = {});

}  // namespace afsd::dem::io
