#pragma once
// The stability monitors of a run (private to the engine's run protocol): overlap and NaN, the
// energy budget of both flows, the regime line, and the overlap check of an initial state.
#include <array>
#include <cmath>
#include <cstdint>

#include <fmt/format.h>

#include "granular_sim/concave.hpp"
#include "granular_sim/particles.hpp"
#include "granular_sim/scene.hpp"
#include "granular_sim/system.hpp"
#include "granular_trajectory/h5md.hpp"

namespace granular {

// Largest overlap (of the smaller diameter) a run or an initial state may have; dense flows stay
// below 1e-2.
inline constexpr double max_overlap = 0.2;

// Throws UnstableRun when the energies are not finite or an overlap exceeds max_overlap.
void check_stability(const System& s, const StateSummary& sum, const Scene& scene);

// The energy the budget accounts for: kinetic (lab frame), rotational, elastic and, with the body
// force of the concave flow, its potential (body_force.g = 0: none).
double budget_energy(const System& s, const StateSummary& sum, const BodyForce& body_force);

// Energy-budget residual since the first frame, relative to the energy turned over (monitors.cpp).
double budget_relative_residual(const System& s, const StateSummary& sum, const BodyForce& body_force,
                                double energy_reference);

// Throws UnstableRun when |relative_residual| exceeds run.energy_tolerance.
void check_energy_budget(double relative_residual, double window_strain, const System& s, const Scene& scene);

// Whether a frame's budget is judged (besides the window's last frame, which always is): once the
// energy turned over since the first frame, the work of the boundaries plus the dissipation, is
// budget_settled_turnover times the elastic energy the contacts hold. Before, the residual is
// velocity Verlet's bounded energy error, 1 to 2% of the elastic energy at t_c/25, which does not
// grow: with frames a few timesteps apart it would stop a sound run. A flowing state turns over
// some 40 times its elastic energy in the first 0.05 strain, so with the scenes' frame spacing
// every frame is judged; blocks carried by the walls never turn any over and are judged at the
// last frame, against the elastic energy (budget_relative_residual).
inline constexpr double budget_settled_turnover = 10.0;
bool budget_settled(const System& s);

// Flow regime over the frames of the measuring window written by this process: inertial number
// I = gdot d / sqrt(p / rho), Bagnold-scaled pressure p / (rho d^2 gdot^2), stiffness-scaled
// pressure p d / k_n, and the overlaps (d = 1, rho = 6/pi).
struct RegimeSums {
  double pressure = 0.0, max_overlap = 0.0, overlap_rms_bound = 0.0;
  std::int64_t frames = 0;
  void add(const h5md::ObservableSample& o, const System& s, double k_n);
};

// The regime line of a homogeneous-shear run on stdout (none for the concave flow).
void print_regime(const RegimeSums& r, const Scene& scene);

// Rejects an initial state with a pair overlapping by more than max_overlap of the smaller
// diameter. Periodic in x and y; not through z, where the concave flow has its walls.
template <class Bad>
void check_initial_overlaps(const Particles& p, const std::array<double, 3>& L, const Bad& bad) {
  for (std::size_t i = 0; i < p.n; ++i)
    for (std::size_t j = i + 1; j < p.n; ++j) {
      double r2 = 0.0;
      for (int d = 0; d < 3; ++d) {
        double dx = p.x[3 * i + d] - p.x[3 * j + d];
        if (d < 2) dx -= L[d] * std::round(dx / L[d]);
        r2 += dx * dx;
      }
      const double overlap = p.radius[i] + p.radius[j] - std::sqrt(r2);
      const double smaller = 2.0 * std::min(p.radius[i], p.radius[j]);
      if (overlap > max_overlap * smaller)
        throw bad(fmt::format("particles {} and {} overlap by {:.3g} of the smaller diameter (limit {})", i, j,
                              overlap / smaller, max_overlap));
    }
}

}  // namespace granular
