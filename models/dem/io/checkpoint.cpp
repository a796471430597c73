#include "models/dem/io/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <type_traits>
#include <vector>

namespace afsd::dem {

namespace {

constexpr char kMagic[8] = {'A', 'F', 'S', 'D', 'D', 'E', 'M', 'C'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  Reader(std::istream& in, std::string origin) : in_(in), origin_(std::move(origin)) {}
  template <class T>
  T pod(const char* what) {
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_) fail(std::string("truncated while reading ") + what);
    return v;
  }
  template <class T>
  void vec(std::vector<T>& v, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n > (1ull << 34) / sizeof(T)) fail(std::string("implausible length of ") + what);
    // Grown as the bytes arrive: a damaged length in a small file costs one chunk before
    // "truncated", not gigabytes up front (tests/fuzz/fuzz_dem_checkpoint asked for 11.8 GB).
    constexpr std::uint64_t kChunk = (std::uint64_t{1} << 20) / sizeof(T) + 1;
    v.clear();
    while (v.size() < n) {
      const std::size_t have = v.size();
      const std::size_t more = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, n - have));
      v.resize(have + more);
      in_.read(reinterpret_cast<char*>(v.data() + have), static_cast<std::streamsize>(more * sizeof(T)));
      if (!in_) fail(std::string("truncated while reading ") + what);
    }
  }
  std::string str(const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n > 4096) fail(std::string("implausible length of ") + what);
    std::string s(n, '\0');
    in_.read(s.data(), static_cast<std::streamsize>(n));
    if (!in_) fail(std::string("truncated while reading ") + what);
    return s;
  }
  [[noreturn]] void fail(const std::string& what) const { throw io::CheckpointError(origin_ + ": " + what); }

 private:
  std::istream& in_;
  std::string origin_;
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string fmt(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << '(' << v.x << ", " << v.y << ", " << v.z << ')';
  return s.str();
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Radii drawn from the distribution's class diameters; the slack covers their halving only.
constexpr double kRadiusSlack = 1e-9;

}  // namespace

struct CheckpointAccess {
  static void save(const Engine& e, std::ostream& out) {
    Writer w(out);
    out.write(kMagic, sizeof(kMagic));
    w.pod(io::kCheckpointVersion);
    w.pod(kByteOrderMark);
    // What the case must match.
    w.pod<std::uint64_t>(e.config_.materials.size());
    for (const auto& m : e.config_.materials) w.pod(m);
    w.pod(e.dt_s_);
    w.pod(e.config_.skin_m);
    w.pod(e.config_.gravity_m_s2);
    w.pod<std::uint64_t>(e.walls_.size());
    for (const auto& wall : e.walls_) {
      w.str(wall.name());
      w.pod<std::uint64_t>(wall.geometry().index());
      w.pod<std::uint64_t>(wall.primitive_count());
      w.pod<std::int64_t>(wall.material());
    }
    // State.
    w.pod(e.step_);
    w.pod(e.next_id_);
    for (const auto* v : {&e.x_,  &e.y_,     &e.z_,     &e.vx_,      &e.vy_,      &e.vz_,     &e.wx_, &e.wy_,
                          &e.wz_, &e.fx_,    &e.fy_,    &e.fz_,      &e.tx_,      &e.ty_,     &e.tz_, &e.r_,
                          &e.m_,  &e.inv_m_, &e.inv_i_, &e.x_build_, &e.y_build_, &e.z_build_}) {
      w.vec(*v);
    }
    w.vec(e.mat_);
    w.vec(e.removed_);
    w.vec(e.id_);
    w.vec(e.nb_offset_);
    w.vec(e.nb_j_);
    w.vec(e.nb_hist_);
    w.vec(e.nb_active_);
    w.vec(e.nb_const_);
    w.vec(e.wc_offset_);
    w.vec(e.wc_entry_);
    w.vec(e.wc_hist_);
    w.vec(e.wc_active_);
    w.pod<std::uint8_t>(e.rebuild_pending_ ? 1 : 0);
    w.pod(e.wall_disp_since_build_m_);
    w.pod(e.rebuilds_);
    w.pod<std::uint64_t>(e.pair_contacts_);
    w.pod<std::uint64_t>(e.wall_contacts_);
    w.pod(e.cell_m_);
    w.pod(e.nx_);
    w.pod(e.ny_);
    w.pod(e.nz_);
    for (const auto& wall : e.walls_) {
      w.pod(wall.angle_rad());
      w.pod(wall.offset_m());
      w.pod(wall.motion());
      w.pod(wall.force_n());
      w.pod(wall.torque_nm());
      w.pod(wall.step_force_n());
      w.pod(wall.step_torque_nm());
      w.pod(wall.load_steps());
    }
    if (!out) throw io::CheckpointError("checkpoint: write failed");
  }

  // Each particle's values, so a damaged or foreign file is refused here with its index and field
  // rather than blowing up in the first steps or filling the case with a particle it cannot hold.
  static void check_particles(const Engine& e, const Reader& r, const io::ParticleBounds& b) {
    for (std::size_t i = 0; i < e.x_.size(); ++i) {
      const auto particle = [&](const std::string& what) { r.fail("particle " + std::to_string(i) + ": " + what); };
      const Vec3 x{e.x_[i], e.y_[i], e.z_[i]};
      if (!finite(x)) particle("position " + fmt(x) + " m is not finite");
      const Vec3 v{e.vx_[i], e.vy_[i], e.vz_[i]};
      if (!finite(v)) particle("velocity " + fmt(v) + " m/s is not finite");
      const Vec3 w{e.wx_[i], e.wy_[i], e.wz_[i]};
      if (!finite(w)) particle("angular velocity " + fmt(w) + " rad/s is not finite");
      const double radius_m = e.r_[i];
      if (!std::isfinite(radius_m) || radius_m <= 0.0) particle("radius " + fmt(radius_m) + " m is not > 0");
      const double density_kg_m3 = e.m_[i] / (4.0 / 3.0 * kPi * radius_m * radius_m * radius_m);
      if (!std::isfinite(density_kg_m3) || density_kg_m3 <= 0.0) {
        particle("density " + fmt(density_kg_m3) + " kg/m^3 (mass " + fmt(e.m_[i]) + " kg) is not > 0");
      }
      if (e.removed_[i] != 0) continue;  // taken out before the next step: no longer in the case
      if (radius_m < b.min_radius_m * (1.0 - kRadiusSlack) || radius_m > b.max_radius_m * (1.0 + kRadiusSlack)) {
        particle("radius " + fmt(radius_m) + " m is outside the case's size distribution [" + fmt(b.min_radius_m) +
                 ", " + fmt(b.max_radius_m) + "] m");
      }
      if (x.x < b.domain_min_m.x || x.y < b.domain_min_m.y || x.z < b.domain_min_m.z || x.x > b.domain_max_m.x ||
          x.y > b.domain_max_m.y || x.z > b.domain_max_m.z) {
        particle("position " + fmt(x) + " m is outside the case's domain " + fmt(b.domain_min_m) + " to " +
                 fmt(b.domain_max_m) + " m");
      }
    }
  }

  static void load(Engine& e, std::istream& in, const std::string& origin, const io::ParticleBounds& bounds) {
    Reader r(in, origin);
    char magic[8] = {};
    in.read(magic, sizeof(magic));
    if (!in || std::memcmp(magic, kMagic, sizeof(magic)) != 0) r.fail("not an afsd-dem checkpoint (bad magic)");
    const auto version = r.pod<std::uint32_t>("version");
    if (version != io::kCheckpointVersion) {
      r.fail("checkpoint format version " + std::to_string(version) + ", this build reads version " +
             std::to_string(io::kCheckpointVersion));
    }
    if (r.pod<std::uint32_t>("byte order") != kByteOrderMark) r.fail("written on a machine of other byte order");
    const auto nmat = r.pod<std::uint64_t>("material count");
    if (nmat != e.config_.materials.size()) {
      r.fail("written for " + std::to_string(nmat) + " materials, the case has " +
             std::to_string(e.config_.materials.size()));
    }
    for (std::size_t k = 0; k < nmat; ++k) {
      const auto m = r.pod<Material>("material");
      if (std::memcmp(&m, &e.config_.materials[k], sizeof(Material)) != 0) {
        r.fail("material " + std::to_string(k) + " differs from the case's");
      }
    }
    const auto dt = r.pod<double>("time step");
    if (dt != e.dt_s_) r.fail("time step " + fmt(dt) + " s, the case has " + fmt(e.dt_s_) + " s");
    const auto skin = r.pod<double>("skin");
    if (skin != e.config_.skin_m) r.fail("skin " + fmt(skin) + " m, the case has " + fmt(e.config_.skin_m) + " m");
    const auto g = r.pod<Vec3>("gravity");
    if (std::memcmp(&g, &e.config_.gravity_m_s2, sizeof(Vec3)) != 0) r.fail("gravity differs from the case's");
    const auto nwalls = r.pod<std::uint64_t>("wall count");
    if (nwalls != e.walls_.size()) {
      r.fail("written for " + std::to_string(nwalls) + " walls, the case has " + std::to_string(e.walls_.size()));
    }
    static const char* kKinds[] = {"plane", "cylinder", "mesh"};
    for (std::size_t k = 0; k < nwalls; ++k) {
      const Wall& wall = e.walls_[k];
      const std::string name = r.str("wall name");
      if (name != wall.name())
        r.fail("wall " + std::to_string(k) + " is '" + name + "', the case has '" + wall.name() + "'");
      const auto kind = r.pod<std::uint64_t>("wall kind");
      if (kind != wall.geometry().index()) {
        r.fail("wall '" + name + "' is a " + (kind < 3 ? kKinds[kind] : "?") + ", the case has a " +
               kKinds[wall.geometry().index()]);
      }
      const auto prims = r.pod<std::uint64_t>("wall primitive count");
      if (prims != wall.primitive_count()) {
        r.fail("wall '" + name + "' has " + std::to_string(prims) + " triangles, the case's has " +
               std::to_string(wall.primitive_count()));
      }
      if (r.pod<std::int64_t>("wall material") != wall.material()) r.fail("wall '" + name + "' material differs");
    }
    e.step_ = r.pod<std::uint64_t>("step");
    e.next_id_ = r.pod<std::uint64_t>("next id");
    for (auto* v : {&e.x_,  &e.y_,     &e.z_,     &e.vx_,      &e.vy_,      &e.vz_,     &e.wx_, &e.wy_,
                    &e.wz_, &e.fx_,    &e.fy_,    &e.fz_,      &e.tx_,      &e.ty_,     &e.tz_, &e.r_,
                    &e.m_,  &e.inv_m_, &e.inv_i_, &e.x_build_, &e.y_build_, &e.z_build_}) {
      r.vec(*v, "particle arrays");
      if (v->size() != e.x_.size()) r.fail("particle arrays of unequal length");
    }
    r.vec(e.mat_, "materials");
    r.vec(e.removed_, "removal flags");
    r.vec(e.id_, "ids");
    r.vec(e.nb_offset_, "neighbour offsets");
    r.vec(e.nb_j_, "neighbours");
    r.vec(e.nb_hist_, "contact history");
    r.vec(e.nb_active_, "contact flags");
    r.vec(e.nb_const_, "pair constants");
    r.vec(e.wc_offset_, "wall offsets");
    r.vec(e.wc_entry_, "wall entries");
    r.vec(e.wc_hist_, "wall history");
    r.vec(e.wc_active_, "wall flags");
    const std::size_t n = e.x_.size();
    if (e.mat_.size() != n || e.removed_.size() != n || e.id_.size() != n) r.fail("particle arrays of unequal length");
    for (auto m : e.mat_) {
      if (m >= nmat) r.fail("particle material index out of range");
    }
    check_particles(e, r, bounds);
    // The lists are checked for consistency so that a damaged file cannot index out of bounds.
    if (e.nb_offset_.empty() || e.nb_offset_.size() > n + 1 || e.nb_offset_.back() != e.nb_j_.size() ||
        e.nb_hist_.size() != e.nb_j_.size() || e.nb_active_.size() != e.nb_j_.size() ||
        e.nb_const_.size() != e.nb_j_.size()) {
      r.fail("inconsistent neighbour list");
    }
    for (auto j : e.nb_j_) {
      if (j >= n) r.fail("neighbour index out of range");
    }
    if (e.wc_offset_.size() != e.nb_offset_.size() || e.wc_offset_.back() != e.wc_entry_.size() ||
        e.wc_hist_.size() != e.wc_entry_.size() || e.wc_active_.size() != e.wc_entry_.size()) {
      r.fail("inconsistent wall list");
    }
    // Each particle's range of a list starts where the previous one's ends: offsets that go back
    // (fuzz_dem_checkpoint: a wall offset past the entries) would index past the list.
    auto ranges_in_order = [](const auto& offsets) {
      return offsets.front() == 0 && std::is_sorted(offsets.begin(), offsets.end());
    };
    if (!ranges_in_order(e.nb_offset_)) r.fail("inconsistent neighbour list");
    if (!ranges_in_order(e.wc_offset_)) r.fail("inconsistent wall list");
    for (const auto& we : e.wc_entry_) {
      if (we.wall >= nwalls || we.primitive >= e.walls_[we.wall].primitive_count()) r.fail("wall entry out of range");
    }
    e.rebuild_pending_ = r.pod<std::uint8_t>("rebuild flag") != 0;
    // Particles added after the last rebuild are not in the lists yet.
    if (e.nb_offset_.size() != n + 1) e.rebuild_pending_ = true;
    e.wall_disp_since_build_m_ = r.pod<double>("wall displacement");
    e.rebuilds_ = r.pod<std::uint64_t>("rebuild count");
    e.pair_contacts_ = r.pod<std::uint64_t>("contact count");
    e.wall_contacts_ = r.pod<std::uint64_t>("wall contact count");
    e.cell_m_ = r.pod<double>("grid");
    e.nx_ = r.pod<int>("grid");
    e.ny_ = r.pod<int>("grid");
    e.nz_ = r.pod<int>("grid");
    for (auto& wall : e.walls_) {
      const auto angle = r.pod<double>("wall pose");
      const auto offset = r.pod<Vec3>("wall pose");
      wall.set_motion(r.pod<WallMotion>("wall motion"));
      wall.set_pose(angle, offset);
      const auto f = r.pod<Vec3>("wall load");
      const auto t = r.pod<Vec3>("wall load");
      const auto sf = r.pod<Vec3>("wall load");
      const auto st = r.pod<Vec3>("wall load");
      const auto steps = r.pod<std::uint64_t>("wall load");
      wall.restore_load(f, t, sf, st, steps);
    }
    if (!e.rebuild_pending_) {
      e.index_lists();
      for (std::size_t t = 1; t < e.scratch_.size(); ++t) {
        for (auto* v : {&e.scratch_[t].fx, &e.scratch_[t].fy, &e.scratch_[t].fz, &e.scratch_[t].tx, &e.scratch_[t].ty,
                        &e.scratch_[t].tz}) {
          v->assign(n, 0.0);
        }
      }
    }
  }
};

namespace io {

void save_checkpoint(const Engine& engine, std::ostream& out) { CheckpointAccess::save(engine, out); }

void save_checkpoint(const Engine& engine, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw CheckpointError(path + ": cannot write the file");
  CheckpointAccess::save(engine, out);
}

void load_checkpoint(Engine& engine, std::istream& in, const std::string& origin, const ParticleBounds& bounds) {
  CheckpointAccess::load(engine, in, origin, bounds);
}

void load_checkpoint(Engine& engine, const std::string& path, const ParticleBounds& bounds) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot open the file");
  CheckpointAccess::load(engine, in, path, bounds);
}

}  // namespace io
}  // namespace afsd::dem
