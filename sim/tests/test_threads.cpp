// Threads of the step: the force loop, neighbour list and integrator split into chunks give the
// same physics as one thread (forces equal to rounding, the same neighbour list), and a fixed
// thread count gives bit-identical trajectories.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dense_system.hpp"
#include "granular_sim/packing.hpp"
#include "granular_sim/parallel.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

namespace {

// The dense packing of dense_system.hpp (14 d cell at phi 0.3, squeezed to phi ~ 0.52), with
// its forces computed on `threads` threads.
granular::System dense_system(int threads) {
  granular::System s = granular::testing::dense_system({});
  s.threads = threads;
  s.compute_forces();
  return s;
}

using granular::testing::max_abs;

TEST(Threads, ForcesMatchOneThread) {
  const granular::System one = dense_system(1);
  ASSERT_GT(one.p.n, 1500u);
  ASSERT_GT(one.contacts(), static_cast<std::int64_t>(one.p.n));  // really dense
  for (int threads : {2, 3, 4}) {
    const granular::System many = dense_system(threads);
    EXPECT_EQ(many.neighbours.entries(), one.neighbours.entries());
    EXPECT_EQ(many.contacts(), one.contacts());
    const double scale_f = max_abs(one.p.f), scale_t = max_abs(one.p.torque);
    double df = 0.0, dt = 0.0;
    for (std::size_t k = 0; k < one.p.f.size(); ++k) {
      df = std::max(df, std::abs(many.p.f[k] - one.p.f[k]));
      dt = std::max(dt, std::abs(many.p.torque[k] - one.p.torque[k]));
    }
    EXPECT_LT(df, 1e-12 * scale_f) << threads << " threads";
    EXPECT_LT(dt, 1e-12 * scale_t) << threads << " threads";
    EXPECT_NEAR(many.elastic_energy(), one.elastic_energy(), 1e-12 * one.elastic_energy());
  }
}

TEST(Threads, FixedCountIsBitIdenticalAndCloseToOneThread) {
  granular::System a = dense_system(2), b = dense_system(2), one = dense_system(1);
  for (int k = 0; k < 200; ++k) {
    a.advance();
    b.advance();
    one.advance();
  }
  EXPECT_EQ(a.p.x, b.p.x);
  EXPECT_EQ(a.p.v, b.p.v);
  EXPECT_EQ(a.p.w, b.p.w);
  EXPECT_EQ(a.budget.work_shear, b.budget.work_shear);
  // Over 200 steps the rounding differences of the force sums have not grown beyond 1e-9 d.
  double dx = 0.0;
  for (std::size_t k = 0; k < a.p.x.size(); ++k) dx = std::max(dx, std::abs(a.p.x[k] - one.p.x[k]));
  EXPECT_LT(dx, 1e-9);
  EXPECT_GT(a.neighbours.builds(), 1);  // the rebuild path ran with threads as well
}

// --threads auto's rule: a larger count wins only by the margin; ties and noise keep the smaller.
TEST(Threads, AutoRuleNeedsTheMargin) {
  using granular::pick_threads;
  const std::vector<double> one{1.0};
  EXPECT_EQ(pick_threads(one), 0u);
  EXPECT_EQ(pick_threads(std::vector<double>{1.0, 0.95}), 0u);   // 1.05x: within the margin
  EXPECT_EQ(pick_threads(std::vector<double>{1.0, 0.90}), 1u);   // 1.11x
  EXPECT_EQ(pick_threads(std::vector<double>{1.0, 2.30}), 0u);   // slower
  EXPECT_EQ(pick_threads(std::vector<double>{1.0, 0.60, 0.57}), 1u);  // 4 threads 1.05x over 2
  EXPECT_EQ(pick_threads(std::vector<double>{1.0, 0.95, 0.50}), 2u);  // 2 no gain, 4 does
  EXPECT_EQ(pick_threads(std::vector<double>{1.0, 0.80}, 1.5), 0u);   // the margin is a parameter
}

// Timing thread counts runs copies: the state, the step and the list of the system are untouched,
// and every count gets a finite, positive step time.
TEST(Threads, TimingLeavesTheStateAlone) {
  granular::System s = dense_system(1);
  const granular::System before = s;
  const std::vector<int> counts{1, 2};
  const std::vector<double> t = s.time_threads(counts, 3, 2);
  ASSERT_EQ(t.size(), counts.size());
  for (double x : t) EXPECT_TRUE(std::isfinite(x) && x > 0.0) << x;
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(s.step, before.step);
  EXPECT_EQ(s.p.x, before.p.x);
  EXPECT_EQ(s.p.v, before.p.v);
  EXPECT_EQ(s.p.f, before.p.f);
  EXPECT_EQ(s.neighbours.builds(), before.neighbours.builds());
  EXPECT_EQ(s.budget.work_shear, before.budget.work_shear);
  // And the system steps on exactly as one never timed.
  granular::System twin = before;
  s.advance();
  twin.advance();
  EXPECT_EQ(s.p.x, twin.p.x);
  EXPECT_EQ(s.p.v, twin.p.v);
}

}  // namespace
