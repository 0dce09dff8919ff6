#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "granular_analysis/fit.hpp"

using namespace granular_analysis;

TEST(FitLine, RecoversSlopeAndInterceptOfExactLine) {
  // Lags in time units are large next to the intercept, as in a real MSD.
  std::vector<double> t, msd;
  for (int k = 1; k <= 20; ++k) {
    t.push_back(500.0 * k);
    msd.push_back(0.3 + 2.0 * 4e-4 * t.back());
  }
  const LineFit fit = fit_line(t, msd);
  EXPECT_NEAR(fit.slope / 2.0, 4e-4, 1e-15);
  EXPECT_NEAR(fit.intercept, 0.3, 1e-10);
}

TEST(FitLine, LeastSquaresOfSymmetricNoiseKeepsTheLine) {
  // Residuals +e, -e, -e, +e are orthogonal to 1 and to x - mean(x): the fit ignores them.
  const std::vector<double> x{1, 2, 3, 4};
  const std::vector<double> y{1 + 0.1, 2 - 0.1, 3 - 0.1, 4 + 0.1};
  const LineFit fit = fit_line(x, y);
  EXPECT_NEAR(fit.slope, 1.0, 1e-12);
  EXPECT_NEAR(fit.intercept, 0.0, 1e-12);
}

TEST(FitLine, RejectsDegenerateInput) {
  EXPECT_THROW(fit_line(std::vector<double>{1.0}, std::vector<double>{1.0}), std::invalid_argument);
  EXPECT_THROW(fit_line(std::vector<double>{2.0, 2.0}, std::vector<double>{1.0, 3.0}),
               std::invalid_argument);
}

TEST(FitPowerLaw, RecoversExponentAndPrefactor) {
  std::vector<double> t, msd;
  for (int k = 2; k <= 30; ++k) {
    t.push_back(k * 0.5);
    msd.push_back(0.04 * std::pow(t.back(), 1.37));
  }
  const PowerLawFit fit = fit_power_law(t, msd);
  EXPECT_NEAR(fit.exponent, 1.37, 1e-12);
  EXPECT_NEAR(fit.prefactor, 0.04, 1e-12);
}

TEST(FitPowerLaw, RejectsNonPositiveValues) {
  EXPECT_THROW(fit_power_law(std::vector<double>{1, 2}, std::vector<double>{1, -1}),
               std::invalid_argument);
}
