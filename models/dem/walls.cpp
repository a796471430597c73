#include "models/dem/walls.hpp"

#include <algorithm>
#include <cmath>

namespace afsd::dem {

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Barycentric region tests (as in Ericson, Real-Time Collision Detection, 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, Feature::kVertex};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, Feature::kVertex};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + ab * (d1 / (d1 - d3)), Feature::kEdge};
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, Feature::kVertex};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + ac * (d2 / (d2 - d6)), Feature::kEdge};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return {b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), Feature::kEdge};
  }
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), Feature::kFace};
}

Wall::Wall(std::string name, WallGeometry geometry, WallMotion motion, int material)
    : name_(std::move(name)), geometry_(std::move(geometry)), motion_(motion), material_(material) {}

std::size_t Wall::primitive_count() const {
  if (const auto* mesh = std::get_if<TriangleMesh>(&geometry_)) return mesh->triangles.size();
  return 1;
}

void Wall::advance(double dt_s) {
  set_pose(angle_rad_ + motion_.omega_rad_s * dt_s, offset_m_ + motion_.velocity_m_s * dt_s);
}

void Wall::set_pose(double angle_rad, const Vec3& offset_m) {
  angle_rad_ = angle_rad;
  offset_m_ = offset_m;
  rotation_ = rotation_about(motion_.rotation_axis, angle_rad_);
}

double Wall::step_displacement_m(double dt_s, double max_radius_m) const {
  return (norm(motion_.velocity_m_s) + std::abs(motion_.omega_rad_s) * max_radius_m) * dt_s;
}

void Wall::reset_load() {
  force_n_ = {};
  torque_nm_ = {};
  load_steps_ = 0;
}

void Wall::add_step_load(const Vec3& force_n, const Vec3& torque_nm) {
  step_force_n_ = force_n;
  step_torque_nm_ = torque_nm;
  force_n_ += force_n;
  torque_nm_ += torque_nm;
  ++load_steps_;
}

void Wall::restore_load(const Vec3& force_n, const Vec3& torque_nm, const Vec3& step_force_n,
                        const Vec3& step_torque_nm, std::uint64_t steps) {
  force_n_ = force_n;
  torque_nm_ = torque_nm;
  step_force_n_ = step_force_n;
  step_torque_nm_ = step_torque_nm;
  load_steps_ = steps;
}

}  // namespace afsd::dem
