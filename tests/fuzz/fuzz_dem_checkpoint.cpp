// The afsd-dem checkpoint reader (models/dem/io/checkpoint.hpp) on arbitrary bytes, restoring into
// an engine of the case the seed was written from (two walls, a few particles) with that case's
// particle bounds; an engine that restores is stepped, as `afsd-dem run` does after a restart. A
// refusal must be a CheckpointError;
// the reader promises that a damaged file cannot make the engine index out of bounds.
#include <cstdint>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "models/dem/engine.hpp"
#include "models/dem/io/checkpoint.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace afsd::dem;

std::unique_ptr<Engine> case_engine() {
  EngineConfig config;
  config.dt_s = 1e-6;
  auto e = std::make_unique<Engine>(config);
  e->add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  e->add_wall(Wall("tube", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, 2e-3}));
  return e;
}

// The seeds' particles (0.45 mm, in the tube of 2 mm radius above the floor), as the feeder cache
// bounds its beds by the case (models/dem/io/feeder_cache.hpp).
io::ParticleBounds case_bounds() {
  io::ParticleBounds b;
  b.min_radius_m = 0.4e-3;
  b.max_radius_m = 0.5e-3;
  b.domain_min_m = {-2e-3, -2e-3, -1e-3};
  b.domain_max_m = {2e-3, 2e-3, 10e-3};
  return b;
}

std::string checkpoint_of(const Engine& e) {
  std::ostringstream out;
  io::save_checkpoint(e, out);
  return out.str();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // The case with no particles, and with six settling in the tube (contacts with each other and
  // with both walls, so the neighbour and wall lists and their histories are filled).
  afsd::fuzz::write_seeds_if_asked([] {
    auto empty = case_engine();
    auto bed = case_engine();
    for (int i = 0; i < 6; ++i) {
      bed->add_particle({{(i % 2) * 0.9e-3 - 0.45e-3, 0, 0.45e-3 + i * 0.8e-3}, {}, {}, 0.45e-3, 0});
    }
    bed->run(200);
    auto bytes = [](const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); };
    return std::vector<afsd::fuzz::Seed>{{"empty", bytes(checkpoint_of(*empty))},
                                         {"six-particles", bytes(checkpoint_of(*bed))}};
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto e = case_engine();
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    io::load_checkpoint(*e, in, "fuzz.bin", case_bounds());
  } catch (const io::CheckpointError&) {
    return 0;
  }
  // A checkpoint that loads may still hold a state that overflows in the first steps (a velocity of
  // 1e300 m/s): the engine refuses it with its documented error naming the particle
  // (NonFiniteStateError), which is the answer wanted, not a crash.
  try {
    e->run(2);
  } catch (const NonFiniteStateError&) {}
  return 0;
}
