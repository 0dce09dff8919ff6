#pragma once
// Units, fit rules and JSON helpers shared by the analysis commands.
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

namespace granular_analysis {

inline constexpr double d = 1.0;                       // diameter scale: lengths are in d
inline constexpr double rho = 6.0 / std::numbers::pi;  // mass per volume of a sphere of diameter d, mass 1
inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// The fit rule of every MSD fit: at least min_fit_lags lags, each with at least
// min_intervals_per_lag non-overlapping intervals in the window.
inline constexpr std::size_t min_fit_lags = 3;
inline constexpr std::size_t min_intervals_per_lag = 4;

// v, or null where it is not finite.
nlohmann::json finite_or_null(double v);

// {"value": value, "ci95": ci95} (95% half-width), null where not finite.
nlohmann::json estimate(double value, double ci95);

}  // namespace granular_analysis
