#include "monitors.hpp"

#include <algorithm>
#include <cstdio>
#include <numbers>

#include "granular_sim/run.hpp"

namespace granular {

void check_stability(const System& s, const StateSummary& sum, const Scene& scene) {
  if (!std::isfinite(sum.kinetic_energy_lab) || !std::isfinite(s.elastic_energy()) ||
      s.max_relative_overlap() > max_overlap)
    throw UnstableRun(fmt::format(
        "unstable dynamics at step {} (strain {:.3g}): maximum overlap {:.3g} of the smaller diameter "
        "(limit {}), kinetic energy {:.3g}; reduce run.dt_over_tc (now {:g})",
        s.step, scene.shear_rate * s.time, s.max_relative_overlap(), max_overlap, sum.kinetic_energy_lab,
        scene.dt_over_tc));
}

double budget_energy(const System& s, const StateSummary& sum, const BodyForce& body_force) {
  const double e = sum.kinetic_energy_lab + sum.rotational_energy + s.elastic_energy();
  return body_force.g != 0.0 ? body_force.add_potential(e, s.p) : e;
}

namespace {
// The budget's two sums since the first frame: the work of the boundaries and the dissipation.
struct Turnover {
  double work = 0.0, dissipated = 0.0;
};
Turnover turnover(const EnergyBudget& b) {
  return {b.work_shear + b.work_walls, b.dissipated_normal + b.dissipated_tangential + b.dissipated_sliding};
}
}  // namespace

// Energy-budget residual since the first frame: change of energy + dissipation - work of the
// boundaries (Lees-Edwards or walls), relative to the energy turned over, the largest of the
// work, the dissipation (which also takes up what the body force releases) and the elastic
// energy held in the contacts now. The last keeps the ratio defined where the flow has set into
// blocks carried by the walls: there work and dissipation stay at round-off (1e-15 and 1e-18)
// while the contacts hold 1e-4, and the residual is the round-off of the sums (sim/README.md,
// Hard cases). In a flowing state the dissipation exceeds the elastic energy some 40 times by a
// first frame 0.05 strain in, so the ratio is the one of the work and the dissipation.
double budget_relative_residual(const System& s, const StateSummary& sum, const BodyForce& body_force,
                                double energy_reference) {
  const auto [work, dissipated] = turnover(s.budget);
  const double turned_over = std::max({std::abs(work), dissipated, s.elastic_energy()});
  return (budget_energy(s, sum, body_force) - energy_reference + dissipated - work) / turned_over;
}

bool budget_settled(const System& s) {
  const auto [work, dissipated] = turnover(s.budget);
  return std::abs(work) + dissipated >= budget_settled_turnover * s.elastic_energy();
}

void check_energy_budget(double relative_residual, double window_strain, const System& s, const Scene& scene) {
  if (!(std::abs(relative_residual) > scene.energy_tolerance)) return;
  throw UnstableRun(fmt::format(
      "energy budget does not close at step {} (strain {:.3g} of the measuring window): residual {:.3g} of "
      "the energy turned over (limit run.energy_tolerance = {:g}); the timestep dt = t_c/{:.3g} is too large, reduce "
      "run.dt_over_tc (now {:g})",
      s.step, window_strain, relative_residual, scene.energy_tolerance, 1.0 / scene.dt_over_tc, scene.dt_over_tc));
}

void RegimeSums::add(const h5md::ObservableSample& o, const System& s, double k_n) {
  pressure += (o.stress_contact[0] + o.stress_contact[4] + o.stress_contact[8] + o.stress_kinetic[0] +
               o.stress_kinetic[4] + o.stress_kinetic[8]) / 3.0;
  max_overlap = std::max(max_overlap, s.max_relative_overlap());
  // The elastic energy holds the normal and the tangential springs: sqrt(2 E / (k_n contacts))
  // bounds the rms normal overlap from above.
  if (s.contacts() > 0) overlap_rms_bound += std::sqrt(2.0 * s.elastic_energy() / (k_n * static_cast<double>(s.contacts())));
  ++frames;
}

namespace {
constexpr double bagnold_jammed = 1e3;  // p / (rho d^2 gdot^2) above this: not an inertial flow
}  // namespace

void print_regime(const RegimeSums& r, const Scene& scene) {
  if (r.frames == 0 || scene.flow == Flow::concave) return;
  const double rho = 6.0 / std::numbers::pi, p = r.pressure / static_cast<double>(r.frames);
  const double gdot = scene.shear_rate, I = gdot / std::sqrt(p / rho), bagnold = p / (rho * gdot * gdot);
  fmt::print("regime phi={:g} I={:.4g} p_over_rho_d2_gdot2={:.4g} p_d_over_kn={:.4g} overlap_rms_bound={:.4g} "
             "max_overlap={:.4g} label=\"{}\"\n",
             scene.phi, I, bagnold, p / scene.k_n, r.overlap_rms_bound / static_cast<double>(r.frames), r.max_overlap,
             std::isfinite(bagnold) && bagnold > bagnold_jammed ? "quasi-static or jammed" : "inertial");
  std::fflush(stdout);
}

}  // namespace granular
