// Binary collisions against the analytic solution of the linear spring-dashpot:
//   m_eff delta'' = -k_n delta - m_eff gamma_n delta',  delta(0) = 0, delta'(0) = v0,
// and of the tangential spring (sticking) or the Coulomb limit (sliding). Two spheres in a large
// periodic cell, integrated by the engine's own integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

namespace {

using granular::DampingConvention;

struct Collision {
  double restitution;   // -v_n(after) / v_n(before)
  double contact_time;  // time with delta > 0
  double v_t_after;     // tangential slip velocity at the contact point after / before
  double dv_t_i;        // change of the tangential centre velocity of sphere i
  double w_i, w_j;      // spin (y component) after
  double sliding_dissipation, tangential_dissipation;
};

// Sphere i moves towards j along -z with speed v_n, and along +x with v_t.
Collision collide(double d_i, double d_j, double v_n, double v_t, DampingConvention damping,
                  double dt_over_tc, double friction = 0.5) {
  granular::System s;
  s.contact = granular::make_contact_params(1.0, 2.0 / 7.0, friction, 0.7, damping);
  s.cell.L = {20.0, 20.0, 20.0};
  s.p.resize(2);
  s.p.set_radius(0, 0.5 * d_i);
  s.p.set_radius(1, 0.5 * d_j);
  const double gap = 0.0;  // touching at t = 0: the collision starts at once, head-on
  s.p.x = {10.0, 10.0, 10.0 + 0.5 * (d_i + d_j) + gap, 10.0, 10.0, 10.0};
  const double m_eff = s.p.mass[0] * s.p.mass[1] / (s.p.mass[0] + s.p.mass[1]);
  s.p.v = {v_t * m_eff / s.p.mass[0], 0.0, -v_n * m_eff / s.p.mass[0], -v_t * m_eff / s.p.mass[1], 0.0,
           v_n * m_eff / s.p.mass[1]};
  s.dt = dt_over_tc * granular::contact_time(1.0, granular::reference_m_eff, s.contact.gamma_n_reference);
  s.compute_forces();
  const double vx0 = s.p.v[0];
  bool touched = false;
  Collision c{};
  for (int step = 0; step < 100000; ++step) {
    s.advance();
    const bool touching = s.contacts() > 0;
    if (touching) c.contact_time += s.dt;
    if (touched && !touching) break;
    touched = touched || touching;
  }
  const double vn_after = s.p.v[2] - s.p.v[5];
  c.restitution = vn_after / v_n;
  const double slip = (s.p.v[0] - s.p.v[3]) + (s.p.radius[0] * s.p.w[1] + s.p.radius[1] * s.p.w[4]) * -1.0;
  c.v_t_after = slip / v_t;
  c.dv_t_i = s.p.v[0] - vx0;
  c.w_i = s.p.w[1];
  c.w_j = s.p.w[4];
  s.settle_dissipation();
  c.sliding_dissipation = s.budget.dissipated_sliding;
  c.tangential_dissipation = s.budget.dissipated_tangential;
  return c;
}

struct Normal {
  double omega0, a, omega_d;
};
Normal normal_oscillator(double m_eff, double gamma_n) {
  const double w0 = std::sqrt(1.0 / m_eff);
  return {w0, 0.5 * gamma_n, std::sqrt(w0 * w0 - 0.25 * gamma_n * gamma_n)};
}

// Integral of |F_n| over the contact, from the analytic delta(t) (F_n changes sign near the end,
// where the dashpot pulls, and Coulomb's law uses |F_n|).
double normal_impulse_abs(double m_eff, double gamma_n, double v0) {
  const Normal o = normal_oscillator(m_eff, gamma_n);
  const double tc = std::numbers::pi / o.omega_d;
  const int n = 200000;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * tc / n;
    const double e = std::exp(-o.a * t);
    const double delta = v0 / o.omega_d * e * std::sin(o.omega_d * t);
    const double ddelta = v0 * e * (std::cos(o.omega_d * t) - o.a / o.omega_d * std::sin(o.omega_d * t));
    sum += std::abs(delta + m_eff * gamma_n * ddelta);
  }
  return sum * tc / n;
}

TEST(Collision, HeadOnEqualSpheresLammpsConvention) {
  const auto c = collide(1.0, 1.0, 1e-3, 0.0, DampingConvention::lammps, 1.0 / 1000);
  EXPECT_NEAR(c.restitution, 0.7, 1e-3);
  EXPECT_NEAR(c.contact_time, 2.2357, 2.2357 / 1000 + 1e-3);
}

TEST(Collision, HeadOnUnequalSpheresLammpsConventionFollowsPairMass) {
  // One gamma_n for every pair: the 0.9-1.1 pair has its own restitution.
  const double m_eff = std::pow(0.9, 3) * std::pow(1.1, 3) / (std::pow(0.9, 3) + std::pow(1.1, 3));
  const auto p = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, DampingConvention::lammps);
  const double e_expected = granular::restitution_for(p.gamma_n_reference, 1.0, m_eff);
  ASSERT_GT(std::abs(e_expected - 0.7), 5e-3);  // the convention really differs from 0.7 here
  const auto c = collide(0.9, 1.1, 1e-3, 0.0, DampingConvention::lammps, 1.0 / 1000);
  EXPECT_NEAR(c.restitution, e_expected, 1e-3);
  EXPECT_NEAR(c.contact_time, granular::contact_time(1.0, m_eff, p.gamma_n_reference), 0.02);
}

TEST(Collision, HeadOnUnequalSpheresExactConvention) {
  const auto c = collide(0.9, 1.1, 1e-3, 0.0, DampingConvention::exact, 1.0 / 1000);
  EXPECT_NEAR(c.restitution, 0.7, 1e-3);
}

TEST(Collision, DefaultTimestepRestitution) {
  const auto c = collide(1.0, 1.0, 1e-3, 0.0, DampingConvention::lammps, 1.0 / 50);
  EXPECT_NEAR(c.restitution, 0.7, 1e-2);
}

TEST(Collision, ObliqueSlidingFollowsCoulomb) {
  // Slides through the whole contact. Small speeds keep the lateral travel during the contact (and
  // so the tilt of n) negligible: v_t t_c / d ~ 1e-4.
  const double v0 = 1e-5, vt = 6e-5;
  const auto c = collide(1.0, 1.0, v0, vt, DampingConvention::lammps, 1.0 / 400);
  const double m_eff = 0.5, m = 1.0, R = 0.5, I = 0.4 * m * R * R;
  const auto p = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, DampingConvention::lammps);
  const double J_t = 0.5 * normal_impulse_abs(m_eff, p.gamma_n_reference, v0);
  EXPECT_NEAR(-c.dv_t_i, J_t / m, 0.01 * J_t / m);
  // Both spheres spin up with R J_t / I, in the same sense (rolling direction of the slip).
  EXPECT_NEAR(std::abs(c.w_i), R * J_t / I, 0.01 * R * J_t / I);
  EXPECT_NEAR(c.w_i, c.w_j, 1e-6 * std::abs(c.w_i));
  EXPECT_NEAR(c.v_t_after, 1.0 - 3.5 * J_t / m_eff / vt, 0.01);
  EXPECT_GT(c.sliding_dissipation, 0.0);
}

TEST(Collision, ObliqueStickingFollowsTangentialSpring) {
  // A friction coefficient the contact never reaches: the tangential spring alone acts. (With
  // mu = 0.5 every contact slips briefly where F_n changes sign near the end.)
  const double v0 = 1e-5, vt = 1e-6;
  const auto c = collide(1.0, 1.0, v0, vt, DampingConvention::lammps, 1.0 / 1000, 10.0);
  const auto p = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, DampingConvention::lammps);
  // Slip obeys xi'' + (7/2) gamma_t xi' + (7/2)(k_t/m_eff) xi = 0 while the contact lasts.
  const double m_eff = 0.5;
  const double c_t = 3.5 * 0.5 * p.gamma_n_reference;
  const double w2 = 3.5 * p.k_t / m_eff;
  const double w_t = std::sqrt(w2 - 0.25 * c_t * c_t);
  const Normal o = normal_oscillator(m_eff, p.gamma_n_reference);
  const double tc = std::numbers::pi / o.omega_d;
  const double beta = std::exp(-0.5 * c_t * tc) * (std::cos(w_t * tc) - 0.5 * c_t / w_t * std::sin(w_t * tc));
  EXPECT_LT(beta, 0.0);  // k_t = 2/7 k_n: the slip reverses during the contact
  EXPECT_NEAR(c.v_t_after, beta, 2e-3);
  EXPECT_GT(c.tangential_dissipation, 0.0);
  EXPECT_EQ(c.sliding_dissipation, 0.0);
}

}  // namespace
