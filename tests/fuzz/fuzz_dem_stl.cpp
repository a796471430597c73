// The STL reader (models/dem/io/stl.hpp: binary and ASCII, the wall meshes of case files) on
// arbitrary bytes. A refusal must be a std::runtime_error naming the file.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "models/dem/io/stl.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // A tetrahedron, binary and ASCII, written by the writers the files are checked against.
  afsd::fuzz::write_seeds_if_asked([] {
    afsd::dem::TriangleMesh tet;
    tet.vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    std::vector<afsd::fuzz::Seed> seeds;
    for (const bool binary : {true, false}) {
      const auto path = afsd::fuzz::scratch_dir() / "seed.stl";
      if (binary) {
        afsd::dem::io::write_stl_binary(path.string(), tet, 1e3);
      } else {
        afsd::dem::io::write_stl_ascii(path.string(), tet, "tet", 1e3);
      }
      std::ifstream in(path, std::ios::binary);
      seeds.push_back({binary ? "tetrahedron-binary.stl" : "tetrahedron-ascii.stl",
                       std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {})});
    }
    return seeds;
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = afsd::fuzz::write_input("mesh.stl", data, size).string();
  try {
    const afsd::dem::TriangleMesh mesh = afsd::dem::io::read_stl(path, 1e-3);
    for (const auto& t : mesh.triangles) {
      for (const auto v : t) {
        if (v >= mesh.vertices_m.size()) std::abort();  // a triangle naming a vertex that is not there
      }
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path) == std::string::npos) std::abort();
  }
  return 0;
}
