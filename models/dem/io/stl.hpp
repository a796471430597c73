// STL files (binary and ASCII) for wall meshes, and tessellations of analytic walls for output.
#pragma once

#include <string>

#include "models/dem/walls.hpp"

namespace afsd::dem::io {

// Reads binary or ASCII STL (told apart by the binary size rule); coordinates are multiplied by
// scale_to_m (1e-3 for a file in millimetres). Identical vertices are merged. Throws
// std::runtime_error naming the file and what is wrong.
TriangleMesh read_stl(const std::string& path, double scale_to_m);
void write_stl_binary(const std::string& path, const TriangleMesh& mesh, double scale_from_m = 1.0);
void write_stl_ascii(const std::string& path, const TriangleMesh& mesh, const std::string& solid_name,
                     double scale_from_m = 1.0);

// The wall's surface in its current pose as triangles; planes become a square of half-width
// extent_m around their point, unbounded cylinders a tube of that half-length.
TriangleMesh world_mesh(const Wall& wall, double extent_m, int segments = 64);

}  // namespace afsd::dem::io
