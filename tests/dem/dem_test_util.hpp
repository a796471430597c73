// Small set-ups shared by the DEM tests.
#pragma once

#include <cmath>

#include "models/dem/engine.hpp"

namespace afsd::dem::test {

// Overlap at which a sphere of radius r resting on a wall of the same material carries its weight.
inline double resting_overlap_m(const Engine& e, double radius_m, double mass_kg, double g_m_s2) {
  const double e_star = e.coefficients(0, 0).e_star_pa;
  return std::pow(mass_kg * g_m_s2 / (4.0 / 3.0 * e_star * std::sqrt(radius_m)), 2.0 / 3.0);
}

inline double sphere_mass_kg(double density, double r) { return density * 4.0 / 3.0 * kPi * r * r * r; }

}  // namespace afsd::dem::test
