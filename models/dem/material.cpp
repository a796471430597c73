#include "models/dem/material.hpp"

#include <algorithm>
#include <cmath>

namespace afsd::dem {

PairCoefficients pair_coefficients(const Material& a, const Material& b) {
  PairCoefficients c;
  c.e_star_pa = 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus_pa +
                       (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus_pa);
  c.g_star_pa = 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus_pa +
                       2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus_pa);
  c.friction = 0.5 * (a.friction + b.friction);
  c.rolling_friction = 0.5 * (a.rolling_friction + b.rolling_friction);
  c.damping_ratio = damping_ratio_for_restitution(0.5 * (a.restitution + b.restitution));
  c.rolling_stiffness_prefactor = 0.5 * (a.rolling_stiffness_prefactor + b.rolling_stiffness_prefactor);
  c.rolling_damping_ratio = 0.5 * (a.rolling_damping_ratio + b.rolling_damping_ratio);
  c.sqrt_2_e_star = std::sqrt(2.0 * c.e_star_pa);
  c.sqrt_8_g_star = std::sqrt(8.0 * c.g_star_pa);
  c.sqrt_rolling_stiffness = std::sqrt(c.rolling_stiffness_prefactor * 2.0 * c.e_star_pa);
  return c;
}

double restitution_for_damping_ratio(double zeta) {
  // Dimensionless Hertz impact: overlap u, time s, impact speed 1. RK4 with a fixed step of 1e-3 is far more
  // accurate than needed (the contact lasts about 3.2 time units). Once the clamped force is zero the
  // sphere coasts out, so every zeta rebounds.
  const double c = 2.0 * std::sqrt(1.5) * zeta;
  auto accel = [c](double u, double v) {
    if (u <= 0.0) return 0.0;
    const double sqrt_u = std::sqrt(u);
    return -std::max(0.0, u * sqrt_u + c * std::sqrt(sqrt_u) * v);  // u^1.5 + c u^0.25 v
  };
  double u = 0.0, v = 1.0;
  const double h = 1e-3;
  for (int i = 0; i < 1000000; ++i) {
    const double k1u = v, k1v = accel(u, v);
    const double k2u = v + 0.5 * h * k1v, k2v = accel(u + 0.5 * h * k1u, v + 0.5 * h * k1v);
    const double k3u = v + 0.5 * h * k2v, k3v = accel(u + 0.5 * h * k2u, v + 0.5 * h * k2v);
    const double k4u = v + h * k3v, k4v = accel(u + h * k3u, v + h * k3v);
    const double u_next = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    const double v_next = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (u_next <= 0.0 && i > 0) return -v_next;
    u = u_next;
    v = v_next;
  }
  return -v;
}

double damping_ratio_for_restitution(double restitution) {
  if (restitution >= 1.0) return 0.0;
  double lo = 0.0, hi = 4.0;  // e(0) = 1, e(4) ~ 0
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (restitution_for_damping_ratio(mid) > restitution ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double rayleigh_time_s(const Material& m, double radius_m) {
  const double shear_modulus_pa = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
  return 3.14159265358979323846 * radius_m * std::sqrt(m.density_kg_m3 / shear_modulus_pa) /
         (0.1631 * m.poisson_ratio + 0.8766);
}

}  // namespace afsd::dem
