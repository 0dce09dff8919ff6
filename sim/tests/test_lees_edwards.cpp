// Lees-Edwards boundaries: image sign, velocity jump at a crossing, and a contact that spans
// the boundary behaving exactly like the same contact in the interior (with its history kept
// across the crossing and across a neighbour-list rebuild).
#include <gtest/gtest.h>

#include <cmath>

#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

namespace {

TEST(LeesEdwards, ImageShiftSign) {
  granular::Cell cell{{10.0, 10.0, 10.0}, 0.1, 3.0};
  const double xi[3] = {5.0, 5.0, 9.8}, xj[3] = {2.0, 5.0, 0.1};
  double dx, dy, dz;
  // j's image above the top sits at x_j + offset = 5.0, z_j + Lz = 10.1.
  EXPECT_EQ(cell.separation(xi, xj, dx, dy, dz), 1);
  EXPECT_NEAR(dx, 0.0, 1e-12);
  EXPECT_NEAR(dz, -0.3, 1e-12);
  EXPECT_EQ(cell.separation(xj, xi, dx, dy, dz), -1);
  EXPECT_NEAR(dx, 0.0, 1e-12);
  EXPECT_NEAR(dz, 0.3, 1e-12);
}

TEST(LeesEdwards, CrossingKeepsPeculiarVelocity) {
  granular::System s;
  s.contact = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, granular::DampingConvention::lammps);
  s.cell = {{10.0, 10.0, 10.0}, 0.01, 4.0};
  s.dt = 0.05;
  s.p.resize(1);
  s.p.set_radius(0, 0.5);
  s.p.x = {5.0, 5.0, 9.999};
  s.p.v = {0.07, 0.0, 0.1};
  s.compute_forces();
  const double pec_before = s.p.v[0] - s.cell.streaming_velocity(s.p.x[2]);
  const double x_before = s.p.x[0];
  s.advance();
  ASSERT_LT(s.p.x[2], 1.0);  // wrapped to the bottom
  EXPECT_NEAR(s.p.v[0], 0.07 - s.cell.image_velocity(), 1e-15);
  const double pec_after = s.p.v[0] - s.cell.streaming_velocity(s.p.x[2]);
  // u(z) changes only by the (tiny) distance travelled in z, times the shear rate.
  EXPECT_NEAR(pec_after, pec_before, s.cell.shear_rate * 0.1 * s.dt * 1.01);
  const double expected_x = std::fmod(x_before + 0.07 * s.dt - s.cell.offset + 10.0, 10.0);
  EXPECT_NEAR(s.p.x[0], expected_x, 1e-12);
  EXPECT_EQ(s.p.image[2], 1);
}

granular::System two_spheres(double z_i, double z_j, double vjx_shift) {
  granular::System s;
  s.contact = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, granular::DampingConvention::lammps);
  s.cell = {{10.0, 10.0, 10.0}, 0.01, 0.0};
  s.dt = 0.02 * granular::contact_time(1.0, 0.5, s.contact.gamma_n_reference);
  s.p.resize(2);
  s.p.set_radius(0, 0.5);
  s.p.set_radius(1, 0.5);
  s.p.x = {5.0, 5.0, z_i, 5.0, 5.1, z_j};
  s.p.v = {0.004, 0.0, 0.002, -0.004 + vjx_shift, 0.001, -0.002};
  s.compute_forces();
  return s;
}

TEST(LeesEdwards, ContactAcrossBoundaryMatchesInteriorContact) {
  // A: i just below the top, j just above the bottom, touching through the image of j.
  // B: the same pair translated into the interior; j moves with the image velocity added.
  granular::System a = two_spheres(9.99995, 0.98995, 0.0);
  granular::System b = two_spheres(4.99995, 5.98995, 0.1);
  ASSERT_EQ(a.contacts(), 1);
  ASSERT_EQ(b.contacts(), 1);
  bool crossed = false;
  double max_spring = 0.0;
  for (int step = 0; step < 60; ++step) {
    if (step == 20) a.neighbours.build(a.p, a.cell);  // a rebuild in the middle of the contact
    a.advance();
    b.advance();
    crossed = crossed || a.p.image[2] != 0;
    if (a.contacts() == 0) break;
    for (int d = 0; d < 3; ++d) {
      const double scale = std::abs(b.p.f[d]) + 1e-12;
      EXPECT_NEAR(a.p.f[d], b.p.f[d], 1e-8 * scale) << "step " << step << " component " << d;
      EXPECT_NEAR(a.p.torque[d], b.p.torque[d], 1e-8 * (std::abs(b.p.torque[d]) + 1e-12));
    }
    const double* xi = a.neighbours.spring(0);
    max_spring = std::max(max_spring, std::sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]));
  }
  EXPECT_TRUE(crossed);
  EXPECT_GT(max_spring, 0.0);
  EXPECT_GE(a.neighbours.builds(), 2);
}

}  // namespace
