#include "models/dem/io/case_file.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>

#include "models/dem/io/stl.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace afsd::dem::io {

namespace {

using config::Range;
using config::YamlMap;

constexpr double kMm = 1e-3;

Vec3 vec3(YamlMap& m, const std::string& key, double scale = 1.0) {
  const std::string text = m.text(key);
  std::istringstream in(text);
  Vec3 v;
  std::string rest;
  if (!(in >> v.x >> v.y >> v.z) || (in >> rest)) {
    throw m.error(key, "'" + text + "' is not three numbers 'x y z'");
  }
  return v * scale;
}

Vec3 unit_vec3(YamlMap& m, const std::string& key) {
  const Vec3 v = vec3(m, key);
  if (!(norm(v) > 0.0)) throw m.error(key, "must not be the zero vector");
  return normalized(v);
}

double optional_number(YamlMap& m, const std::string& key, const Range& range, double fallback) {
  return m.has(key) ? m.number(key, range) : fallback;
}

Material read_material(YamlMap m) {
  Material mat;
  mat.density_kg_m3 = optional_number(m, "density_kg_m3", {1.0, 30000.0, "kg/m^3"}, mat.density_kg_m3);
  mat.youngs_modulus_pa = optional_number(m, "youngs_modulus_pa", {1e3, 1e13, "Pa"}, mat.youngs_modulus_pa);
  mat.poisson_ratio = optional_number(m, "poisson_ratio", {0.0, 0.5}, mat.poisson_ratio);
  mat.friction = optional_number(m, "friction", {0.0, 10.0}, mat.friction);
  mat.restitution = optional_number(m, "restitution", {0.0, 1.0, "", true}, mat.restitution);
  mat.rolling_friction = optional_number(m, "rolling_friction", {0.0, 10.0}, mat.rolling_friction);
  mat.rolling_stiffness_prefactor =
      optional_number(m, "rolling_stiffness_prefactor", {0.0, 100.0}, mat.rolling_stiffness_prefactor);
  mat.rolling_damping_ratio = optional_number(m, "rolling_damping_ratio", {0.0, 10.0}, mat.rolling_damping_ratio);
  m.finish();
  return mat;
}

WallMotion read_motion(YamlMap m) {
  WallMotion mo;
  if (m.has("center_mm")) mo.rotation_center_m = vec3(m, "center_mm", kMm);
  if (m.has("axis")) mo.rotation_axis = unit_vec3(m, "axis");
  mo.omega_rad_s = optional_number(m, "rpm", {-10000.0, 10000.0, "rpm"}, 0.0) * 2.0 * kPi / 60.0;
  if (m.has("velocity_mm_s")) mo.velocity_m_s = vec3(m, "velocity_mm_s", kMm);
  if (m.has("surface_velocity_mm_s")) mo.surface_velocity_m_s = vec3(m, "surface_velocity_mm_s", kMm);
  m.finish();
  return mo;
}

CylinderRegion read_region(YamlMap& m) {
  CylinderRegion r;
  r.base_center_m = vec3(m, "base_center_mm", kMm);
  r.axis = unit_vec3(m, "axis");
  r.radius_m = m.number("radius_mm", {0.0, 1e4, "mm", true}) * kMm;
  r.height_m = m.number("height_mm", {0.0, 1e4, "mm", true}) * kMm;
  return r;
}

// Keys of a mapping in file order: YamlMap reads keys it is asked for, but wall and probe names are
// whatever the file uses.
std::vector<std::string> keys_of(const std::string& path, const std::string& section) {
  std::vector<std::string> keys;
  for (const auto& entry : YAML::LoadFile(path)[section]) keys.push_back(entry.first.Scalar());
  return keys;
}

Wall read_wall(const std::string& name, YamlMap m, const std::filesystem::path& case_dir) {
  const std::string type = m.choice("type", {"plane", "cylinder", "stl"});
  WallGeometry geometry;
  if (type == "plane") {
    geometry = PlaneGeometry{vec3(m, "point_mm", kMm), unit_vec3(m, "normal")};
  } else if (type == "cylinder") {
    CylinderGeometry cy;
    cy.axis_point_m = vec3(m, "point_mm", kMm);
    cy.axis = unit_vec3(m, "axis");
    cy.radius_m = m.number("radius_mm", {0.0, 1e4, "mm", true}) * kMm;
    cy.axial_min_m = optional_number(m, "axial_min_mm", {-1e6, 1e6, "mm"}, -1e30 / kMm) * kMm;
    cy.axial_max_m = optional_number(m, "axial_max_mm", {-1e6, 1e6, "mm"}, 1e30 / kMm) * kMm;
    if (cy.axial_max_m <= cy.axial_min_m) throw m.error("axial_max_mm", "must be greater than axial_min_mm");
    geometry = cy;
  } else {
    const std::filesystem::path file = case_dir / m.text("file");
    geometry = read_stl(file.string(), m.number("unit_m", {1e-9, 1e3, "m", true}));
  }
  const WallMotion motion = m.has("motion") ? read_motion(m.map("motion")) : WallMotion{};
  m.finish();
  return Wall(name, geometry, motion, 0);
}

}  // namespace

Case load_case(const std::string& path) {
  YamlMap root = YamlMap::load_file(path);
  Case c;
  c.path = path;
  const std::filesystem::path case_dir = std::filesystem::path(path).parent_path();
  c.duration_s = root.number("duration_s", {0.0, 1e4, "s", true});

  if (root.has("material")) c.engine.materials = {read_material(root.map("material"))};
  if (root.has("engine")) {
    YamlMap e = root.map("engine");
    if (e.has("dt_s")) c.engine.dt_s = e.number("dt_s", {0.0, 1e-2, "s", true});
    c.engine.rayleigh_fraction = optional_number(e, "rayleigh_fraction", {0.0, 1.0, "", true}, 0.2);
    c.engine.skin_m = optional_number(e, "skin_mm", {0.0, 100.0, "mm", true}, 0.1) * kMm;
    if (e.has("gravity_m_s2")) c.engine.gravity_m_s2 = vec3(e, "gravity_m_s2");
    e.finish();
  }

  if (root.has("particles")) {
    YamlMap p = root.map("particles");
    const std::string sizes = p.choice("sizes", {"powder_a", "mono"});
    if (sizes == "mono") {
      c.sizes = SizeDistribution::mono(p.number("diameter_mm", {0.0, 100.0, "mm", true}) * kMm);
    } else {
      c.sizes = SizeDistribution::powder_a();
    }
    if (p.has("insert")) {
      YamlMap in = p.map("insert");
      CaseInsertion ins;
      ins.region = read_region(in);
      if (in.has("count") == in.has("mass_g")) throw in.error("count", "give exactly one of count and mass_g");
      if (in.has("count")) {
        ins.request.count = static_cast<std::size_t>(in.integer("count", 1, 10000000));
      } else {
        ins.request.mass_kg = in.number("mass_g", {0.0, 1e6, "g", true}) * 1e-3;
      }
      if (in.has("velocity_mm_s")) ins.request.velocity_m_s = vec3(in, "velocity_mm_s", kMm);
      ins.seed = static_cast<std::uint64_t>(in.has("seed") ? in.integer("seed", 0, 0x7fffffffffffffffL) : 1);
      in.finish();
      c.insertion = ins;
    }
    p.finish();
    c.engine.min_particle_radius_m = 0.5 * c.sizes->min_diameter_m();
  }
  if (c.engine.dt_s <= 0.0 && !(c.engine.min_particle_radius_m > 0.0)) {
    throw root.error("particles", "missing section: without particles there is no Rayleigh time; give engine.dt_s");
  }

  if (root.has("walls")) {
    YamlMap walls = root.map("walls");
    for (const auto& name : keys_of(path, "walls")) c.walls.push_back(read_wall(name, walls.map(name), case_dir));
    walls.finish();
  }
  if (root.has("probes")) {
    YamlMap probes = root.map("probes");
    for (const auto& name : keys_of(path, "probes")) {
      YamlMap p = probes.map(name);
      c.probes.push_back({name, read_region(p)});
      p.finish();
    }
    probes.finish();
  }

  if (root.has("output")) {
    YamlMap o = root.map("output");
    c.output_directory = o.text("directory");
    c.vtk_every_s = optional_number(o, "vtk_every_s", {0.0, 1e4, "s"}, 0.0);
    c.csv_every_s = optional_number(o, "csv_every_s", {0.0, 1e4, "s"}, 0.0);
    c.write_checkpoint = o.has("checkpoint") ? o.boolean("checkpoint") : false;
    o.finish();
  }
  if (root.has("restart")) c.restart_path = (case_dir / root.text("restart")).string();
  root.finish();
  return c;
}

std::unique_ptr<Engine> build_engine(const Case& c, int threads) {
  EngineConfig cfg = c.engine;
  cfg.threads = threads;
  auto e = std::make_unique<Engine>(cfg);
  for (const auto& w : c.walls) e->add_wall(w);
  if (c.restart_path.empty() && c.insertion && c.sizes) {
    Rng rng(c.insertion->seed);
    insert_random(*e, c.insertion->region, *c.sizes, c.insertion->request, rng);
  }
  return e;
}

}  // namespace afsd::dem::io
