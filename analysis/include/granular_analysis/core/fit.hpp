#pragma once
// Least-squares fits of MSD curves over a lag window.
#include <limits>
#include <span>
#include <vector>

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

// y = slope * x, least squares through the origin: slope = sum x y / sum x^2. Needs some x != 0.
double fit_through_origin(std::span<const double> x, std::span<const double> y);

// An MSD curve fitted over a lag window, for the whole measuring window and for each block, in
// two forms: the paper's msd = 2 D t (through the origin, Eq. 2 of Artoni et al.), which the
// figures use, and msd = a + 2 D t, whose intercept a absorbs the short-time (ballistic, caged)
// part, reported beside it.
struct MsdFit {
  double D = 0.0;  // msd = 2 D t
  std::vector<double> D_blocks;
  double D_intercept_form = 0.0;  // slope / 2 of msd = a + 2 D t
  double intercept = 0.0;         // a
  std::vector<double> D_intercept_form_blocks;
  double alpha = std::numeric_limits<double>::quiet_NaN();  // log-log slope (diagonal only)
  std::vector<double> alpha_blocks;  // only when every block's values are positive
};

// lag_times and msd: the fitted lags; block_msd[b]: block b's MSD at the same lags. With
// `diagonal`, alpha from fit_power_law (the values must then be positive).
MsdFit fit_msd(std::span<const double> lag_times, std::span<const double> msd,
               const std::vector<std::vector<double>>& block_msd, bool diagonal);

}  // namespace granular_analysis
