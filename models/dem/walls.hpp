// Walls: analytic planes and cylinders, and triangle meshes, each with a prescribed rigid motion
// (rotation about a fixed axis, translation, and a surface velocity for belts and moving base plates).
// Geometry is stored in the wall's reference pose; contact queries map the particle into that pose,
// so a turning screw mesh is never re-tessellated.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "models/dem/vec3.hpp"

namespace afsd::dem {

// One-sided infinite plane: particles live on the side the normal points to.
struct PlaneGeometry {
  Vec3 point_m;
  Vec3 normal;  // unit
};

// Zero-thickness tube of radius radius_m around the axis through axis_point_m, between the axial
// coordinates axial_min_m and axial_max_m (measured from axis_point_m along axis). Particles touch
// it from inside, from outside or at the rims; a funnel is a tube ending a gap above the base plate.
struct CylinderGeometry {
  Vec3 axis_point_m;
  Vec3 axis{0, 0, 1};  // unit
  double radius_m = 0.0;
  double axial_min_m = -1e30;
  double axial_max_m = 1e30;
};

struct TriangleMesh {
  std::vector<Vec3> vertices_m;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

enum class Feature : std::uint8_t { kFace, kEdge, kVertex };

struct ClosestPoint {
  Vec3 point;
  Feature feature;
};

// Closest point of triangle (a, b, c) to p, by the Voronoi regions of vertices, edges and face.
ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

struct WallMotion {
  Vec3 rotation_center_m;       // a point on the rotation axis (also the torque reference)
  Vec3 rotation_axis{0, 0, 1};  // unit
  double omega_rad_s = 0.0;     // right-handed about rotation_axis
  Vec3 velocity_m_s;            // translation of the whole wall
  Vec3 surface_velocity_m_s;    // tangential surface motion without moving the geometry
};

using WallGeometry = std::variant<PlaneGeometry, CylinderGeometry, TriangleMesh>;

class Wall {
 public:
  Wall(std::string name, WallGeometry geometry, WallMotion motion = {}, int material = 0);

  const std::string& name() const { return name_; }
  const WallGeometry& geometry() const { return geometry_; }
  int material() const { return material_; }
  std::size_t primitive_count() const;  // triangles of a mesh, 1 otherwise

  const WallMotion& motion() const { return motion_; }
  // Changing the motion keeps the pose reached so far (a screw changing speed does not jump).
  void set_motion(const WallMotion& motion) { motion_ = motion; }

  // Pose: world = rotation_center + offset + R (ref - rotation_center).
  double angle_rad() const { return angle_rad_; }
  const Vec3& offset_m() const { return offset_m_; }
  const Mat3& rotation() const { return rotation_; }
  Vec3 to_world(const Vec3& ref) const {
    return motion_.rotation_center_m + offset_m_ + rotation_ * (ref - motion_.rotation_center_m);
  }
  Vec3 to_reference(const Vec3& world) const {
    return motion_.rotation_center_m + transpose_times(rotation_, world - motion_.rotation_center_m - offset_m_);
  }
  Vec3 vector_to_world(const Vec3& ref) const { return rotation_ * ref; }
  // Velocity of the wall material at world point x (rigid motion plus surface velocity).
  Vec3 velocity_at(const Vec3& world) const {
    return motion_.velocity_m_s + motion_.surface_velocity_m_s +
           cross(motion_.rotation_axis * motion_.omega_rad_s, world - motion_.rotation_center_m - offset_m_);
  }
  Vec3 angular_velocity_rad_s() const { return motion_.rotation_axis * motion_.omega_rad_s; }

  // Advances the pose by one time step.
  void advance(double dt_s);
  // Largest displacement of any wall point within max_radius_m of the axis over one step: the
  // neighbour lists use it to decide when to rebuild.
  double step_displacement_m(double dt_s, double max_radius_m) const;
  void set_pose(double angle_rad, const Vec3& offset_m);

  // Force (N) and torque about the current rotation centre (N m) the particles exert on the wall,
  // accumulated over the steps since reset_load().
  const Vec3& force_n() const { return force_n_; }
  const Vec3& torque_nm() const { return torque_nm_; }
  // Those of the last step alone.
  const Vec3& step_force_n() const { return step_force_n_; }
  const Vec3& step_torque_nm() const { return step_torque_nm_; }
  std::uint64_t load_steps() const { return load_steps_; }
  void reset_load();
  void add_step_load(const Vec3& force_n, const Vec3& torque_nm);
  void restore_load(const Vec3& force_n, const Vec3& torque_nm, const Vec3& step_force_n, const Vec3& step_torque_nm,
                    std::uint64_t steps);

 private:
  std::string name_;
  WallGeometry geometry_;
  WallMotion motion_;
  int material_;
  double angle_rad_ = 0.0;
  Vec3 offset_m_;
  Mat3 rotation_;
  Vec3 force_n_, torque_nm_, step_force_n_, step_torque_nm_;
  std::uint64_t load_steps_ = 0;
};

}  // namespace afsd::dem
