// The afsd-dem case-file reader (models/dem/io/case_file.hpp) on arbitrary text; a case that loads
// has its engine built (walls, insertion) as `afsd-dem run` does before it steps. A refusal must be
// a ConfigError, or a std::runtime_error for a wall mesh file that cannot be read (its documented
// contract); a yaml-cpp exception escaping is a finding.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "models/dem/io/case_file.hpp"
#include "models/dem/io/stl.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

// Engines are built for cases with few particles: inserting millions is slow, not wrong.
constexpr std::size_t kMaxParticles = 200;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // A mesh beside the case, so `type: stl` walls can name one that exists.
  afsd::dem::TriangleMesh plate;
  plate.vertices_m = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}};
  plate.triangles = {{0, 1, 2}};
  afsd::dem::io::write_stl_binary((afsd::fuzz::scratch_dir() / "plate.stl").string(), plate);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = afsd::fuzz::write_input("case.yaml", data, size);
  try {
    const afsd::dem::io::Case c = afsd::dem::io::load_case(path.string());
    if (c.restart_path.empty() && (!c.insertion || c.insertion->request.count <= kMaxParticles)) {
      (void)afsd::dem::io::build_engine(c, 1);
    }
  } catch (const afsd::config::ConfigError&) {
  } catch (const YAML::Exception& e) {
    std::fprintf(stderr, "yaml-cpp exception escaped the case reader: %s\n", e.what());
    std::abort();
  } catch (const std::runtime_error&) {  // the mesh file (read_stl)
  }
  return 0;
}
