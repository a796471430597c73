#include "models/dem/io/stl.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace afsd::dem::io {

namespace {

class MeshBuilder {
 public:
  std::uint32_t vertex(const Vec3& v) {
    const std::array<double, 3> key{v.x, v.y, v.z};
    const auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    mesh_.vertices_m.push_back(v);
    const auto id = static_cast<std::uint32_t>(mesh_.vertices_m.size() - 1);
    index_.emplace(key, id);
    return id;
  }
  void triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
    mesh_.triangles.push_back({vertex(a), vertex(b), vertex(c)});
  }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  TriangleMesh mesh_;
  std::map<std::array<double, 3>, std::uint32_t> index_;
};

std::runtime_error stl_error(const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what);
}

Vec3 facet_normal(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
  const Vec3 n = cross(m.vertices_m[t[1]] - m.vertices_m[t[0]], m.vertices_m[t[2]] - m.vertices_m[t[0]]);
  const double len = norm(n);
  return len > 0.0 ? n * (1.0 / len) : Vec3{};
}

}  // namespace

TriangleMesh read_stl(const std::string& path, double scale_to_m) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw stl_error(path, "cannot open the file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  MeshBuilder b;
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50ull * count) {
      for (std::uint32_t k = 0; k < count; ++k) {
        const char* rec = bytes.data() + 84 + 50ull * k;
        Vec3 v[3];
        for (int c = 0; c < 3; ++c) {
          float f[3];
          std::memcpy(f, rec + 12 + 12 * c, 12);
          v[c] = Vec3{f[0], f[1], f[2]} * scale_to_m;
        }
        b.triangle(v[0], v[1], v[2]);
      }
      return b.take();
    }
  }
  std::istringstream text(bytes);
  std::string word;
  if (!(text >> word) || word != "solid") {
    throw stl_error(path, "neither binary STL (size does not match the triangle count) nor ASCII STL (no 'solid')");
  }
  std::vector<Vec3> corners;
  int line_facets = 0;
  while (text >> word) {
    if (word == "vertex") {
      double x, y, z;
      if (!(text >> x >> y >> z)) throw stl_error(path, "bad vertex in facet " + std::to_string(line_facets + 1));
      corners.push_back(Vec3{x, y, z} * scale_to_m);
    } else if (word == "endfacet") {
      ++line_facets;
      if (corners.size() != 3) {
        throw stl_error(path, "facet " + std::to_string(line_facets) + " has " + std::to_string(corners.size()) +
                                  " vertices, expected 3");
      }
      b.triangle(corners[0], corners[1], corners[2]);
      corners.clear();
    }
  }
  TriangleMesh mesh = b.take();
  if (mesh.triangles.empty()) throw stl_error(path, "no facets");
  return mesh;
}

void write_stl_binary(const std::string& path, const TriangleMesh& mesh, double scale_from_m) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw stl_error(path, "cannot write the file");
  char header[80] = {};
  std::snprintf(header, sizeof(header), "afsd-dem binary STL");
  out.write(header, 80);
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : mesh.triangles) {
    float rec[12];
    const Vec3 n = facet_normal(mesh, t);
    rec[0] = static_cast<float>(n.x);
    rec[1] = static_cast<float>(n.y);
    rec[2] = static_cast<float>(n.z);
    for (int c = 0; c < 3; ++c) {
      const Vec3 v = mesh.vertices_m[t[c]] * scale_from_m;
      rec[3 + 3 * c] = static_cast<float>(v.x);
      rec[4 + 3 * c] = static_cast<float>(v.y);
      rec[5 + 3 * c] = static_cast<float>(v.z);
    }
    out.write(reinterpret_cast<const char*>(rec), sizeof(rec));
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
  if (!out) throw stl_error(path, "write failed");
}

void write_stl_ascii(const std::string& path, const TriangleMesh& mesh, const std::string& solid_name,
                     double scale_from_m) {
  std::ofstream out(path);
  if (!out) throw stl_error(path, "cannot write the file");
  out.precision(17);
  out << "solid " << solid_name << "\n";
  for (const auto& t : mesh.triangles) {
    const Vec3 n = facet_normal(mesh, t);
    out << "  facet normal " << n.x << " " << n.y << " " << n.z << "\n    outer loop\n";
    for (int c = 0; c < 3; ++c) {
      const Vec3 v = mesh.vertices_m[t[c]] * scale_from_m;
      out << "      vertex " << v.x << " " << v.y << " " << v.z << "\n";
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << solid_name << "\n";
  if (!out) throw stl_error(path, "write failed");
}

TriangleMesh world_mesh(const Wall& wall, double extent_m, int segments) {
  MeshBuilder b;
  auto tri = [&](const Vec3& p, const Vec3& q, const Vec3& r) {
    b.triangle(wall.to_world(p), wall.to_world(q), wall.to_world(r));
  };
  auto frame = [](const Vec3& axis, Vec3& u, Vec3& v) {
    const Vec3 helper = std::abs(axis.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    u = normalized(cross(axis, helper));
    v = cross(axis, u);
  };
  if (const auto* pl = std::get_if<PlaneGeometry>(&wall.geometry())) {
    Vec3 u, v;
    frame(pl->normal, u, v);
    const Vec3 c = pl->point_m;
    const Vec3 p0 = c - u * extent_m - v * extent_m, p1 = c + u * extent_m - v * extent_m;
    const Vec3 p2 = c + u * extent_m + v * extent_m, p3 = c - u * extent_m + v * extent_m;
    tri(p0, p1, p2);
    tri(p0, p2, p3);
  } else if (const auto* cy = std::get_if<CylinderGeometry>(&wall.geometry())) {
    Vec3 u, v;
    frame(cy->axis, u, v);
    const double s0 = std::max(cy->axial_min_m, -extent_m), s1 = std::min(cy->axial_max_m, extent_m);
    for (int k = 0; k < segments; ++k) {
      const double a0 = 2.0 * kPi * k / segments, a1 = 2.0 * kPi * (k + 1) / segments;
      const Vec3 r0 = (u * std::cos(a0) + v * std::sin(a0)) * cy->radius_m;
      const Vec3 r1 = (u * std::cos(a1) + v * std::sin(a1)) * cy->radius_m;
      const Vec3 b0 = cy->axis_point_m + cy->axis * s0, t0 = cy->axis_point_m + cy->axis * s1;
      tri(b0 + r0, b0 + r1, t0 + r1);
      tri(b0 + r0, t0 + r1, t0 + r0);
    }
  } else {
    const auto& mesh = std::get<TriangleMesh>(wall.geometry());
    for (const auto& t : mesh.triangles) tri(mesh.vertices_m[t[0]], mesh.vertices_m[t[1]], mesh.vertices_m[t[2]]);
  }
  return b.take();
}

}  // namespace afsd::dem::io
