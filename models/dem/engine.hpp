// The DEM engine: spheres, walls, Hertz-Mindlin + EPSD contacts (contact.hpp), velocity-Verlet time
// integration, linked cells with a Verlet skin, structure-of-arrays storage, threads.
//
// Reproducibility: the particle rows are split among threads by a fixed rule computed at each
// neighbour-list rebuild from the state alone; each thread adds its pair forces into its own buffer
// and the buffers are summed in thread order. So a run is bitwise repeatable for a given initial
// state and thread count, and a restart from a checkpoint continues bitwise identically.
//
// Particle indices are valid until the next step, insertion or removal (rebuilds re-sort the
// particles by cell); ids are stable for a particle's lifetime.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

#include "models/dem/contact.hpp"
#include "models/dem/material.hpp"
#include "models/dem/thread_pool.hpp"
#include "models/dem/vec3.hpp"
#include "models/dem/walls.hpp"

namespace afsd::dem {

// Engine::run stops with this when a particle's state is no longer a number (a time step too large
// for the stiffness, a force that overflowed, a damaged checkpoint): the message names the particle.
class NonFiniteStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EngineConfig {
  std::vector<Material> materials{table2_material()};
  Vec3 gravity_m_s2{0.0, 0.0, -9.81};
  // Either a fixed time step, or (dt_s = 0) rayleigh_fraction of the Rayleigh time of the smallest
  // particle, min_particle_radius_m, in the softest material.
  double dt_s = 0.0;
  double rayleigh_fraction = 0.2;
  double min_particle_radius_m = 0.0;
  double skin_m = 0.1e-3;  // Verlet skin; lists are rebuilt when anything moved half of it
  int threads = 1;
};

struct ParticleState {
  Vec3 position_m, velocity_m_s, angular_velocity_rad_s;
  double radius_m = 0.0;
  int material = 0;
};

class Engine {
 public:
  explicit Engine(EngineConfig config);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // --- set-up -------------------------------------------------------------------------------
  // Throws std::invalid_argument for a bad material, a bad vertex index or a zero-area triangle.
  std::size_t add_wall(Wall wall);
  std::size_t wall_count() const { return walls_.size(); }
  Wall& wall(std::size_t i) { return walls_[i]; }
  const Wall& wall(std::size_t i) const { return walls_[i]; }

  // Adds a particle (it joins the neighbour lists at the next step); returns its id. Throws
  // std::invalid_argument for a radius, position or velocity that is not finite (or radius <= 0).
  std::uint64_t add_particle(const ParticleState& p);
  // Removes every particle for which pred(index) is true (before the next step); returns how many
  // and their mass. This is how outflow is counted and taken out.
  struct Removed {
    std::size_t count = 0;
    double mass_kg = 0.0;
  };
  Removed remove_particles_if(const std::function<bool(std::size_t index)>& pred);

  // --- running ------------------------------------------------------------------------------
  // Throws std::runtime_error naming the particle when one's state is no longer finite; the engine
  // is not to be run on after that.
  void run(std::uint64_t steps);
  double dt_s() const { return dt_s_; }
  double rayleigh_time_s() const { return rayleigh_time_s_; }
  double time_s() const { return static_cast<double>(step_) * dt_s_; }
  std::uint64_t step_count() const { return step_; }
  int threads() const { return pool_->size(); }

  // --- particles (index in [0, size())) -------------------------------------------------------
  std::size_t size() const { return x_.size(); }
  Vec3 position_m(std::size_t i) const { return {x_[i], y_[i], z_[i]}; }
  Vec3 velocity_m_s(std::size_t i) const { return {vx_[i], vy_[i], vz_[i]}; }
  Vec3 angular_velocity_rad_s(std::size_t i) const { return {wx_[i], wy_[i], wz_[i]}; }
  Vec3 force_n(std::size_t i) const { return {fx_[i], fy_[i], fz_[i]}; }
  double radius_m(std::size_t i) const { return r_[i]; }
  double mass_kg(std::size_t i) const { return m_[i]; }
  int material(std::size_t i) const { return mat_[i]; }
  std::uint64_t id(std::size_t i) const { return id_[i]; }
  bool removed(std::size_t i) const { return removed_[i] != 0; }

  // --- diagnostics ----------------------------------------------------------------------------
  double kinetic_energy_j() const;                                  // translational + rotational
  std::size_t particle_contacts() const { return pair_contacts_; }  // at the last step
  std::size_t wall_contacts() const { return wall_contacts_; }
  // Particle-particle contacts per particle, 2 C / N.
  double mean_coordination() const;
  // The largest elastic normal force (Eq. 4) any contact presses on each particle with, N, by index
  // (0 for a removed or untouched particle): how the feeder case counts the particles carrying more
  // than 2 N (the paper's Fig. 11). From the neighbour and wall lists of the last step, so call it
  // between run() and the next insertion or removal; throws std::logic_error otherwise.
  std::vector<double> max_contact_normal_force_n() const;
  std::uint64_t rebuilds() const { return rebuilds_; }
  std::size_t neighbour_pairs() const { return nb_j_.size(); }
  // Heap bytes held by particle, neighbour and contact-history storage.
  std::size_t memory_bytes() const;
  const EngineConfig& config() const { return config_; }
  const PairCoefficients& coefficients(int material_a, int material_b) const {
    return coeffs_[static_cast<std::size_t>(material_a) * config_.materials.size() +
                   static_cast<std::size_t>(material_b)];
  }

 private:
  friend struct CheckpointAccess;

  struct WallEntry {
    std::uint32_t wall;
    std::uint32_t primitive;
  };
  struct ThreadScratch {
    std::vector<double> fx, fy, fz, tx, ty, tz;  // force buffers (thread 0 uses the main arrays)
    std::vector<Vec3> wall_force, wall_torque;
    double max_disp2 = 0.0;
    std::size_t pair_contacts = 0, wall_contacts = 0;
  };

  // The lists of the last rebuild, by the particle order before the re-sort: where the new lists
  // find the contact history of the pairs and wall contacts they keep.
  struct PreviousLists {
    std::vector<std::uint32_t> nb_offset, nb_j, wc_offset;
    std::vector<ContactHistory> nb_hist, wc_hist;
    std::vector<std::uint8_t> nb_active, wc_active;
    std::vector<WallEntry> wc_entry;
  };
  // The linked cells of a rebuild over the live particles' bounding box; cell c holds the sorted
  // particles [cell_start[c], cell_start[c + 1]).
  struct CellGrid {
    Vec3 lo;                // corner of cell 0
    double inv_cell = 0.0;  // 1 / cell edge, 1/m
    double r_max_m = 0.0;   // largest live radius
    int nx = 0, ny = 0, nz = 0;
    std::vector<std::uint32_t> cell_start;
    std::size_t cells() const { return static_cast<std::size_t>(nx) * ny * nz; }
    std::size_t cell_of(double x_m, double y_m, double z_m) const;  // positions outside go to the edge cells
  };
  // Mesh triangles per cell, CSR like the cells: cell c holds entry[start[c], start[c + 1]).
  struct TriangleBins {
    std::vector<std::uint32_t> start;
    std::vector<WallEntry> entry;
  };

  // New neighbour and wall lists when something moved half the skin or particles came or went, in
  // the steps below (in this order).
  void rebuild();
  // Moves the current lists out, so that the new ones can carry their contact history over.
  PreviousLists take_previous_lists();
  // Drops removed particles and sorts the rest by cell, so that neighbours are near in memory;
  // old_of_new[new index] = old index.
  CellGrid sort_by_cell(std::vector<std::uint32_t>& old_of_new);
  // The half pair list within radii plus skin, with per-pair constants and the carried-over history.
  void build_pair_list(const CellGrid& grid, const std::vector<std::uint32_t>& old_of_new,
                       const PreviousLists& previous);
  // Mesh triangles into the cells, so that a particle tests only the triangles near its own cell.
  TriangleBins bin_mesh_triangles(const CellGrid& grid) const;
  // Each particle's walls and triangles within radius plus skin, with the carried-over history.
  void build_wall_candidates(const CellGrid& grid, const TriangleBins& bins,
                             const std::vector<std::uint32_t>& old_of_new, const PreviousLists& previous);
  // Row and thread indices (index_lists), thread force buffers for the new size, the skin check reset.
  void finish_rebuild();

  [[noreturn]] void throw_non_finite_particle() const;
  // What follows from the lists alone (the row of each pair, the rows of each thread, whether all
  // particles share a material), after a rebuild or a restart.
  void index_lists();
  template <bool kFinishPrevious, bool kStartNext>
  void integrate(int thread);
  void compute_forces(int thread);
  void reduce_wall_loads();
  Vec3 reference_position(std::size_t i, std::uint32_t wall) const;  // i's centre in wall's reference frame
  // Particle i against candidate e; known_p_ref is i's centre in e's wall's reference frame where the
  // caller keeps it across a particle's candidates on one mesh, else null (computed here).
  bool wall_contact(std::size_t i, const WallEntry& e, const Vec3* known_p_ref, Vec3& normal, double& overlap,
                    Vec3& point, bool& face) const;
  std::pair<std::size_t, std::size_t> chunk(int thread) const;

  EngineConfig config_;
  std::vector<PairCoefficients> coeffs_;
  double dt_s_ = 0.0;
  double rayleigh_time_s_ = 0.0;
  std::uint64_t step_ = 0;
  std::uint64_t next_id_ = 0;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<Wall> walls_;
  std::vector<double> wall_reach_m_;  // radius from the rotation axis that bounds a wall's moving points
  // Each mesh triangle's plane in its wall's reference frame, by wall and triangle (none for planes
  // and cylinders): a candidate whose plane is farther from the centre than the radius cannot touch,
  // which spares most candidates the closest-point search.
  struct TrianglePlane {
    Vec3 normal;      // unit
    double offset_m;  // normal . any corner
  };
  std::vector<std::vector<TrianglePlane>> triangle_planes_;

  // Particles, structure of arrays.
  std::vector<double> x_, y_, z_, vx_, vy_, vz_, wx_, wy_, wz_, fx_, fy_, fz_, tx_, ty_, tz_;
  std::vector<double> r_, m_, inv_m_, inv_i_;
  std::vector<double> x_build_, y_build_, z_build_;  // positions at the last rebuild
  std::vector<std::uint8_t> mat_, removed_;
  std::vector<std::uint64_t> id_;

  // Half neighbour list (j > i), CSR by row i, with the contact history of each pair. nb_i_ is the
  // row of each pair, so the force loop can run over the pairs as one flat range.
  std::vector<std::uint32_t> nb_offset_{0}, nb_j_, nb_i_;
  std::vector<ContactHistory> nb_hist_;
  std::vector<std::uint8_t> nb_active_;
  // Per-pair constants of the contact law, computed when the pair enters the list (they depend only
  // on the two radii and masses), so the step loop needs no divisions or roots for them.
  struct PairConstants {
    double r_eff_m, sqrt_m_eff, sqrt_rolling_inertia;
  };
  std::vector<PairConstants> nb_const_;
  // The material of every listed particle when they all have the same one, else -1: then the
  // contact law takes one set of coefficients for all pairs instead of looking them up per pair.
  int list_material_ = -1;
  // Wall candidates per particle, with history.
  std::vector<std::uint32_t> wc_offset_{0};
  std::vector<WallEntry> wc_entry_;
  std::vector<TrianglePlane> wc_plane_;  // each entry's triangle plane (index_lists)
  std::vector<ContactHistory> wc_hist_;
  std::vector<std::uint8_t> wc_active_;

  std::vector<std::size_t> row_begin_;  // thread t owns rows [row_begin_[t], row_begin_[t+1])
  std::vector<ThreadScratch> scratch_;
  bool rebuild_pending_ = true;
  double wall_disp_since_build_m_ = 0.0;
  std::uint64_t rebuilds_ = 0;
  std::size_t pair_contacts_ = 0, wall_contacts_ = 0;

  // Cell edge and dimensions of the last rebuild's grid, as checkpoints record them.
  double cell_m_ = 0.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
};

}  // namespace afsd::dem
