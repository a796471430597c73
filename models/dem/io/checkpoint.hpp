// Binary checkpoints: the complete engine state (particles, neighbour lists with contact history,
// wall poses and loads), so a restart continues bitwise identically with the same thread count.
// A checkpoint is restored into an engine built from the same case (materials, walls, time step);
// anything that does not match is an error that says what differs.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>

#include "models/dem/engine.hpp"

namespace afsd::dem::io {

inline constexpr std::uint32_t kCheckpointVersion = 2;

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void save_checkpoint(const Engine& engine, std::ostream& out);
void save_checkpoint(const Engine& engine, const std::string& path);
// `origin` names the source in error messages.
void load_checkpoint(Engine& engine, std::istream& in, const std::string& origin);
void load_checkpoint(Engine& engine, const std::string& path);

}  // namespace afsd::dem::io
