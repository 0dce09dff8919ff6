#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "granular_analysis/core/statistics.hpp"

using namespace granular_analysis;

namespace {

// Probability mass of Student's t density in [-t, t], by Simpson's rule.
double t_central_probability(double t, double nu) {
  const double norm =
      std::exp(std::lgamma((nu + 1) / 2) - std::lgamma(nu / 2)) / std::sqrt(nu * std::numbers::pi);
  const auto density = [&](double x) { return norm * std::pow(1 + x * x / nu, -(nu + 1) / 2); };
  const int n = 20000;
  const double h = t / n;
  double sum = density(0.0) + density(t);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * density(i * h);
  return 2.0 * sum * h / 3.0;
}

}  // namespace

TEST(StudentT, QuantileHoldsNinetyFivePercent) {
  for (std::size_t dof : {1, 2, 3, 4, 5, 7, 10, 20, 30, 31, 50, 200})
    EXPECT_NEAR(t_central_probability(student_t_975(dof), static_cast<double>(dof)), 0.95, 2e-5)
        << "dof " << dof;
}

TEST(StudentT, DecreasesTowardsTheNormalQuantile) {
  for (std::size_t dof = 1; dof < 100; ++dof) EXPECT_GT(student_t_975(dof), student_t_975(dof + 1));
  EXPECT_NEAR(student_t_975(100000000), 1.959964, 1e-6);
}

TEST(FrameBlocks, ShareBoundaryFramesAndOwnEachFrameOnce) {
  const FrameBlocks blocks = split_frames(401, 8);
  ASSERT_EQ(blocks.count(), 8u);
  EXPECT_EQ(blocks.edges.front(), 0u);
  EXPECT_EQ(blocks.edges.back(), 400u);
  std::size_t owned = 0;
  for (std::size_t b = 0; b < blocks.count(); ++b) {
    EXPECT_EQ(blocks.edges[b + 1] - blocks.edges[b], 50u);
    owned += blocks.owned_end(b) - blocks.owned_begin(b);
  }
  EXPECT_EQ(owned, 401u);
}

TEST(BlockStatistics, IntervalOfKnownBlockValues) {
  const std::vector<double> values{1.0, 2.0, 3.0, 4.0};
  // sd = sqrt(5/3), t_{3,0.975} = 3.1824
  EXPECT_NEAR(ci95_of_blocks(values), 3.1824 * std::sqrt(5.0 / 3.0) / 2.0, 1e-12);
  const FrameBlocks blocks = split_frames(9, 4);
  const std::vector<double> frames{0, 0, 1, 1, 2, 2, 3, 3, 3};
  const std::vector<double> means = block_means(frames, blocks);
  EXPECT_EQ(means, (std::vector<double>{0, 1, 2, 3}));
}
