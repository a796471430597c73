// The contact law, one function for particle-particle and particle-wall contacts, so both are the
// same physics. Pure, inline and without branches (the Coulomb and rolling limits are selects): it
// is the innermost loop of the engine, which runs it over packed batches of touching pairs and needs
// the compiler to vectorise it across contacts.
//
//  normal:     F_n = 4 E* a^3 / (3 R*), a = sqrt(R* delta)             (Eq. 4, Hertz)
//              damping 2 zeta sqrt(m* S_n) v_n, S_n = 2 E* a, zeta from e (see material.hpp)
//  tangential: Mindlin spring S_t = 8 G* a on the accumulated tangential displacement xi, damping
//              2 zeta sqrt(m* S_t) v_t, Coulomb limit |F_t| <= mu F_n (xi truncated while sliding)
//  rolling:    M_r = M_r^k + M_r^d                                      (Eq. 5, EPSD of Ai et al.)
//              M_r^k incremented by -k_r omega_r dt                      (Eq. 6)
//              |M_r^k| <= mu_r R_r F_n, R_r = R*                         (Eq. 7)
//              M_r^d = -2 eta sqrt(I_r k_r) omega_r, only below the limit (Eq. 8)
//              k_r = c_r k_n mu_r^2 R_r^2, c_r = 3 as printed, k_n = S_n   (Eq. 9)
#pragma once

#include <algorithm>
#include <cmath>

#include "models/dem/material.hpp"
#include "models/dem/vec3.hpp"

namespace afsd::dem {

// History of one contact, kept with the neighbour list: tangential displacement xi (m) and the
// elastic rolling torque M_r^k (N m), both seen from the first body of the pair.
struct ContactHistory {
  double xi_m[3] = {0, 0, 0};
  double rolling_torque_nm[3] = {0, 0, 0};
};

struct ContactInput {
  Vec3 normal;                  // unit, from body i towards body j (or the wall)
  double overlap_m;             // delta > 0
  double r_eff_m;               // R*
  double sqrt_m_eff;            // sqrt(m*), m* = m_i m_j / (m_i + m_j)
  double sqrt_rolling_inertia;  // sqrt(I_r), I_r of Eq. (8)
  Vec3 v_rel_m_s;               // velocity of i's contact point minus j's
  Vec3 w_rel_rad_s;             // omega_i - omega_j
  double dt_s;
};

struct ContactResult {
  Vec3 force_on_i_n;            // normal + tangential
  Vec3 rolling_torque_on_i_nm;  // M_r of Eq. (5); body j gets the opposite
  double normal_force_n;        // F_n >= 0, for probes and the Coulomb check
};

inline ContactResult hertz_mindlin_epsd(const ContactInput& in, const PairCoefficients& c, ContactHistory& h) {
  const Vec3& n = in.normal;
  const double a_m = std::sqrt(in.r_eff_m * in.overlap_m);  // contact radius
  const double sqrt_a = std::sqrt(a_m);
  const double sqrt_m = in.sqrt_m_eff;
  // Eq. (4): 4 E* a^3 / (3 R*) = 4/3 E* a delta.
  const double f_elastic_n = (4.0 / 3.0) * c.e_star_pa * a_m * in.overlap_m;
  const double s_n = 2.0 * c.e_star_pa * a_m;
  const double s_t = 8.0 * c.g_star_pa * a_m;
  const double gamma_n = 2.0 * c.damping_ratio * sqrt_m * c.sqrt_2_e_star * sqrt_a;  // 2 zeta sqrt(m* S_n)
  const double gamma_t = 2.0 * c.damping_ratio * sqrt_m * c.sqrt_8_g_star * sqrt_a;  // 2 zeta sqrt(m* S_t)

  const double v_n = dot(in.v_rel_m_s, n);                        // > 0 while approaching
  const double f_n = std::max(0.0, f_elastic_n + gamma_n * v_n);  // no tension: spheres do not stick

  // Tangential: keep xi in the current tangent plane (the contact frame turns), then add v_t dt.
  const Vec3 v_t = in.v_rel_m_s - v_n * n;
  Vec3 xi{h.xi_m[0], h.xi_m[1], h.xi_m[2]};
  xi -= dot(xi, n) * n;
  xi += v_t * in.dt_s;
  Vec3 f_t = -s_t * xi - gamma_t * v_t;
  const double f_t_max = c.friction * f_n;
  const double f_t2 = dot(f_t, f_t);
  // Sliding: the force sits on the Coulomb limit and the spring keeps only what that force needs.
  // Both outcomes are computed for every contact and one is selected (where not selected, the
  // scaled one may be 0/0).
  const bool sliding = f_t2 > f_t_max * f_t_max;
  f_t = select(sliding, f_t * (f_t_max / std::sqrt(f_t2)), f_t);
  xi = select(sliding, (f_t + gamma_t * v_t) * (-1.0 / s_t), xi);
  h.xi_m[0] = xi.x;
  h.xi_m[1] = xi.y;
  h.xi_m[2] = xi.z;

  // Rolling (EPSD): only the rolling part of the relative spin; twisting is not resisted.
  const Vec3 w_r = in.w_rel_rad_s - dot(in.w_rel_rad_s, n) * n;
  const double k_r = c.rolling_stiffness_prefactor * s_n * c.rolling_friction * c.rolling_friction * in.r_eff_m *
                     in.r_eff_m;  // Eq. (9)
  Vec3 m_k{h.rolling_torque_nm[0], h.rolling_torque_nm[1], h.rolling_torque_nm[2]};
  m_k -= dot(m_k, n) * n;
  m_k -= w_r * (k_r * in.dt_s);                                // Eq. (6), incremental
  const double m_max = c.rolling_friction * in.r_eff_m * f_n;  // Eq. (7)
  const double m_k2 = dot(m_k, m_k);
  // Fully mobilised: plastic rolling, no viscous term; below the limit Eq. (8), with
  // sqrt(k_r) = sqrt(c_r 2 E*) mu_r R* sqrt(a).
  const bool plastic = m_k2 > m_max * m_max;
  m_k = select(plastic, m_k * (m_max / std::sqrt(m_k2)), m_k);
  const double sqrt_k_r = c.sqrt_rolling_stiffness * c.rolling_friction * in.r_eff_m * sqrt_a;
  Vec3 m_r = select(plastic, m_k, m_k - w_r * (2.0 * c.rolling_damping_ratio * in.sqrt_rolling_inertia * sqrt_k_r));
  h.rolling_torque_nm[0] = m_k.x;
  h.rolling_torque_nm[1] = m_k.y;
  h.rolling_torque_nm[2] = m_k.z;

  return {f_t - f_n * n, m_r, f_n};
}

}  // namespace afsd::dem
