// Legacy VTK files that ParaView opens: particle snapshots (points with radius, velocity, angular
// velocity, force, id) and wall meshes.
#pragma once

#include <string>

#include "models/dem/engine.hpp"

namespace afsd::dem::io {

void write_particles_vtk(const std::string& path, const Engine& engine);
void write_mesh_vtk(const std::string& path, const TriangleMesh& mesh);

}  // namespace afsd::dem::io
