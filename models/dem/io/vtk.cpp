#include "models/dem/io/vtk.hpp"

#include <fstream>
#include <stdexcept>
#include <vector>

namespace afsd::dem::io {

void write_particles_vtk(const std::string& path, const Engine& engine) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the file");
  std::vector<std::size_t> live;
  for (std::size_t i = 0; i < engine.size(); ++i) {
    if (!engine.removed(i)) live.push_back(i);
  }
  out.precision(9);
  out << "# vtk DataFile Version 3.0\nafsd-dem particles t=" << engine.time_s() << " s\nASCII\nDATASET POLYDATA\n";
  out << "POINTS " << live.size() << " double\n";
  for (auto i : live) {
    const Vec3 p = engine.position_m(i);
    out << p.x << " " << p.y << " " << p.z << "\n";
  }
  out << "VERTICES " << live.size() << " " << 2 * live.size() << "\n";
  for (std::size_t k = 0; k < live.size(); ++k) out << "1 " << k << "\n";
  out << "POINT_DATA " << live.size() << "\n";
  out << "SCALARS radius_m double 1\nLOOKUP_TABLE default\n";
  for (auto i : live) out << engine.radius_m(i) << "\n";
  out << "SCALARS id unsigned_long 1\nLOOKUP_TABLE default\n";
  for (auto i : live) out << engine.id(i) << "\n";
  auto vectors = [&](const char* name, auto get) {
    out << "VECTORS " << name << " double\n";
    for (auto i : live) {
      const Vec3 v = get(i);
      out << v.x << " " << v.y << " " << v.z << "\n";
    }
  };
  vectors("velocity_m_s", [&](std::size_t i) { return engine.velocity_m_s(i); });
  vectors("angular_velocity_rad_s", [&](std::size_t i) { return engine.angular_velocity_rad_s(i); });
  vectors("force_n", [&](std::size_t i) { return engine.force_n(i); });
  if (!out) throw std::runtime_error(path + ": write failed");
}

void write_mesh_vtk(const std::string& path, const TriangleMesh& mesh) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the file");
  out.precision(9);
  out << "# vtk DataFile Version 3.0\nafsd-dem wall\nASCII\nDATASET POLYDATA\n";
  out << "POINTS " << mesh.vertices_m.size() << " double\n";
  for (const auto& v : mesh.vertices_m) out << v.x << " " << v.y << " " << v.z << "\n";
  out << "POLYGONS " << mesh.triangles.size() << " " << 4 * mesh.triangles.size() << "\n";
  for (const auto& t : mesh.triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace afsd::dem::io
