#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "granular_analysis/core/fit.hpp"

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

TEST(FitThroughOrigin, RecoversTheSlopeOfAProportionalLawAndIsPulledByAnIntercept) {
  std::vector<double> t, msd, shifted;
  for (int k = 1; k <= 10; ++k) {
    t.push_back(100.0 * k);
    msd.push_back(2.0 * 3e-4 * t.back());
    shifted.push_back(0.1 + msd.back());
  }
  EXPECT_NEAR(fit_through_origin(t, msd) / 2.0, 3e-4, 1e-16);
  // sum t 0.1 / sum t^2 = 0.1 * 5500 / (1e4 * 385) added to the slope.
  EXPECT_NEAR(fit_through_origin(t, shifted), 6e-4 + 0.1 * 5500.0 / 3.85e6, 1e-15);
  EXPECT_THROW(fit_through_origin(std::vector<double>{0.0}, std::vector<double>{1.0}),
               std::invalid_argument);
}

TEST(FitMsd, PaperFormThroughTheOriginAndInterceptFormBeside) {
  // msd = a + 2 D t: the intercept form recovers D exactly, the paper's form absorbs a into D.
  const double D = 2e-4, a = 0.05;
  std::vector<double> t, msd;
  for (int k = 1; k <= 8; ++k) {
    t.push_back(250.0 * k);
    msd.push_back(a + 2.0 * D * t.back());
  }
  const MsdFit fit = fit_msd(t, msd, {msd, msd}, true);
  EXPECT_NEAR(fit.D_intercept_form, D, 1e-15);
  EXPECT_NEAR(fit.intercept, a, 1e-12);
  double st = 0.0, stt = 0.0;
  for (const double x : t) {
    st += x;
    stt += x * x;
  }
  EXPECT_NEAR(fit.D, D + a * st / (2.0 * stt), 1e-15);
  ASSERT_EQ(fit.D_blocks.size(), 2u);
  ASSERT_EQ(fit.D_intercept_form_blocks.size(), 2u);
  EXPECT_DOUBLE_EQ(fit.D_blocks[1], fit.D);
  EXPECT_DOUBLE_EQ(fit.D_intercept_form_blocks[0], fit.D_intercept_form);
  EXPECT_LT(fit.alpha, 1.0);  // an intercept bends the log-log curve below a slope of 1
}
