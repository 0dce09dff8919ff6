// The force loop of System against the contact law it is written from (contact_force, tested
// on its own in test_contact_law.cpp), and the renumbering of particles in space against a run
// that keeps its numbering.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "dense_system.hpp"
#include "granular_sim/contact_law.hpp"
#include "granular_sim/gap_kernels.hpp"
#include "granular_sim/packing.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

namespace {

// A dense sheared packing in a Lees-Edwards cell with a non-zero offset, random velocities and
// spins, so that every branch of the loop (z images, sliding and sticking contacts) is taken.
granular::System dense_system(granular::DampingConvention damping, bool periodic_z = true) {
  granular::testing::DenseSpec spec;
  spec.edge = 9.0;
  spec.shear_rate = 1e-2;
  spec.offset = 3.7;
  spec.periodic_z = periodic_z;
  spec.phi = 0.56;
  spec.diameters = {0.8, 1.2};
  spec.packing_seed = 3;
  spec.velocity_seed = 5;
  spec.velocity_sd = 0.02;
  spec.skin = 0.15;
  spec.damping = damping;
  granular::System s = granular::testing::dense_system(spec);
  s.neighbours.build(s.p, s.cell);
  return s;
}

struct Reference {
  std::vector<double> f, torque, springs;
  double released = 0.0;
};

// Forces from contact_force over every listed pair, with the same springs as the system.
Reference reference_forces(const granular::System& s) {
  const granular::Particles& p = s.p;
  Reference ref;
  ref.f.assign(3 * p.n, 0.0);
  ref.torque.assign(3 * p.n, 0.0);
  ref.springs.assign(3 * s.neighbours.entries(), 0.0);
  const double U = s.cell.image_velocity();
  for (std::size_t i = 0; i < p.n; ++i)
    for (std::size_t k = s.neighbours.begin(i); k < s.neighbours.end(i); ++k) {
      const std::size_t j = s.neighbours.neighbour(k);
      Eigen::Vector3d xi(s.neighbours.spring(k));
      double dx, dy, dz;
      const int image = s.cell.separation(&p.x[3 * i], &p.x[3 * j], dx, dy, dz);
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double R_sum = p.radius[i] + p.radius[j];
      if (r >= R_sum) {
        ref.released += 0.5 * s.contact.k_t * xi.squaredNorm();
        continue;  // spring cleared: stays 0 in ref.springs
      }
      const granular::PairGeometry g{Eigen::Vector3d(dx, dy, dz) / r, r, R_sum - r};
      const granular::PairKinematics kin{
          Eigen::Vector3d(&p.v[3 * i]) - Eigen::Vector3d(&p.v[3 * j]) - Eigen::Vector3d(image * U, 0.0, 0.0),
          Eigen::Vector3d(&p.w[3 * i]), Eigen::Vector3d(&p.w[3 * j]), p.radius[i], p.radius[j],
          p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j])};
      const granular::ContactResult c = granular::contact_force(s.contact, g, kin, s.dt, xi);
      for (int d = 0; d < 3; ++d) {
        ref.f[3 * i + d] += c.force[d];
        ref.f[3 * j + d] -= c.force[d];
        ref.torque[3 * i + d] += c.torque_i[d];
        ref.torque[3 * j + d] += c.torque_j[d];
        ref.springs[3 * k + d] = xi[d];
      }
    }
  return ref;
}

using granular::testing::max_abs;

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

// Random springs on every entry, as after many steps; the ones of separated pairs must be
// released, the others are loaded enough that some contacts slide.
void random_springs(granular::System& s) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> gauss(0.0, 0.02);
  for (std::size_t k = 0; k < s.neighbours.entries(); ++k)
    for (int d = 0; d < 3; ++d) s.neighbours.spring(k)[d] = gauss(rng);
  // The list's record of which entries touch follows the springs (as after a restore).
  s.neighbours.restore(s.neighbours.state());
}

// Every gap-test variant this CPU can run (gap_kernels.hpp).
std::vector<granular::GapKernel> kernels_here() {
  std::vector<granular::GapKernel> out;
  const granular::CpuInfo cpu = granular::cpu_info();
  for (granular::GapKernel k : granular::all_gap_kernels)
    if (granular::kernel_supported(k, cpu)) out.push_back(k);
  return out;
}

void expect_matches_reference(granular::DampingConvention damping, bool periodic_z) {
  for (granular::GapKernel kernel : kernels_here()) {
  SCOPED_TRACE(std::string(granular::kernel_name(kernel)));
  granular::System s = dense_system(damping, periodic_z);
  s.gap_kernel = kernel;
  random_springs(s);
  const Reference ref = reference_forces(s);
  const double budget_before = s.budget.dissipated_tangential;
  s.compute_forces();
  ASSERT_GT(s.contacts(), static_cast<std::int64_t>(s.p.n / 2));
  const double scale_f = max_abs(ref.f), scale_t = max_abs(ref.torque), scale_s = max_abs(ref.springs);
  EXPECT_LT(max_diff(s.p.f, ref.f), 1e-12 * scale_f);
  EXPECT_LT(max_diff(s.p.torque, ref.torque), 1e-12 * scale_t);
  std::vector<double> springs(3 * s.neighbours.entries());
  for (std::size_t k = 0; k < s.neighbours.entries(); ++k)
    for (int d = 0; d < 3; ++d) springs[3 * k + d] = s.neighbours.spring(k)[d];
  EXPECT_LT(max_diff(springs, ref.springs), 1e-12 * scale_s);
  EXPECT_NEAR(s.budget.dissipated_tangential - budget_before, ref.released, 1e-12 * ref.released);
  }
}

TEST(ForceKernel, MatchesContactLawLammpsDamping) {
  expect_matches_reference(granular::DampingConvention::lammps, true);
}

TEST(ForceKernel, MatchesContactLawExactDamping) {
  expect_matches_reference(granular::DampingConvention::exact, true);
}

TEST(ForceKernel, MatchesContactLawWithoutZImages) {
  expect_matches_reference(granular::DampingConvention::lammps, false);
}

// The second half of a step's dissipation is added by the next step's force loop, or at once by
// settle_dissipation: a run settling at every step and one settling only at the end give the
// same sums to rounding and the same trajectory, over steps with rebuilds and separations.
TEST(ForceKernel, HeldDissipationIsTheSameWhereverItIsSettled) {
  granular::System every = dense_system(granular::DampingConvention::lammps);
  random_springs(every);
  every.track_energy = true;
  every.compute_forces();
  granular::System end = every;
  const std::int64_t builds = every.neighbours.builds();
  for (int step = 0; step < 300; ++step) {
    every.advance();
    every.settle_dissipation();
    end.advance();
  }
  end.settle_dissipation();
  ASSERT_GT(every.neighbours.builds(), builds + 2);
  EXPECT_EQ(end.p.x, every.p.x);
  EXPECT_EQ(end.p.v, every.p.v);
  const granular::EnergyBudget& a = every.budget;
  const granular::EnergyBudget& b = end.budget;
  EXPECT_GT(a.dissipated_normal, 0.0);
  EXPECT_GT(a.dissipated_sliding, 0.0);
  EXPECT_NEAR(b.dissipated_normal, a.dissipated_normal, 1e-12 * a.dissipated_normal);
  EXPECT_NEAR(b.dissipated_tangential, a.dissipated_tangential, 1e-12 * std::abs(a.dissipated_tangential));
  EXPECT_NEAR(b.dissipated_sliding, a.dissipated_sliding, 1e-12 * a.dissipated_sliding);
}

// The FMA variants do the same operations on every entry: forces, torques, springs, touching
// flags and the released energy agree to the bit, over steps with rebuilds and separations.
TEST(GapKernels, FmaVariantsAgreeToTheBit) {
  const std::vector<granular::GapKernel> here = kernels_here();
  std::vector<granular::GapKernel> fma;
  for (granular::GapKernel k : here)
    if (k != granular::GapKernel::generic) fma.push_back(k);
  if (fma.size() < 2) GTEST_SKIP() << "this CPU runs fewer than two FMA variants";
  granular::System first = dense_system(granular::DampingConvention::lammps);
  random_springs(first);
  std::vector<granular::System> runs(fma.size(), first);
  for (std::size_t v = 0; v < fma.size(); ++v) {
    runs[v].gap_kernel = fma[v];
    runs[v].track_energy = true;
    runs[v].compute_forces();
    for (int step = 0; step < 300; ++step) runs[v].advance();
  }
  ASSERT_GT(runs[0].neighbours.builds(), 2);
  for (std::size_t v = 1; v < fma.size(); ++v) {
    SCOPED_TRACE(std::string(granular::kernel_name(fma[v])));
    EXPECT_EQ(runs[v].p.x, runs[0].p.x);
    EXPECT_EQ(runs[v].p.f, runs[0].p.f);
    EXPECT_EQ(runs[v].p.torque, runs[0].p.torque);
    EXPECT_EQ(runs[v].contacts(), runs[0].contacts());
    EXPECT_EQ(runs[v].budget.dissipated_tangential, runs[0].budget.dissipated_tangential);
    EXPECT_EQ(runs[v].budget.dissipated_sliding, runs[0].budget.dissipated_sliding);
    const std::size_t e = runs[0].neighbours.entries();
    ASSERT_EQ(runs[v].neighbours.entries(), e);
    EXPECT_TRUE(std::equal(runs[v].neighbours.touching(), runs[v].neighbours.touching() + e,
                           runs[0].neighbours.touching()));
  }
}

// Pairs placed at the edge of contact (the distance within a few ulps of R_i + R_j, across
// the periodic and Lees-Edwards images), where the sign of the gap is decided by the rounding
// of its last operations: the FMA variants must list the same contacts and flags, and release
// the same springs; generic is only required to agree with the exact sign to within that edge.
TEST(GapKernels, FmaVariantsAgreeAtTheEdgeOfContact) {
  std::vector<granular::GapKernel> fma;
  for (granular::GapKernel k : kernels_here())
    if (k != granular::GapKernel::generic) fma.push_back(k);
  if (fma.size() < 2) GTEST_SKIP() << "this CPU runs fewer than two FMA variants";
  const std::size_t pairs = 40000;
  const double L = 10.0, Lz = 12.0, offset = 3.3;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> packed(8 * pairs);
  std::vector<std::uint32_t> owner(pairs), neighbour(pairs);
  for (std::size_t q = 0; q < pairs; ++q) {
    const double Ri = 0.4 + 0.2 * u(rng), Rj = 0.4 + 0.2 * u(rng);
    const double theta = std::acos(2.0 * u(rng) - 1.0), phi = 6.283185307179586 * u(rng);
    // A few ulps either side of contact.
    const double r = (Ri + Rj) * (1.0 + (u(rng) - 0.5) * 8e-16);
    double* a = &packed[8 * q];
    double* b = a + 4;
    a[0] = L * u(rng), a[1] = L * u(rng), a[2] = Lz * u(rng), a[3] = Ri;
    b[0] = a[0] - r * std::sin(theta) * std::cos(phi);
    b[1] = a[1] - r * std::sin(theta) * std::sin(phi);
    b[2] = a[2] - r * std::cos(theta);
    b[3] = Rj;
    // j through the boundaries: x and y by a period, z by the Lees-Edwards image (shifted by offset).
    if (q % 3 == 1) b[0] += L, b[1] -= L;
    if (q % 5 == 2) b[2] += Lz, b[0] += offset;
    owner[q] = static_cast<std::uint32_t>(2 * q);
    neighbour[q] = static_cast<std::uint32_t>(2 * q + 1);
  }
  const granular::GapInput in{packed.data(), owner.data(), neighbour.data(), L, L, Lz, 1.0 / L, 1.0 / L,
                              0.5 * Lz, offset, 1.0};
  struct Out {
    std::vector<std::uint8_t> touch;
    std::vector<double> springs;
    std::vector<std::uint32_t> contacts;
    double released = 0.0;
  };
  const auto run = [&](granular::GapKernel k) {
    Out o;
    o.touch.assign(pairs, 0);
    for (std::size_t q = 0; q < pairs; q += 2) o.touch[q] = 1;  // half were touching
    o.springs.assign(3 * pairs, 0.01);
    o.contacts.assign(pairs, 0);
    granular::GapState st{o.touch.data(), o.springs.data(), o.contacts.data(), 0, 0.0};
    granular::gap_pass(k, in, 0, pairs, st);
    // Every entry tested: the flags left set are exactly the listed contacts.
    EXPECT_EQ(static_cast<std::size_t>(std::count(o.touch.begin(), o.touch.end(), 1)), st.contacts);
    o.contacts.resize(st.contacts);
    o.released = st.released_sq;
    return o;
  };
  const Out ref = run(fma[0]);
  // The edge is really probed: both signs occur.
  EXPECT_GT(ref.contacts.size(), pairs / 5);
  EXPECT_LT(ref.contacts.size(), 4 * pairs / 5);
  for (std::size_t v = 1; v < fma.size(); ++v) {
    SCOPED_TRACE(std::string(granular::kernel_name(fma[v])));
    const Out o = run(fma[v]);
    EXPECT_EQ(o.contacts, ref.contacts);
    EXPECT_EQ(o.touch, ref.touch);
    EXPECT_EQ(o.springs, ref.springs);
    EXPECT_EQ(o.released, ref.released);
  }
}

// The rule of the automatic choice, on CPUs described by hand.
TEST(GapKernels, DispatchRule) {
  using granular::GapKernel;
  EXPECT_EQ(granular::parse_kernel("fma128"), GapKernel::fma128);
  EXPECT_EQ(granular::parse_kernel("avx2lut"), GapKernel::avx2lut);
  EXPECT_FALSE(granular::parse_kernel("auto").has_value());
  EXPECT_EQ(granular::parse_kernel("avx512"), GapKernel::avx512);
  EXPECT_FALSE(granular::parse_kernel("sse2").has_value());
  for (GapKernel k : granular::all_gap_kernels) EXPECT_EQ(granular::parse_kernel(granular::kernel_name(k)), k);
  granular::CpuInfo old_cpu;  // no FMA: generic alone
  EXPECT_EQ(granular::auto_candidates(old_cpu), std::vector<GapKernel>{GapKernel::generic});
  EXPECT_FALSE(granular::kernel_supported(GapKernel::fma128, old_cpu));
  EXPECT_TRUE(granular::kernel_supported(GapKernel::generic, old_cpu));
  granular::CpuInfo fma_only;  // FMA without AVX2
  fma_only.fma = true;
  EXPECT_EQ(granular::auto_candidates(fma_only), std::vector<GapKernel>{GapKernel::fma128});
  granular::CpuInfo no_bmi2;  // AVX2 and FMA, no BMI2: no pext/pdep
  no_bmi2.avx2 = no_bmi2.fma = true;
  EXPECT_EQ(granular::auto_candidates(no_bmi2), (std::vector<GapKernel>{GapKernel::avx2lut, GapKernel::fma128}));
  granular::CpuInfo zen;  // family 23 (Zen 1) and later, Haswell and later: all three FMA variants
  zen.avx2 = zen.fma = zen.bmi2 = true;
  const std::vector<GapKernel> all = granular::auto_candidates(zen);
  EXPECT_EQ(all, (std::vector<GapKernel>{GapKernel::avx2, GapKernel::avx2lut, GapKernel::fma128}));
  // The fastest wins; the first on a tie.
  EXPECT_EQ(granular::fastest(all, std::vector<double>{3.0, 2.0, 1.0}), GapKernel::fma128);
  EXPECT_EQ(granular::fastest(all, std::vector<double>{1.0, 2.0, 1.0}), GapKernel::avx2);
  EXPECT_EQ(granular::fastest(all, std::vector<double>{2.0, 1.5, 3.0}), GapKernel::avx2lut);
  EXPECT_FALSE(granular::kernel_supported(GapKernel::avx512, zen));
  granular::CpuInfo zen4;  // AMD family 25 model 17 and later, Intel Skylake-SP and later: AVX-512 too
  zen4.avx2 = zen4.fma = zen4.bmi2 = zen4.avx512 = true;
  EXPECT_EQ(granular::auto_candidates(zen4),
            (std::vector<GapKernel>{GapKernel::avx2, GapKernel::avx2lut, GapKernel::fma128, GapKernel::avx512}));
  granular::CpuInfo avx512_no_bmi2 = zen4;
  avx512_no_bmi2.bmi2 = false;
  EXPECT_FALSE(granular::kernel_supported(GapKernel::avx512, avx512_no_bmi2));
}

// The measured choice leaves the state alone and takes one of the candidates it timed.
TEST(GapKernels, ChoiceMeasuresWithoutChangingTheState) {
  granular::System s = dense_system(granular::DampingConvention::lammps);
  random_springs(s);
  s.compute_forces();
  granular::System before = s;
  const std::vector<granular::GapKernel> candidates = granular::auto_candidates(granular::cpu_info());
  const granular::System::KernelChoice c = s.choose_gap_kernel(candidates, 3);
  ASSERT_EQ(c.seconds.size(), candidates.size());
  for (double t : c.seconds) EXPECT_TRUE(std::isfinite(t) && t > 0.0) << t;
  EXPECT_NE(std::find(candidates.begin(), candidates.end(), s.gap_kernel), candidates.end());
  const std::size_t e = s.neighbours.entries();
  EXPECT_TRUE(std::equal(s.neighbours.touching(), s.neighbours.touching() + e, before.neighbours.touching()));
  EXPECT_TRUE(std::equal(s.neighbours.springs(), s.neighbours.springs() + 3 * e, before.neighbours.springs()));
  EXPECT_EQ(s.p.f, before.p.f);
}

// The dissipation of a step, split into normal, sticking and sliding, against the same sums
// over the pairs from contact_force: forces from the half-step velocities, their power with the
// full-step ones (the system adds half of it in the force loop and holds the rest for the next
// step, or for settle_dissipation).
void expect_dissipation_matches_pair_sums(granular::DampingConvention damping) {
  granular::System s = dense_system(damping);
  s.sort_every = 0;
  s.accumulate_stress = false;
  s.compute_forces();
  random_springs(s);
  // Springs loaded further, so that many contacts of the step slide.
  for (std::size_t k = 0; k < s.neighbours.entries(); ++k)
    for (int d = 0; d < 3; ++d) s.neighbours.spring(k)[d] *= 5.0;
  const granular::System before = s;
  s.track_energy = true;
  s.advance();
  s.settle_dissipation();
  ASSERT_EQ(s.neighbours.builds(), before.neighbours.builds()) << "the step must keep the list";
  const granular::Particles& p = s.p;
  const double h = 0.5 * s.dt, U = s.cell.image_velocity(), k_t = s.contact.k_t;
  std::vector<double> v_half(3 * p.n), w_half(3 * p.n);
  for (std::size_t i = 0; i < p.n; ++i)
    for (int d = 0; d < 3; ++d) {
      v_half[3 * i + d] = p.v[3 * i + d] - h * p.inv_mass[i] * p.f[3 * i + d];
      w_half[3 * i + d] = p.w[3 * i + d] - h * p.inv_inertia[i] * p.torque[3 * i + d];
    }
  double normal = 0.0, sticking = 0.0, sliding = 0.0;
  int slides = 0, sticks = 0;
  for (std::size_t i = 0; i < p.n; ++i)
    for (std::size_t k = s.neighbours.begin(i); k < s.neighbours.end(i); ++k) {
      const std::size_t j = s.neighbours.neighbour(k);
      const Eigen::Vector3d xi_old(before.neighbours.spring(k));
      double dx, dy, dz;
      const int image = s.cell.separation(&p.x[3 * i], &p.x[3 * j], dx, dy, dz);
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double R_sum = p.radius[i] + p.radius[j];
      if (r >= R_sum) {
        sticking += 0.5 * k_t * xi_old.squaredNorm();  // released spring
        continue;
      }
      const Eigen::Vector3d n = Eigen::Vector3d(dx, dy, dz) / r;
      const Eigen::Vector3d image_v(image * U, 0.0, 0.0);
      const granular::PairKinematics kin{
          Eigen::Vector3d(&v_half[3 * i]) - Eigen::Vector3d(&v_half[3 * j]) - image_v,
          Eigen::Vector3d(&w_half[3 * i]), Eigen::Vector3d(&w_half[3 * j]), p.radius[i], p.radius[j],
          p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j])};
      Eigen::Vector3d xi = xi_old;
      const granular::ContactResult c = granular::contact_force(s.contact, {n, r, R_sum - r}, kin, s.dt, xi);
      const Eigen::Vector3d v_rel = Eigen::Vector3d(&p.v[3 * i]) - Eigen::Vector3d(&p.v[3 * j]) - image_v;
      const double vn = v_rel.dot(n);
      const Eigen::Vector3d spin =
          p.radius[i] * Eigen::Vector3d(&p.w[3 * i]) + p.radius[j] * Eigen::Vector3d(&p.w[3 * j]);
      const Eigen::Vector3d v_slip = v_rel - vn * n - spin.cross(n);
      normal += c.damping_force * vn * s.dt;
      const double lost = -c.force_t.dot(v_slip) * s.dt - 0.5 * k_t * (xi.squaredNorm() - xi_old.squaredNorm());
      (c.sliding ? sliding : sticking) += lost;
      (c.sliding ? slides : sticks) += 1;
    }
  // Enough contacts of both kinds for several blocks of the vectorised loop.
  ASSERT_GT(slides, 200) << sticks << " sticking";
  ASSERT_GT(sticks, 200) << slides << " sliding";
  const granular::EnergyBudget& a = before.budget;
  const granular::EnergyBudget& b = s.budget;
  EXPECT_NEAR(b.dissipated_normal - a.dissipated_normal, normal, 1e-9 * std::abs(normal));
  EXPECT_NEAR(b.dissipated_tangential - a.dissipated_tangential, sticking, 1e-9 * std::abs(sticking));
  EXPECT_NEAR(b.dissipated_sliding - a.dissipated_sliding, sliding, 1e-9 * std::abs(sliding));
}

TEST(ForceKernel, DissipationSplitMatchesPairSumsLammpsDamping) {
  expect_dissipation_matches_pair_sums(granular::DampingConvention::lammps);
}

TEST(ForceKernel, DissipationSplitMatchesPairSumsExactDamping) {
  expect_dissipation_matches_pair_sums(granular::DampingConvention::exact);
}

// Renumbering keeps the pairs and their springs: the forces after it are those before it,
// particle by particle (matched through the ids).
TEST(SortParticles, KeepsPairsSpringsAndForces) {
  granular::System s = dense_system(granular::DampingConvention::lammps);
  random_springs(s);
  granular::System sorted = s;
  // Shuffle the numbering first, so that the sort has work to do.
  std::vector<std::uint32_t> order(s.p.n), new_of_old(s.p.n);
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(k);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(1));
  for (std::size_t k = 0; k < order.size(); ++k) new_of_old[order[k]] = static_cast<std::uint32_t>(k);
  sorted.p.permute(order);
  sorted.neighbours.permute(new_of_old);
  sorted.sort_particles();
  ASSERT_EQ(sorted.neighbours.entries(), s.neighbours.entries());
  s.compute_forces();
  sorted.compute_forces();
  EXPECT_EQ(sorted.contacts(), s.contacts());
  std::vector<bool> seen(s.p.n, false);
  double df = 0.0, dt = 0.0;
  for (std::size_t i = 0; i < s.p.n; ++i) {
    const std::uint32_t id = sorted.p.id[i];
    ASSERT_LT(id, s.p.n);
    ASSERT_FALSE(seen[id]);
    seen[id] = true;
    EXPECT_EQ(sorted.p.radius[i], s.p.radius[id]);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(sorted.p.x[3 * i + d], s.p.x[3 * id + d]);
      df = std::max(df, std::abs(sorted.p.f[3 * i + d] - s.p.f[3 * id + d]));
      dt = std::max(dt, std::abs(sorted.p.torque[3 * i + d] - s.p.torque[3 * id + d]));
    }
  }
  EXPECT_LT(df, 1e-12 * max_abs(s.p.f));
  EXPECT_LT(dt, 1e-12 * max_abs(s.p.torque));
  // The sort put neighbours in space close in memory: the mean index distance of listed pairs
  // is well below that of the shuffled numbering.
  const auto spread = [](const granular::NeighbourList& nl, std::size_t n) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = nl.begin(i); k < nl.end(i); ++k) sum += static_cast<double>(nl.neighbour(k) - i);
    return sum / static_cast<double>(nl.entries());
  };
  granular::System shuffled = s;
  shuffled.p.permute(order);
  shuffled.neighbours.permute(new_of_old);
  EXPECT_LT(spread(sorted.neighbours, s.p.n), 0.5 * spread(shuffled.neighbours, s.p.n));
}

// A run that renumbers at every rebuild follows the one that never does, to rounding, over
// enough steps for several rebuilds and renumberings.
TEST(SortParticles, RunFollowsUnsortedRun) {
  granular::System a = dense_system(granular::DampingConvention::lammps);
  granular::System b = a;
  a.sort_every = 0;
  b.sort_every = 1;
  a.compute_forces();
  b.compute_forces();
  for (int step = 0; step < 400; ++step) {
    a.advance();
    b.advance();
  }
  ASSERT_GT(b.neighbours.builds(), 3);
  bool renumbered = false;
  double dx = 0.0;
  for (std::size_t i = 0; i < b.p.n; ++i) {
    const std::uint32_t id = b.p.id[i];
    renumbered = renumbered || id != i;
    for (int d = 0; d < 3; ++d) dx = std::max(dx, std::abs(b.p.x[3 * i + d] - a.p.x[3 * id + d]));
  }
  EXPECT_TRUE(renumbered);
  EXPECT_LT(dx, 1e-9);
  EXPECT_NEAR(b.budget.work_shear, a.budget.work_shear, 1e-9 * std::abs(a.budget.work_shear));
}

}  // namespace
