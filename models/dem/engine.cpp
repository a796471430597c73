#include "models/dem/engine.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace afsd::dem {

namespace {

// Wall contacts of one particle in one step; a sphere cannot touch more primitives of a sane
// tessellation than this, and any beyond it are ignored.
constexpr std::size_t kMaxWallContactsPerParticle = 64;
// List entries per batch of the force loop: its packed arrays (18 kB) stay in the L1 cache with the
// particle data they gather (measured: 256 entries, 36 kB, was 12 % slower).
constexpr std::uint32_t kBatch = 128;
constexpr std::uint32_t kNoWall = ~std::uint32_t{0};

template <class T>
void permute(std::vector<T>& v, const std::vector<std::uint32_t>& old_of_new) {
  std::vector<T> out(old_of_new.size());
  for (std::size_t a = 0; a < old_of_new.size(); ++a) out[a] = v[old_of_new[a]];
  v.swap(out);
}

ContactHistory negated(const ContactHistory& h) {
  ContactHistory n;
  for (int k = 0; k < 3; ++k) {
    n.xi_m[k] = -h.xi_m[k];
    n.rolling_torque_nm[k] = -h.rolling_torque_nm[k];
  }
  return n;
}

}  // namespace

Engine::Engine(EngineConfig config) : config_(std::move(config)) {
  if (config_.materials.empty()) throw std::invalid_argument("engine: at least one material is needed");
  if (config_.materials.size() > 255) throw std::invalid_argument("engine: at most 255 materials");
  if (config_.threads < 1) throw std::invalid_argument("engine: threads must be >= 1");
  if (!(config_.skin_m > 0.0)) throw std::invalid_argument("engine: skin must be > 0");
  if (config_.dt_s <= 0.0 && !(config_.min_particle_radius_m > 0.0)) {
    throw std::invalid_argument("engine: give dt_s or min_particle_radius_m for the Rayleigh time step");
  }
  const std::size_t n = config_.materials.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b)
      coeffs_.push_back(pair_coefficients(config_.materials[a], config_.materials[b]));
  }
  if (config_.min_particle_radius_m > 0.0) {
    rayleigh_time_s_ = std::numeric_limits<double>::infinity();
    for (const auto& m : config_.materials) {
      rayleigh_time_s_ = std::min(rayleigh_time_s_, afsd::dem::rayleigh_time_s(m, config_.min_particle_radius_m));
    }
  }
  dt_s_ = config_.dt_s > 0.0 ? config_.dt_s : config_.rayleigh_fraction * rayleigh_time_s_;
  pool_ = std::make_unique<ThreadPool>(config_.threads);
  scratch_.resize(static_cast<std::size_t>(config_.threads));
  row_begin_.assign(static_cast<std::size_t>(config_.threads) + 1, 0);
}

Engine::~Engine() = default;

std::size_t Engine::add_wall(Wall wall) {
  if (wall.material() < 0 || static_cast<std::size_t>(wall.material()) >= config_.materials.size()) {
    throw std::invalid_argument("wall '" + wall.name() + "': material index out of range");
  }
  double reach_m = 0.0;
  std::vector<TrianglePlane> planes;
  if (const auto* mesh = std::get_if<TriangleMesh>(&wall.geometry())) {
    const auto& mo = wall.motion();
    for (const auto& v : mesh->vertices_m) {
      const Vec3 d = v - mo.rotation_center_m;
      reach_m = std::max(reach_m, norm(d - dot(d, mo.rotation_axis) * mo.rotation_axis));
    }
    for (std::size_t n = 0; n < mesh->triangles.size(); ++n) {
      const auto& t = mesh->triangles[n];
      for (auto k : t) {
        if (k >= mesh->vertices_m.size()) throw std::invalid_argument("wall '" + wall.name() + "': bad vertex index");
      }
      // The closest-point test divides by the area: a zero-area triangle gives 0/0 and the particle
      // touching it turns NaN. Zero to rounding: the area against the longest edge squared.
      const Vec3 &a = mesh->vertices_m[t[0]], &b = mesh->vertices_m[t[1]], &c = mesh->vertices_m[t[2]];
      const double edge2 = std::max({dot(b - a, b - a), dot(c - b, c - b), dot(a - c, a - c)});
      const Vec3 area_normal = cross(b - a, c - a);  // twice the area, along the normal
      const double twice_area = norm(area_normal);
      if (!(twice_area > 1e-12 * edge2)) {
        throw std::invalid_argument("wall '" + wall.name() + "': triangle " + std::to_string(n + 1) + " of " +
                                    std::to_string(mesh->triangles.size()) +
                                    " has zero area (its corners are on one line): repair the mesh");
      }
      const Vec3 normal = area_normal * (1.0 / twice_area);
      planes.push_back({normal, dot(normal, a)});
    }
  }
  // Planes and cylinders are taken to turn about their own normal or axis, which leaves the surface
  // where it is (only its velocity matters), so only their translation counts as displacement.
  walls_.push_back(std::move(wall));
  wall_reach_m_.push_back(reach_m);
  triangle_planes_.push_back(std::move(planes));
  for (auto& s : scratch_) {
    s.wall_force.assign(walls_.size(), {});
    s.wall_torque.assign(walls_.size(), {});
  }
  rebuild_pending_ = true;
  return walls_.size() - 1;
}

std::uint64_t Engine::add_particle(const ParticleState& p) {
  if (!(p.radius_m > 0.0) || !std::isfinite(p.radius_m))
    throw std::invalid_argument("particle radius must be finite and > 0");
  for (const Vec3& v : {p.position_m, p.velocity_m_s, p.angular_velocity_rad_s}) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
      throw std::invalid_argument("particle position, velocity and angular velocity must be finite");
    }
  }
  if (p.material < 0 || static_cast<std::size_t>(p.material) >= config_.materials.size()) {
    throw std::invalid_argument("particle material index out of range");
  }
  const double mass_kg = config_.materials[static_cast<std::size_t>(p.material)].density_kg_m3 * 4.0 / 3.0 * kPi *
                         p.radius_m * p.radius_m * p.radius_m;
  x_.push_back(p.position_m.x);
  y_.push_back(p.position_m.y);
  z_.push_back(p.position_m.z);
  vx_.push_back(p.velocity_m_s.x);
  vy_.push_back(p.velocity_m_s.y);
  vz_.push_back(p.velocity_m_s.z);
  wx_.push_back(p.angular_velocity_rad_s.x);
  wy_.push_back(p.angular_velocity_rad_s.y);
  wz_.push_back(p.angular_velocity_rad_s.z);
  for (auto* f : {&fx_, &fy_, &fz_, &tx_, &ty_, &tz_}) f->push_back(0.0);
  r_.push_back(p.radius_m);
  m_.push_back(mass_kg);
  inv_m_.push_back(1.0 / mass_kg);
  inv_i_.push_back(1.0 / (0.4 * mass_kg * p.radius_m * p.radius_m));  // solid sphere, I = 2/5 m r^2
  x_build_.push_back(p.position_m.x);
  y_build_.push_back(p.position_m.y);
  z_build_.push_back(p.position_m.z);
  mat_.push_back(static_cast<std::uint8_t>(p.material));
  removed_.push_back(0);
  id_.push_back(next_id_);
  rebuild_pending_ = true;
  return next_id_++;
}

Engine::Removed Engine::remove_particles_if(const std::function<bool(std::size_t)>& pred) {
  Removed out;
  for (std::size_t i = 0; i < size(); ++i) {
    if (removed_[i] == 0 && pred(i)) {
      removed_[i] = 1;
      ++out.count;
      out.mass_kg += m_[i];
    }
  }
  if (out.count > 0) rebuild_pending_ = true;
  return out;
}

std::pair<std::size_t, std::size_t> Engine::chunk(int thread) const {
  const std::size_t n = size(), t = static_cast<std::size_t>(thread), nt = static_cast<std::size_t>(threads());
  return {n * t / nt, n * (t + 1) / nt};
}

// Velocity Verlet: v(t+dt/2) = v(t) + dt/2 a(t); x(t+dt) = x(t) + dt v(t+dt/2), in one pass over the
// thread's particles. kFinishPrevious: first the sum of the per-thread force buffers (in thread
// order) and the previous step's second half kick; kStartNext: the next step's first half kick, the
// drift, cleared forces and the largest squared displacement since the last rebuild. The two half
// kicks stay separate additions so that a run split by a checkpoint rounds the same. Compiled for
// three levels like the force loop (below); from AVX2 on all of it vectorises, the maximum included.
template <bool kFinishPrevious, bool kStartNext>
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void Engine::integrate(int thread) {
  const auto [b, e] = chunk(thread);
  const double h = 0.5 * dt_s_, dt = dt_s_;
  const Vec3 g = config_.gravity_m_s2;
  double* vx = vx_.data();
  double* vy = vy_.data();
  double* vz = vz_.data();
  double* wx = wx_.data();
  double* wy = wy_.data();
  double* wz = wz_.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* fz = fz_.data();
  double* tx = tx_.data();
  double* ty = ty_.data();
  double* tz = tz_.data();
  double* x = x_.data();
  double* y = y_.data();
  double* z = z_.data();
  const double* xb = x_build_.data();
  const double* yb = y_build_.data();
  const double* zb = z_build_.data();
  const double* inv_m = inv_m_.data();
  const double* inv_i = inv_i_.data();
  // The loops below are marked ivdep: the arrays are distinct, which the compiler cannot see (too
  // many pairs to check at run time), and without it it does not vectorise them.
  if constexpr (kFinishPrevious) {
    for (std::size_t t = 1; t < scratch_.size(); ++t) {
      auto& s = scratch_[t];
#pragma GCC ivdep
      for (std::size_t i = b; i < e; ++i) {
        fx[i] += s.fx[i];
        fy[i] += s.fy[i];
        fz[i] += s.fz[i];
        tx[i] += s.tx[i];
        ty[i] += s.ty[i];
        tz[i] += s.tz[i];
        s.fx[i] = s.fy[i] = s.fz[i] = s.tx[i] = s.ty[i] = s.tz[i] = 0.0;
      }
    }
  }
  // The largest squared displacement, kept as the bits of a non-negative double: they order as the
  // values do, and an integer maximum vectorises where a floating-point one (NaN rules) does not.
  // Unsigned, so a NaN of either sign orders above every number and reaches run()'s check.
  std::uint64_t max_d2_bits = 0;
#pragma GCC ivdep
  for (std::size_t i = b; i < e; ++i) {
    const double ax = fx[i] * inv_m[i] + g.x, ay = fy[i] * inv_m[i] + g.y, az = fz[i] * inv_m[i] + g.z;
    const double ex = tx[i] * inv_i[i], ey = ty[i] * inv_i[i], ez = tz[i] * inv_i[i];
    for (int kick = 0; kick < int{kFinishPrevious} + int{kStartNext}; ++kick) {  // one half kick each
      vx[i] += h * ax;
      vy[i] += h * ay;
      vz[i] += h * az;
      wx[i] += h * ex;
      wy[i] += h * ey;
      wz[i] += h * ez;
    }
    if constexpr (kStartNext) {
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      z[i] += dt * vz[i];
      fx[i] = fy[i] = fz[i] = tx[i] = ty[i] = tz[i] = 0.0;
      const double dx = x[i] - xb[i], dy = y[i] - yb[i], dz = z[i] - zb[i];
      max_d2_bits = std::max(max_d2_bits, std::bit_cast<std::uint64_t>(dx * dx + dy * dy + dz * dz));
    }
  }
  scratch_[static_cast<std::size_t>(thread)].max_disp2 = std::bit_cast<double>(max_d2_bits);
}

void Engine::run(std::uint64_t steps) {
  if (steps == 0) return;
  if (!(dt_s_ > 0.0)) throw std::logic_error("engine: no time step");
  for (std::uint64_t s = 0; s < steps; ++s) {
    if (s == 0) {
      pool_->run([this](int t) { integrate<false, true>(t); });
    } else {
      pool_->run([this](int t) { integrate<true, true>(t); });
    }
    double max_d2 = 0.0;
    for (const auto& sc : scratch_) {
      if (!std::isfinite(sc.max_disp2)) throw_non_finite_particle();
      max_d2 = std::max(max_d2, sc.max_disp2);
    }
    double wall_step_m = 0.0;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      wall_step_m = std::max(wall_step_m, walls_[w].step_displacement_m(dt_s_, wall_reach_m_[w]));
      walls_[w].advance(dt_s_);
    }
    wall_disp_since_build_m_ += wall_step_m;
    const double max_d = std::sqrt(max_d2);
    // A pair's gap shrinks by at most twice the largest particle displacement; a particle-wall gap by
    // the particle's plus the wall's.
    if (rebuild_pending_ || 2.0 * max_d > config_.skin_m || max_d + wall_disp_since_build_m_ > config_.skin_m) {
      rebuild();
    }
    pool_->run([this](int t) { compute_forces(t); });
    reduce_wall_loads();
    ++step_;
  }
  pool_->run([this](int t) { integrate<true, false>(t); });
}

// A particle whose state stopped being a number (coincident centres, a time step too large for the
// stiffness, a force that overflowed) would drop out of every contact and probe unseen, and its
// cell index would be undefined: the run stops with the particle named instead.
void Engine::throw_non_finite_particle() const {
  for (std::size_t i = 0; i < size(); ++i) {
    if (removed_[i] != 0) continue;
    const double state[] = {x_[i], y_[i], z_[i], vx_[i], vy_[i], vz_[i]};
    if (std::all_of(std::begin(state), std::end(state), [](double v) { return std::isfinite(v); })) continue;
    char text[256];
    std::snprintf(text, sizeof text,
                  "DEM step %llu (t = %.6g s): particle id %llu (radius %.4g m) has a non-finite state: position "
                  "(%g, %g, %g) m, velocity (%g, %g, %g) m/s; the run cannot go on",
                  static_cast<unsigned long long>(step_), time_s(), static_cast<unsigned long long>(id_[i]), r_[i],
                  x_[i], y_[i], z_[i], vx_[i], vy_[i], vz_[i]);
    throw NonFiniteStateError(text);
  }
  throw NonFiniteStateError("DEM step " + std::to_string(step_) + ": a displacement is not finite");
}

void Engine::reduce_wall_loads() {
  std::size_t pairs = 0, wall_contacts = 0;
  for (const auto& s : scratch_) {
    pairs += s.pair_contacts;
    wall_contacts += s.wall_contacts;
  }
  pair_contacts_ = pairs;
  wall_contacts_ = wall_contacts;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Vec3 f, t;
    for (const auto& s : scratch_) {
      f += s.wall_force[w];
      t += s.wall_torque[w];
    }
    walls_[w].add_step_load(f, t);
  }
}

// Not inlined, so that it rounds the same in every clone of the force loop (those may fuse the
// multiply-adds) as in the rebuild's candidate test: results do not depend on the CPU's level here.
__attribute__((noinline)) Vec3 Engine::reference_position(std::size_t i, std::uint32_t wall) const {
  return walls_[wall].to_reference({x_[i], y_[i], z_[i]});
}

bool Engine::wall_contact(std::size_t i, const WallEntry& e, const Vec3* known_p_ref, Vec3& normal, double& overlap,
                          Vec3& point, bool& face) const {
  const Wall& w = walls_[e.wall];
  const Vec3 p{x_[i], y_[i], z_[i]};
  const Vec3 p_ref = known_p_ref != nullptr ? *known_p_ref : w.to_reference(p);
  const double r = r_[i];
  Vec3 d;  // from the closest wall point to the centre, reference frame
  face = true;
  switch (w.geometry().index()) {
    case 0: {
      const auto& pl = std::get<PlaneGeometry>(w.geometry());
      const double dist = dot(p_ref - pl.point_m, pl.normal);
      overlap = r - dist;
      if (overlap <= 0.0) return false;
      normal = w.vector_to_world(-pl.normal);
      point = p + normal * (r - 0.5 * overlap);
      return true;
    }
    case 1: {
      const auto& cy = std::get<CylinderGeometry>(w.geometry());
      const Vec3 rel = p_ref - cy.axis_point_m;
      const double s = dot(rel, cy.axis);
      const Vec3 radial = rel - s * cy.axis;
      const double rho = norm(radial);
      if (rho < 1e-12 * cy.radius_m) return false;  // on the axis: no defined closest point
      const double s_clamped = std::clamp(s, cy.axial_min_m, cy.axial_max_m);
      d = rel - (s_clamped * cy.axis + radial * (cy.radius_m / rho));
      break;
    }
    default: {
      const auto& mesh = std::get<TriangleMesh>(w.geometry());
      const auto& t = mesh.triangles[e.primitive];
      const ClosestPoint cp =
          closest_point_on_triangle(p_ref, mesh.vertices_m[t[0]], mesh.vertices_m[t[1]], mesh.vertices_m[t[2]]);
      d = p_ref - cp.point;
      face = cp.feature == Feature::kFace;
      break;
    }
  }
  const double dist2 = dot(d, d);
  if (dist2 >= r * r || dist2 == 0.0) return false;
  const double dist = std::sqrt(dist2);
  overlap = r - dist;
  normal = w.vector_to_world(d * (-1.0 / dist));
  point = p + normal * (r - 0.5 * overlap);
  return true;
}

// The hot loop is compiled three times, for x86-64-v4 (AVX-512: eight contacts per instruction and 32
// vector registers, so the contact law's many live values spill less), x86-64-v3 (AVX2 and FMA: four
// contacts per instruction, fused multiply-adds shorten the dependency chains) and the baseline; the
// loader picks the one the CPU runs. A run is bitwise repeatable on one machine; across CPUs of
// different levels the last bits may differ.
//
// Pairs go in batches of kBatch list entries, in three passes: pick the touching ones (and clear the
// history of contacts that ended), run the contact law over them as one loop without branches or
// scattered stores (it vectorises: gathered loads in, packed arrays out), then add the results to the
// bodies in a scalar pass (a vector scatter could not handle the repeated indices). The order of the
// additions is fixed by the list, so the sums are repeatable.
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void Engine::compute_forces(int thread) {
  ThreadScratch& sc = scratch_[static_cast<std::size_t>(thread)];
  const bool own_buffer = thread > 0;
  double* fx = own_buffer ? sc.fx.data() : fx_.data();
  double* fy = own_buffer ? sc.fy.data() : fy_.data();
  double* fz = own_buffer ? sc.fz.data() : fz_.data();
  double* tx = own_buffer ? sc.tx.data() : tx_.data();
  double* ty = own_buffer ? sc.ty.data() : ty_.data();
  double* tz = own_buffer ? sc.tz.data() : tz_.data();
  const double* px = x_.data();
  const double* py = y_.data();
  const double* pz = z_.data();
  const double* pvx = vx_.data();
  const double* pvy = vy_.data();
  const double* pvz = vz_.data();
  const double* pwx = wx_.data();
  const double* pwy = wy_.data();
  const double* pwz = wz_.data();
  const double* pr = r_.data();
  const std::uint32_t* nbi = nb_i_.data();
  const std::uint32_t* nbj = nb_j_.data();
  ContactHistory* hist = nb_hist_.data();
  std::uint8_t* active = nb_active_.data();
  const PairConstants* pconst = nb_const_.data();
  const double dt = dt_s_;
  std::size_t pair_contacts = 0, wall_contacts = 0;
  for (auto& f : sc.wall_force) f = {};
  for (auto& t : sc.wall_torque) t = {};

  const std::size_t row_b = row_begin_[static_cast<std::size_t>(thread)];
  const std::size_t row_e = row_begin_[static_cast<std::size_t>(thread) + 1];
  // All pairs of this thread's rows, with the coefficients of the one particle material (the usual
  // case: the same for every lane) or looked up per pair. Inlined, so that it is compiled for this
  // function's target in both uses.
  auto pair_forces = [&](auto coefficients_of) __attribute__((always_inline)) {
    // One batch, structure of arrays: the list entries of the touching pairs and their two bodies
    // (64-bit like the doubles, so that a vector of indices is as long as one of values: with 32-bit
    // ones the compiler runs eight contacts at a time in pairs of registers and spills), then the
    // results: force on i, torques on i and j, new history.
    struct Batch {
      std::size_t entry[kBatch], i[kBatch], j[kBatch];
      double fx[kBatch], fy[kBatch], fz[kBatch];
      double tix[kBatch], tiy[kBatch], tiz[kBatch], tjx[kBatch], tjy[kBatch], tjz[kBatch];
      double xi[3][kBatch], roll[3][kBatch];
    };
    Batch b;
    for (std::uint32_t k_begin = nb_offset_[row_b]; k_begin < nb_offset_[row_e]; k_begin += kBatch) {
      const std::uint32_t k_end = std::min<std::uint32_t>(nb_offset_[row_e], k_begin + kBatch);
      std::uint32_t nt = 0;
      for (std::uint32_t k = k_begin; k < k_end; ++k) {
        const std::uint32_t i = nbi[k], j = nbj[k];
        const double dx = px[j] - px[i], dy = py[j] - py[i], dz = pz[j] - pz[i];
        const double rsum = pr[i] + pr[j];
        const bool touch = dx * dx + dy * dy + dz * dz < rsum * rsum;
        b.entry[nt] = k;
        b.i[nt] = i;
        b.j[nt] = j;
        nt += touch ? 1u : 0u;
        if (active[k] != touch) {  // rare: a contact begins or ends (an ended one's history goes)
          if (!touch) hist[k] = ContactHistory{};
          active[k] = touch ? 1 : 0;
        }
      }
      pair_contacts += nt;

      for (std::uint32_t q = 0; q < nt; ++q) {
        const std::size_t k = b.entry[q], i = b.i[q], j = b.j[q];
        const Vec3 d{px[j] - px[i], py[j] - py[i], pz[j] - pz[i]};
        const double dist = std::sqrt(dot(d, d));
        Vec3 n = d * (1.0 / dist);
        // The pick above decided that the pair touches; a different rounding of the same distance
        // here must not make the overlap negative.
        const double overlap = std::max(0.0, pr[i] + pr[j] - dist);
        const double ci = pr[i] - 0.5 * overlap, cj = pr[j] - 0.5 * overlap;  // centres to contact point
        const Vec3 wi{pwx[i], pwy[i], pwz[i]}, wj{pwx[j], pwy[j], pwz[j]};
        const PairConstants& pc = pconst[k];
        ContactInput in;
        in.normal = n;
        in.overlap_m = overlap;
        in.r_eff_m = pc.r_eff_m;
        in.sqrt_m_eff = pc.sqrt_m_eff;
        in.sqrt_rolling_inertia = pc.sqrt_rolling_inertia;
        in.v_rel_m_s = Vec3{pvx[i] - pvx[j], pvy[i] - pvy[j], pvz[i] - pvz[j]} + cross(ci * wi + cj * wj, n);
        in.w_rel_rad_s = wi - wj;
        in.dt_s = dt;
        ContactHistory h = hist[k];
        ContactResult res = hertz_mindlin_epsd(in, coefficients_of(i, j), h);
        const Vec3 lever_torque = cross(n, res.force_on_i_n);  // n x F, times the lever arms below
        const Vec3 ti = ci * lever_torque + res.rolling_torque_on_i_nm;
        const Vec3 tj = cj * lever_torque - res.rolling_torque_on_i_nm;
        b.fx[q] = res.force_on_i_n.x;
        b.fy[q] = res.force_on_i_n.y;
        b.fz[q] = res.force_on_i_n.z;
        b.tix[q] = ti.x;
        b.tiy[q] = ti.y;
        b.tiz[q] = ti.z;
        b.tjx[q] = tj.x;
        b.tjy[q] = tj.y;
        b.tjz[q] = tj.z;
        for (int c = 0; c < 3; ++c) {
          b.xi[c][q] = h.xi_m[c];
          b.roll[c][q] = h.rolling_torque_nm[c];
        }
      }

      for (std::uint32_t q = 0; q < nt; ++q) {
        const std::size_t k = b.entry[q], i = b.i[q], j = b.j[q];
        fx[i] += b.fx[q];
        fy[i] += b.fy[q];
        fz[i] += b.fz[q];
        tx[i] += b.tix[q];
        ty[i] += b.tiy[q];
        tz[i] += b.tiz[q];
        fx[j] -= b.fx[q];
        fy[j] -= b.fy[q];
        fz[j] -= b.fz[q];
        tx[j] += b.tjx[q];
        ty[j] += b.tjy[q];
        tz[j] += b.tjz[q];
        for (int c = 0; c < 3; ++c) {
          hist[k].xi_m[c] = b.xi[c][q];
          hist[k].rolling_torque_nm[c] = b.roll[c][q];
        }
      }
    }
  };
  if (list_material_ >= 0) {
    const PairCoefficients c = coefficients(list_material_, list_material_);
    pair_forces([c](std::size_t, std::size_t) { return c; });
  } else {
    pair_forces([this](std::size_t i, std::size_t j) { return coefficients(mat_[i], mat_[j]); });
  }

  struct Pending {
    std::uint32_t entry;
    Vec3 normal, point;
    double overlap;
    bool face;
  };
  Pending pending[kMaxWallContactsPerParticle];
  for (std::size_t i = row_b; i < row_e; ++i) {
    if (wc_offset_[i] == wc_offset_[i + 1]) continue;
    // Walls: gather this particle's touching primitives first, so that edge and vertex contacts of a
    // mesh that duplicate a face contact (flat tessellation) or each other (shared edge) count once.
    std::size_t np = 0;
    bool any_edge = false;
    std::uint32_t ref_wall = kNoWall;  // the mesh p_ref is in (a particle's candidates come wall by wall)
    Vec3 p_ref;
    for (std::uint32_t k = wc_offset_[i]; k < wc_offset_[i + 1]; ++k) {
      Vec3 n, point;
      double overlap = 0.0;
      bool face = true;
      const Vec3* known_p_ref = nullptr;  // planes and cylinders: one candidate each, wall_contact computes it
      bool near_plane = true;
      if (const std::uint32_t w = wc_entry_[k].wall; !triangle_planes_[w].empty()) {
        if (w != ref_wall) {
          ref_wall = w;
          p_ref = reference_position(i, w);
        }
        known_p_ref = &p_ref;
        // A triangle is at least its plane's distance away: most candidates end here, before the
        // closest-point search. The margin (far above rounding) keeps every contact wall_contact finds.
        const TrianglePlane& plane = wc_plane_[k];
        near_plane = std::abs(dot(p_ref, plane.normal) - plane.offset_m) < pr[i] * (1.0 + 1e-9);
      }
      if (!near_plane || !wall_contact(i, wc_entry_[k], known_p_ref, n, overlap, point, face)) {
        if (wc_active_[k]) {
          wc_hist_[k] = ContactHistory{};
          wc_active_[k] = 0;
        }
        continue;
      }
      any_edge = any_edge || !face;
      if (np < kMaxWallContactsPerParticle) pending[np++] = {k, n, point, overlap, face};
    }
    const Vec3 vi{pvx[i], pvy[i], pvz[i]};
    const Vec3 wi{pwx[i], pwy[i], pwz[i]};
    const double ri = pr[i], mi = m_[i];
    // Against a wall: m* = m, I_r = I + m r^2 of the sphere about its contact point.
    const double sqrt_mi = std::sqrt(mi), sqrt_i_roll = std::sqrt(1.4 * mi * ri * ri);
    Vec3 fi, ti;
    for (std::size_t q = 0; q < np; ++q) {
      const Pending& pc = pending[q];
      const WallEntry& we = wc_entry_[pc.entry];
      bool skip = false;
      if (any_edge && !pc.face) {
        for (std::size_t o = 0; o < np && !skip; ++o) {
          if (o == q || wc_entry_[pending[o].entry].wall != we.wall) continue;
          const Vec3 dp = pending[o].point - pc.point;
          skip = pending[o].face || (o < q && dot(dp, dp) < 1e-18);
        }
      }
      if (skip) {
        if (wc_active_[pc.entry]) {
          wc_hist_[pc.entry] = ContactHistory{};
          wc_active_[pc.entry] = 0;
        }
        continue;
      }
      wc_active_[pc.entry] = 1;
      ++wall_contacts;
      const Wall& w = walls_[we.wall];
      const double ci = ri - 0.5 * pc.overlap;
      ContactInput in;
      in.normal = pc.normal;
      in.overlap_m = pc.overlap;
      in.r_eff_m = ri;
      in.sqrt_m_eff = sqrt_mi;
      in.sqrt_rolling_inertia = sqrt_i_roll;
      in.v_rel_m_s = vi + ci * cross(wi, pc.normal) - w.velocity_at(pc.point);
      in.w_rel_rad_s = wi - w.angular_velocity_rad_s();
      in.dt_s = dt;
      const ContactResult res = hertz_mindlin_epsd(in, coefficients(mat_[i], w.material()), wc_hist_[pc.entry]);
      fi += res.force_on_i_n;
      ti += ci * cross(pc.normal, res.force_on_i_n) + res.rolling_torque_on_i_nm;
      sc.wall_force[we.wall] -= res.force_on_i_n;
      const Vec3 arm = pc.point - (w.motion().rotation_center_m + w.offset_m());
      sc.wall_torque[we.wall] += cross(arm, -res.force_on_i_n) - res.rolling_torque_on_i_nm;
    }
    fx[i] += fi.x;
    fy[i] += fi.y;
    fz[i] += fi.z;
    tx[i] += ti.x;
    ty[i] += ti.y;
    tz[i] += ti.z;
  }
  sc.pair_contacts = pair_contacts;
  sc.wall_contacts = wall_contacts;
}

void Engine::rebuild() {
  ++rebuilds_;
  const PreviousLists previous = take_previous_lists();
  std::vector<std::uint32_t> old_of_new;
  const CellGrid grid = sort_by_cell(old_of_new);
  build_pair_list(grid, old_of_new, previous);
  build_wall_candidates(grid, bin_mesh_triangles(grid), old_of_new, previous);
  finish_rebuild();
}

Engine::PreviousLists Engine::take_previous_lists() {
  PreviousLists previous;
  previous.nb_offset.swap(nb_offset_);
  previous.nb_j.swap(nb_j_);
  previous.nb_hist.swap(nb_hist_);
  previous.nb_active.swap(nb_active_);
  previous.wc_offset.swap(wc_offset_);
  previous.wc_entry.swap(wc_entry_);
  previous.wc_hist.swap(wc_hist_);
  previous.wc_active.swap(wc_active_);
  return previous;
}

std::size_t Engine::CellGrid::cell_of(double x_m, double y_m, double z_m) const {
  const int cx = std::clamp(static_cast<int>((x_m - lo.x) * inv_cell), 0, nx - 1);
  const int cy = std::clamp(static_cast<int>((y_m - lo.y) * inv_cell), 0, ny - 1);
  const int cz = std::clamp(static_cast<int>((z_m - lo.z) * inv_cell), 0, nz - 1);
  return (static_cast<std::size_t>(cz) * ny + cy) * nx + cx;
}

Engine::CellGrid Engine::sort_by_cell(std::vector<std::uint32_t>& old_of_new) {
  std::vector<std::uint32_t> live;
  live.reserve(size());
  for (std::size_t i = 0; i < size(); ++i) {
    if (removed_[i] == 0) live.push_back(static_cast<std::uint32_t>(i));
  }
  CellGrid grid;
  Vec3 hi{-1e300, -1e300, -1e300};
  grid.lo = {1e300, 1e300, 1e300};
  for (auto i : live) {
    grid.lo = {std::min(grid.lo.x, x_[i]), std::min(grid.lo.y, y_[i]), std::min(grid.lo.z, z_[i])};
    hi = {std::max(hi.x, x_[i]), std::max(hi.y, y_[i]), std::max(hi.z, z_[i])};
    grid.r_max_m = std::max(grid.r_max_m, r_[i]);
  }
  if (live.empty()) grid.lo = hi = {};
  cell_m_ = 2.0 * grid.r_max_m + config_.skin_m;
  auto dims = [&](double cell, int& nx, int& ny, int& nz) {
    nx = static_cast<int>(std::min(1e6, std::floor((hi.x - grid.lo.x) / cell))) + 1;
    ny = static_cast<int>(std::min(1e6, std::floor((hi.y - grid.lo.y) / cell))) + 1;
    nz = static_cast<int>(std::min(1e6, std::floor((hi.z - grid.lo.z) / cell))) + 1;
  };
  dims(cell_m_, grid.nx, grid.ny, grid.nz);
  // A few escaped particles must not blow the grid up: coarsen until it is at most ~4 cells a particle.
  const double max_cells = std::max(64.0, 4.0 * static_cast<double>(live.size()));
  while (static_cast<double>(grid.nx) * grid.ny * grid.nz > max_cells) {
    cell_m_ *= 1.25;
    dims(cell_m_, grid.nx, grid.ny, grid.nz);
  }
  nx_ = grid.nx;
  ny_ = grid.ny;
  nz_ = grid.nz;
  grid.inv_cell = 1.0 / cell_m_;
  const std::size_t ncells = grid.cells();
  grid.cell_start.assign(ncells + 1, 0);
  std::vector<std::size_t> cell_id(live.size());
  for (std::size_t a = 0; a < live.size(); ++a) {
    const auto i = live[a];
    cell_id[a] = grid.cell_of(x_[i], y_[i], z_[i]);
    ++grid.cell_start[cell_id[a] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) grid.cell_start[c + 1] += grid.cell_start[c];
  old_of_new.resize(live.size());
  {
    std::vector<std::uint32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
    for (std::size_t a = 0; a < live.size(); ++a) old_of_new[fill[cell_id[a]]++] = live[a];
  }
  for (auto* v : {&x_, &y_, &z_, &vx_, &vy_, &vz_, &wx_, &wy_, &wz_, &fx_, &fy_, &fz_, &tx_, &ty_, &tz_, &r_, &m_,
                  &inv_m_, &inv_i_}) {
    permute(*v, old_of_new);
  }
  permute(mat_, old_of_new);
  permute(removed_, old_of_new);
  permute(id_, old_of_new);
  x_build_ = x_;
  y_build_ = y_;
  z_build_ = z_;
  return grid;
}

// Own cell (j > i) and the 13 cells after it in linear order, whose particles all come later in the
// sorted arrays, so each pair is found once.
void Engine::build_pair_list(const CellGrid& grid, const std::vector<std::uint32_t>& old_of_new,
                             const PreviousLists& previous) {
  const std::size_t n = size();
  const std::vector<std::uint32_t>& old_offset = previous.nb_offset;
  const std::size_t old_rows = old_offset.empty() ? 0 : old_offset.size() - 1;
  nb_offset_.assign(n + 1, 0);
  nb_j_.clear();
  nb_hist_.clear();
  nb_active_.clear();
  nb_const_.clear();
  // The history of the pair of old indices (oa, ob) as seen from oa, whichever row held it.
  auto find_history = [&](std::uint32_t oa, std::uint32_t ob, ContactHistory& h) -> std::uint8_t {
    if (oa < old_rows) {
      for (std::uint32_t k = old_offset[oa]; k < old_offset[oa + 1]; ++k) {
        if (previous.nb_j[k] == ob) {
          h = previous.nb_hist[k];
          return previous.nb_active[k];
        }
      }
    }
    if (ob < old_rows) {
      for (std::uint32_t k = old_offset[ob]; k < old_offset[ob + 1]; ++k) {
        if (previous.nb_j[k] == oa) {
          h = negated(previous.nb_hist[k]);
          return previous.nb_active[k];
        }
      }
    }
    h = ContactHistory{};
    return 0;
  };
  const Vec3 lo = grid.lo;
  const double inv_cell = grid.inv_cell;
  const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
  const std::vector<std::uint32_t>& cell_start = grid.cell_start;
  for (std::size_t a = 0; a < n; ++a) {
    const int cx = std::clamp(static_cast<int>((x_[a] - lo.x) * inv_cell), 0, nx - 1);
    const int cy = std::clamp(static_cast<int>((y_[a] - lo.y) * inv_cell), 0, ny - 1);
    const int cz = std::clamp(static_cast<int>((z_[a] - lo.z) * inv_cell), 0, nz - 1);
    for (int dz = 0; dz <= 1; ++dz) {
      for (int dy = (dz == 0 ? 0 : -1); dy <= 1; ++dy) {
        for (int dx = (dz == 0 && dy == 0 ? 0 : -1); dx <= 1; ++dx) {
          const int qx = cx + dx, qy = cy + dy, qz = cz + dz;
          if (qx < 0 || qy < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
          const std::size_t c = (static_cast<std::size_t>(qz) * ny + qy) * nx + qx;
          const std::size_t first = (dx == 0 && dy == 0 && dz == 0) ? a + 1 : cell_start[c];
          for (std::size_t b = first; b < cell_start[c + 1]; ++b) {
            const double ddx = x_[b] - x_[a], ddy = y_[b] - y_[a], ddz = z_[b] - z_[a];
            const double cut = r_[a] + r_[b] + config_.skin_m;
            if (ddx * ddx + ddy * ddy + ddz * ddz >= cut * cut) continue;
            ContactHistory h;
            const std::uint8_t act = find_history(old_of_new[a], old_of_new[b], h);
            nb_j_.push_back(static_cast<std::uint32_t>(b));
            nb_hist_.push_back(h);
            nb_active_.push_back(act);
            // I_r of Eq. (8): 1 / (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2)), I = 2/5 m r^2.
            const double ia = 1.4 * m_[a] * r_[a] * r_[a], ib = 1.4 * m_[b] * r_[b] * r_[b];
            nb_const_.push_back({r_[a] * r_[b] / (r_[a] + r_[b]), std::sqrt(m_[a] * m_[b] / (m_[a] + m_[b])),
                                 std::sqrt(ia * ib / (ia + ib))});
          }
        }
      }
    }
    nb_offset_[a + 1] = static_cast<std::uint32_t>(nb_j_.size());
  }
}

// World pose now, each triangle's box grown by the reach of a particle (largest radius plus skin);
// counted per cell in a first pass, placed in a second.
Engine::TriangleBins Engine::bin_mesh_triangles(const CellGrid& grid) const {
  const std::size_t ncells = grid.cells();
  TriangleBins bins;
  bins.start.assign(ncells + 1, 0);
  struct Box {
    WallEntry e;
    int lo[3], hi[3];
  };
  std::vector<Box> boxes;
  const Vec3 lo = grid.lo;
  const double inv_cell = grid.inv_cell;
  const double grow = grid.r_max_m + config_.skin_m;
  for (std::uint32_t w = 0; w < walls_.size(); ++w) {
    const auto* mesh = std::get_if<TriangleMesh>(&walls_[w].geometry());
    if (mesh == nullptr) continue;
    for (std::uint32_t t = 0; t < mesh->triangles.size(); ++t) {
      Vec3 blo{1e300, 1e300, 1e300}, bhi{-1e300, -1e300, -1e300};
      for (auto vi : mesh->triangles[t]) {
        const Vec3 v = walls_[w].to_world(mesh->vertices_m[vi]);
        blo = {std::min(blo.x, v.x), std::min(blo.y, v.y), std::min(blo.z, v.z)};
        bhi = {std::max(bhi.x, v.x), std::max(bhi.y, v.y), std::max(bhi.z, v.z)};
      }
      const double l[3] = {blo.x - grow - lo.x, blo.y - grow - lo.y, blo.z - grow - lo.z};
      const double h[3] = {bhi.x + grow - lo.x, bhi.y + grow - lo.y, bhi.z + grow - lo.z};
      const int dimv[3] = {grid.nx, grid.ny, grid.nz};
      Box box{{w, t}, {0, 0, 0}, {0, 0, 0}};
      bool outside = false;
      for (int k = 0; k < 3; ++k) {
        if (h[k] < 0.0 || l[k] * inv_cell >= dimv[k]) outside = true;
        box.lo[k] = std::clamp(static_cast<int>(std::floor(l[k] * inv_cell)), 0, dimv[k] - 1);
        box.hi[k] = std::clamp(static_cast<int>(std::floor(h[k] * inv_cell)), 0, dimv[k] - 1);
      }
      if (!outside) boxes.push_back(box);
    }
  }
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::size_t c = 0; c < ncells; ++c) bins.start[c + 1] += bins.start[c];
      bins.entry.resize(bins.start[ncells]);
      fill.assign(bins.start.begin(), bins.start.end() - 1);
    }
    for (const auto& box : boxes) {
      for (int qz = box.lo[2]; qz <= box.hi[2]; ++qz) {
        for (int qy = box.lo[1]; qy <= box.hi[1]; ++qy) {
          for (int qx = box.lo[0]; qx <= box.hi[0]; ++qx) {
            const std::size_t c = (static_cast<std::size_t>(qz) * grid.ny + qy) * grid.nx + qx;
            if (pass == 0) {
              ++bins.start[c + 1];
            } else {
              bins.entry[fill[c]++] = box.e;
            }
          }
        }
      }
    }
  }
  return bins;
}

// Planes and cylinders tested against every particle, mesh triangles only those binned in its cell;
// history carried over by (wall, primitive).
void Engine::build_wall_candidates(const CellGrid& grid, const TriangleBins& bins,
                                   const std::vector<std::uint32_t>& old_of_new, const PreviousLists& previous) {
  const std::size_t n = size();
  const std::size_t old_wc_rows = previous.wc_offset.empty() ? 0 : previous.wc_offset.size() - 1;
  wc_offset_.assign(n + 1, 0);
  auto add_wall_entry = [&](std::size_t a, WallEntry e) {
    const std::uint32_t oa = old_of_new[a];
    ContactHistory h;
    std::uint8_t act = 0;
    if (oa < old_wc_rows) {
      for (std::uint32_t k = previous.wc_offset[oa]; k < previous.wc_offset[oa + 1]; ++k) {
        if (previous.wc_entry[k].wall == e.wall && previous.wc_entry[k].primitive == e.primitive) {
          h = previous.wc_hist[k];
          act = previous.wc_active[k];
          break;
        }
      }
    }
    wc_entry_.push_back(e);
    wc_hist_.push_back(h);
    wc_active_.push_back(act);
  };
  for (std::size_t a = 0; a < n; ++a) {
    const Vec3 p{x_[a], y_[a], z_[a]};
    const double reach = r_[a] + config_.skin_m;
    for (std::uint32_t w = 0; w < walls_.size(); ++w) {
      const Wall& wall = walls_[w];
      const Vec3 p_ref = wall.to_reference(p);
      if (const auto* pl = std::get_if<PlaneGeometry>(&wall.geometry())) {
        if (dot(p_ref - pl->point_m, pl->normal) < reach) add_wall_entry(a, {w, 0});
      } else if (const auto* cy = std::get_if<CylinderGeometry>(&wall.geometry())) {
        const Vec3 rel = p_ref - cy->axis_point_m;
        const double s = dot(rel, cy->axis);
        const Vec3 radial = rel - s * cy->axis;
        const double rho = norm(radial);
        const double ds = s < cy->axial_min_m ? cy->axial_min_m - s : (s > cy->axial_max_m ? s - cy->axial_max_m : 0.0);
        const double dr = rho - cy->radius_m;
        if (ds * ds + dr * dr < reach * reach) add_wall_entry(a, {w, 0});
      }
    }
    const std::size_t c = grid.cell_of(p.x, p.y, p.z);
    for (std::uint32_t k = bins.start[c]; k < bins.start[c + 1]; ++k) {
      const WallEntry e = bins.entry[k];
      const Wall& wall = walls_[e.wall];
      const auto& mesh = std::get<TriangleMesh>(wall.geometry());
      const auto& t = mesh.triangles[e.primitive];
      const Vec3 p_ref = wall.to_reference(p);
      const ClosestPoint cp =
          closest_point_on_triangle(p_ref, mesh.vertices_m[t[0]], mesh.vertices_m[t[1]], mesh.vertices_m[t[2]]);
      const Vec3 d = p_ref - cp.point;
      if (dot(d, d) < reach * reach) add_wall_entry(a, e);
    }
    wc_offset_[a + 1] = static_cast<std::uint32_t>(wc_entry_.size());
  }
}

void Engine::finish_rebuild() {
  const std::size_t n = size();
  index_lists();
  for (std::size_t t = 1; t < scratch_.size(); ++t) {
    for (auto* v :
         {&scratch_[t].fx, &scratch_[t].fy, &scratch_[t].fz, &scratch_[t].tx, &scratch_[t].ty, &scratch_[t].tz}) {
      v->assign(n, 0.0);
    }
  }
  rebuild_pending_ = false;
  wall_disp_since_build_m_ = 0.0;
}

// Rows split so each thread gets about the same number of neighbour and wall entries.
void Engine::index_lists() {
  const std::size_t n = size(), nt = scratch_.size();
  nb_i_.resize(nb_j_.size());
  for (std::size_t i = 0; i < n; ++i) std::fill(nb_i_.begin() + nb_offset_[i], nb_i_.begin() + nb_offset_[i + 1], i);
  list_material_ = n > 0 ? mat_[0] : -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (mat_[i] != list_material_) list_material_ = -1;
  }
  wc_plane_.resize(wc_entry_.size());
  for (std::size_t k = 0; k < wc_entry_.size(); ++k) {
    const auto& planes = triangle_planes_[wc_entry_[k].wall];
    wc_plane_[k] = planes.empty() ? TrianglePlane{} : planes[wc_entry_[k].primitive];  // unused for planes, cylinders
  }
  const double total = static_cast<double>(nb_offset_[n]) + 2.0 * wc_offset_[n] + static_cast<double>(n);
  row_begin_.assign(nt + 1, n);
  row_begin_[0] = 0;
  std::size_t t = 1;
  for (std::size_t i = 0; i < n && t < nt; ++i) {
    const double done = static_cast<double>(nb_offset_[i]) + 2.0 * wc_offset_[i] + static_cast<double>(i);
    while (t < nt && done >= total * static_cast<double>(t) / static_cast<double>(nt)) row_begin_[t++] = i;
  }
}

double Engine::kinetic_energy_j() const {
  double e = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    if (removed_[i]) continue;
    e += 0.5 * m_[i] * (vx_[i] * vx_[i] + vy_[i] * vy_[i] + vz_[i] * vz_[i]);
    e += 0.5 / inv_i_[i] * (wx_[i] * wx_[i] + wy_[i] * wy_[i] + wz_[i] * wz_[i]);
  }
  return e;
}

double Engine::mean_coordination() const {
  return size() == 0 ? 0.0 : 2.0 * static_cast<double>(pair_contacts_) / static_cast<double>(size());
}

std::vector<double> Engine::max_contact_normal_force_n() const {
  if (rebuild_pending_)
    throw std::logic_error("max_contact_normal_force_n: particles were added or removed since the last step");
  std::vector<double> f(size(), 0.0);
  // Eq. (4): F_n = 4 E* a^3 / (3 R*) = 4/3 E* a delta, a = sqrt(R* delta); damping left out (a static load).
  auto hertz = [](double e_star_pa, double r_eff_m, double overlap_m) {
    return (4.0 / 3.0) * e_star_pa * std::sqrt(r_eff_m * overlap_m) * overlap_m;
  };
  for (std::size_t i = 0; i < size(); ++i) {
    if (removed_[i]) continue;
    for (std::uint32_t k = nb_offset_[i]; k < nb_offset_[i + 1]; ++k) {
      const std::uint32_t j = nb_j_[k];
      if (removed_[j]) continue;
      const double dx = x_[i] - x_[j], dy = y_[i] - y_[j], dz = z_[i] - z_[j];
      const double overlap = r_[i] + r_[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (overlap <= 0.0) continue;
      const double fn = hertz(coefficients(mat_[i], mat_[j]).e_star_pa, nb_const_[k].r_eff_m, overlap);
      f[i] = std::max(f[i], fn);
      f[j] = std::max(f[j], fn);
    }
    for (std::uint32_t k = wc_offset_[i]; k < wc_offset_[i + 1]; ++k) {
      Vec3 n, point;
      double overlap = 0.0;
      bool face = true;
      // A shared mesh edge may report one contact twice; the largest force is the same either way.
      if (!wall_contact(i, wc_entry_[k], nullptr, n, overlap, point, face)) continue;
      const double fn = hertz(coefficients(mat_[i], walls_[wc_entry_[k].wall].material()).e_star_pa, r_[i], overlap);
      f[i] = std::max(f[i], fn);
    }
  }
  return f;
}

std::size_t Engine::memory_bytes() const {
  std::size_t bytes = 0;
  for (const auto* v : {&x_,  &y_,  &z_,  &vx_, &vy_, &vz_, &wx_,    &wy_,    &wz_,      &fx_,      &fy_,
                        &fz_, &tx_, &ty_, &tz_, &r_,  &m_,  &inv_m_, &inv_i_, &x_build_, &y_build_, &z_build_}) {
    bytes += v->capacity() * sizeof(double);
  }
  bytes += mat_.capacity() + removed_.capacity() + id_.capacity() * sizeof(std::uint64_t);
  bytes += (nb_offset_.capacity() + nb_j_.capacity() + nb_i_.capacity()) * sizeof(std::uint32_t) +
           nb_hist_.capacity() * sizeof(ContactHistory) + nb_active_.capacity() +
           nb_const_.capacity() * sizeof(PairConstants);
  bytes += wc_offset_.capacity() * sizeof(std::uint32_t) + wc_entry_.capacity() * sizeof(WallEntry) +
           wc_hist_.capacity() * sizeof(ContactHistory) + wc_active_.capacity() +
           wc_plane_.capacity() * sizeof(TrianglePlane);
  for (const auto& s : scratch_) bytes += 6 * s.fx.capacity() * sizeof(double);
  return bytes;
}

}  // namespace afsd::dem
