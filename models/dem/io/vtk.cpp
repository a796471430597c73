#include "models/dem/io/vtk.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "models/dem/io/stl.hpp"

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

namespace {

// The XML file's frame around one piece; `body` writes Points, Cells and PointData.
template <typename Body>
void write_vtu(const std::string& path, std::size_t points, std::size_t cells, Body body) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the file");
  out.precision(9);
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "<UnstructuredGrid>\n<Piece NumberOfPoints=\""
      << points << "\" NumberOfCells=\"" << cells << "\">\n";
  body(out);
  out << "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

template <typename Get>
void vector_array(std::ostream& out, const char* name, std::size_t n, Get get) {
  out << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 v = get(k);
    out << v.x << " " << v.y << " " << v.z << "\n";
  }
  out << "</DataArray>\n";
}

// Cells of `corners` points each, numbered in order, of VTK cell type `type` (1 vertex, 5 triangle).
template <typename Connectivity>
void cells(std::ostream& out, std::size_t count, int corners, int type, Connectivity connectivity) {
  out << "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < count; ++c) connectivity(c);
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t c = 1; c <= count; ++c) out << c * static_cast<std::size_t>(corners) << "\n";
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < count; ++c) out << type << "\n";
  out << "</DataArray>\n</Cells>\n";
}

// Wall names come from case files: as an XML attribute value they are escaped.
std::string xml_attribute(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

}  // namespace

void write_particles_vtu(const std::string& path, const Engine& engine) {
  std::vector<std::size_t> live;
  for (std::size_t i = 0; i < engine.size(); ++i) {
    if (!engine.removed(i)) live.push_back(i);
  }
  const std::size_t n = live.size();
  write_vtu(path, n, n, [&](std::ostream& out) {
    out << "<Points>\n";
    vector_array(out, "position_m", n, [&](std::size_t k) { return engine.position_m(live[k]); });
    out << "</Points>\n";
    cells(out, n, 1, 1, [&](std::size_t c) { out << c << "\n"; });
    out << "<PointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n"
           "<DataArray type=\"Float64\" Name=\"radius_m\" format=\"ascii\">\n";
    for (auto i : live) out << engine.radius_m(i) << "\n";
    out << "</DataArray>\n<DataArray type=\"UInt64\" Name=\"id\" format=\"ascii\">\n";
    for (auto i : live) out << engine.id(i) << "\n";
    out << "</DataArray>\n";
    vector_array(out, "velocity_m_s", n, [&](std::size_t k) { return engine.velocity_m_s(live[k]); });
    vector_array(out, "angular_velocity_rad_s", n,
                 [&](std::size_t k) { return engine.angular_velocity_rad_s(live[k]); });
    vector_array(out, "force_n", n, [&](std::size_t k) { return engine.force_n(live[k]); });
    out << "</PointData>\n";
  });
}

void write_mesh_vtu(const std::string& path, const TriangleMesh& mesh) {
  write_vtu(path, mesh.vertices_m.size(), mesh.triangles.size(), [&](std::ostream& out) {
    out << "<Points>\n";
    vector_array(out, "position_m", mesh.vertices_m.size(), [&](std::size_t k) { return mesh.vertices_m[k]; });
    out << "</Points>\n";
    cells(out, mesh.triangles.size(), 3, 5, [&](std::size_t c) {
      const auto& t = mesh.triangles[c];
      out << t[0] << " " << t[1] << " " << t[2] << "\n";
    });
  });
}

PvdSeries::PvdSeries(std::filesystem::path dir, std::string stem, double wall_extent_m)
    : dir_(std::move(dir)), stem_(std::move(stem)), wall_extent_m_(wall_extent_m) {
  std::filesystem::create_directories(dir_);
}

void PvdSeries::write(const Engine& engine, double time_s) {
  char number[32];
  std::snprintf(number, sizeof(number), "_%05zu.vtu", snapshots_);
  const std::string particles = stem_ + "_particles" + number;
  write_particles_vtu((dir_ / particles).string(), engine);
  datasets_.push_back({time_s, 0, "particles", particles});
  wall_files_.resize(engine.wall_count());
  for (std::size_t w = 0; w < engine.wall_count(); ++w) {
    const Wall& wall = engine.wall(w);
    WallFile& last = wall_files_[w];
    if (last.file.empty() || last.angle_rad != wall.angle_rad() || norm(last.offset_m - wall.offset_m()) != 0.0) {
      last = {wall.angle_rad(), wall.offset_m(), stem_ + "_wall_" + wall.name() + number};
      write_mesh_vtu((dir_ / last.file).string(), world_mesh(wall, wall_extent_m_));
    }
    datasets_.push_back({time_s, w + 1, wall.name(), last.file});
  }
  ++snapshots_;
  write_index();
}

void PvdSeries::write_index() const {
  const std::filesystem::path index = index_path();
  const std::filesystem::path tmp = index.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write the file");
    out.precision(17);  // the times read back exactly
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "<Collection>\n";
    for (const auto& d : datasets_) {
      out << "<DataSet timestep=\"" << d.time_s << "\" part=\"" << d.part << "\" name=\"" << xml_attribute(d.name)
          << "\" file=\"" << xml_attribute(d.file) << "\"/>\n";
    }
    out << "</Collection>\n</VTKFile>\n";
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, index);
}

}  // namespace afsd::dem::io
