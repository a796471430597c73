// Particle and wall materials and the per-pair contact coefficients derived from them.
// Contact law: Hertz normal force (Eq. 4 of Nan et al.), Mindlin tangential spring, EPSD rolling
// resistance of Ai et al. (Eqs. 5-9). Table 2 of the paper gives the defaults.
#pragma once

#include <vector>

namespace afsd::dem {

struct Material {
  double density_kg_m3 = 2700.0;             // Table 2
  double youngs_modulus_pa = 680e6;          // Table 2 (already scaled 1/100 by the paper)
  double poisson_ratio = 0.3;                // not in Table 2; 0.3 as in the LIGGGHTS deck
  double friction = 0.5;                     // mu, Table 2
  double restitution = 0.25;                 // e, Table 2
  double rolling_friction = 0.4;             // mu_r, Table 2
  double rolling_stiffness_prefactor = 3.0;  // the 3 of Eq. (9) as printed (Ai et al. use 2.25)
  double rolling_damping_ratio = 0.3;        // eta of Eq. (8); Ai et al. suggest 0.3
};

// Table 2 of the paper: powder A (aluminium), particle-wall the same as particle-particle.
inline Material table2_material() { return Material{}; }

// Everything a contact between two materials needs, precomputed once per material pair.
struct PairCoefficients {
  double e_star_pa = 0.0;         // E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2)
  double g_star_pa = 0.0;         // G* = 1 / (2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2)
  double friction = 0.0;          // mu (mean of the two materials)
  double rolling_friction = 0.0;  // mu_r
  double damping_ratio = 0.0;     // zeta: gamma = 2 zeta sqrt(m* S), from the restitution coefficient
  double rolling_stiffness_prefactor = 3.0;
  double rolling_damping_ratio = 0.0;
  // Square roots the contact law needs every time, computed once.
  double sqrt_2_e_star = 0.0;           // sqrt(2 E*): S_n = 2 E* a
  double sqrt_8_g_star = 0.0;           // sqrt(8 G*): S_t = 8 G* a
  double sqrt_rolling_stiffness = 0.0;  // sqrt(c_r 2 E*): k_r = c_r (2 E* a) mu_r^2 R*^2
};

PairCoefficients pair_coefficients(const Material& a, const Material& b);

// The damping ratio zeta for which a Hertz contact with viscous force 2 zeta sqrt(m* S_n) v_n
// (S_n = dF_n/d delta = 2 E* sqrt(R* delta)) and no tensile force rebounds with restitution e.
// In this form e does not depend on impact speed, sizes or stiffness, so zeta(e) is found once from
// the dimensionless equation u'' = -max(0, u^1.5 + 2 sqrt(1.5) zeta u^0.25 u') by bisection.
double damping_ratio_for_restitution(double restitution);
// The restitution the same dimensionless equation gives for zeta (the inverse, used in tests).
double restitution_for_damping_ratio(double zeta);

// Rayleigh time of the smallest particle: t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
double rayleigh_time_s(const Material& m, double radius_m);

}  // namespace afsd::dem
