#pragma once
// Derived contact constants. Reduced units: d = 1, m = 1 (mass of a sphere of diameter d),
// k_n = 1, so tau_s = sqrt(m/k_n) = 1. This header is the only place the formulas linking the
// restitution coefficient, damping rate and contact time live.
#include <cmath>
#include <numbers>

namespace granular {

// Mass of a sphere of diameter d in these units (density 6/pi).
inline double sphere_mass(double diameter) { return diameter * diameter * diameter; }

// Damping rate gamma_n (per unit effective mass) giving restitution e for a pair of effective
// mass m_eff: the linear spring-dashpot m_eff delta'' = -k_n delta - m_eff gamma_n delta'.
inline double gamma_n_for(double restitution, double k_n, double m_eff) {
  const double ln_e = std::log(restitution);
  return 2.0 * std::abs(ln_e) * std::sqrt(k_n / m_eff) /
         std::sqrt(std::numbers::pi * std::numbers::pi + ln_e * ln_e);
}

// Duration of a binary collision (time from touch to separation at delta = 0).
inline double contact_time(double k_n, double m_eff, double gamma_n) {
  return std::numbers::pi / std::sqrt(k_n / m_eff - 0.25 * gamma_n * gamma_n);
}

// Restitution actually realised by a damping rate gamma_n on a pair of effective mass m_eff.
inline double restitution_for(double gamma_n, double k_n, double m_eff) {
  return std::exp(-0.5 * gamma_n * contact_time(k_n, m_eff, gamma_n));
}

// The reference pair: two spheres of diameter d, m_eff = 1/2.
inline constexpr double reference_m_eff = 0.5;

}  // namespace granular
