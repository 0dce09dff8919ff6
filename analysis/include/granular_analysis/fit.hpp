#pragma once
// Least-squares fits of MSD curves over a lag window.
#include <span>

namespace granular_analysis {

struct LineFit {
  double intercept = 0.0;
  double slope = 0.0;
};

// y = intercept + slope * x. The intercept absorbs the short-time (ballistic, caged) part of an
// MSD, so that the slope measures the long-time growth only. Needs >= 2 distinct x.
LineFit fit_line(std::span<const double> x, std::span<const double> y);

struct PowerLawFit {
  double prefactor = 0.0;
  double exponent = 0.0;
};

// y = prefactor * x^exponent, by a straight line in log y against log x. Needs x, y > 0.
PowerLawFit fit_power_law(std::span<const double> x, std::span<const double> y);

}  // namespace granular_analysis
