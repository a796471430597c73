// VTK files that ParaView opens: particle snapshots (points with radius, id, velocity, angular
// velocity, force) and wall meshes, as legacy .vtk files or as XML UnstructuredGrid (.vtu) files in a
// time series indexed by a .pvd file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "models/dem/engine.hpp"

namespace afsd::dem::io {

void write_particles_vtk(const std::string& path, const Engine& engine);
void write_mesh_vtk(const std::string& path, const TriangleMesh& mesh);

// ASCII XML UnstructuredGrid: the particles as vertex cells with the same arrays as the .vtk file,
// the mesh as triangle cells. Throws std::runtime_error naming the file when it cannot be written.
void write_particles_vtu(const std::string& path, const Engine& engine);
void write_mesh_vtu(const std::string& path, const TriangleMesh& mesh);

// A ParaView time series in one folder: per snapshot the particles and every wall in its pose at that
// moment (the screw turned to its angle) as .vtu files, and STEM.pvd listing them with timestep = the
// snapshot's simulated time, one part per dataset (part 0 the particles, part k wall k-1). A wall
// that has not moved since its last file is listed again instead of written again. The index is
// rewritten after each snapshot (beside it, then renamed), so a run stopped half-way leaves a series
// ParaView opens.
class PvdSeries {
 public:
  // wall_extent_m: half-width of the patch drawn for an unbounded plane or tube (world_mesh).
  PvdSeries(std::filesystem::path dir, std::string stem, double wall_extent_m);
  void write(const Engine& engine, double time_s);
  std::filesystem::path index_path() const { return dir_ / (stem_ + ".pvd"); }
  std::size_t snapshots() const { return snapshots_; }

 private:
  struct DataSet {
    double time_s;
    std::size_t part;
    std::string name, file;
  };
  struct WallFile {
    double angle_rad;
    Vec3 offset_m;
    std::string file;
  };
  void write_index() const;

  std::filesystem::path dir_;
  std::string stem_;
  double wall_extent_m_;
  std::size_t snapshots_ = 0;
  std::vector<DataSet> datasets_;
  std::vector<WallFile> wall_files_;  // by wall index: the last file written
};

}  // namespace afsd::dem::io
