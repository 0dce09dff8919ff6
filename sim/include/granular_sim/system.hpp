#pragma once
// The DEM system: particles in a (Lees-Edwards) periodic cell, the contact law, the neighbour
// list and the velocity-Verlet integrator (translation and rotation, as LAMMPS fix nve/sphere).
// It also keeps the energy budget and the interval sums of the stress tensor, because both are
// by-products of the force loop.
#include <array>
#include <functional>
#include <span>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granular_sim/gap_kernels.hpp"

#include "granular_sim/cell.hpp"
#include "granular_sim/contact_law.hpp"
#include "granular_sim/neighbours.hpp"
#include "granular_sim/parallel.hpp"
#include "granular_sim/particles.hpp"

namespace granular {

// Cumulative energies since the last reset.
struct EnergyBudget {
  double work_shear = 0.0;
  double work_walls = 0.0;
  double dissipated_normal = 0.0;
  double dissipated_tangential = 0.0;
  double dissipated_sliding = 0.0;
};

struct StressSums {
  std::array<double, 9> contact{};  // sum over steps of (1/V) sum_c r (x) F
  std::array<double, 9> kinetic{};  // sum over steps of (1/V) sum_i m v' (x) v'
  std::vector<double> layer_contact;  // 9 per layer: sum over the sampled steps of the layer contact stress
  std::int64_t steps = 0;
  std::int64_t layer_steps = 0;  // steps in layer_contact
};

class System {
 public:
  Particles p;
  Cell cell;
  NeighbourList neighbours;
  ContactParams contact;
  double dt = 0.0;
  double time = 0.0;
  std::int64_t step = 0;
  EnergyBudget budget;
  StressSums stress;
  // Diagnostics a run can skip where it does not report them (before the measuring window);
  // they never change the trajectory.
  bool accumulate_stress = true;
  bool track_energy = true;
  // Forces a scene adds to the pair forces on every step (the concave flow's body force,
  // granular_sim/concave.hpp); empty: none.
  std::function<void(Particles&)> external_force;
  // Observer of the touching pairs: on every record_pairs_every-th step of a stress interval
  // (0: never) the force loop records them (RecordedPair) and calls pair_observer after the
  // forces (the concave flow's layer stress). A contact lasts t_c, so a few samples per t_c
  // carry the information of every step at a fraction of the cost.
  std::int64_t record_pairs_every = 0;
  std::function<void(System&)> pair_observer;
  // Worker threads of the step (OpenMP). Results are deterministic for a fixed count; a
  // different count changes the order of force sums, so trajectories agree only to rounding.
  int threads = 1;
  // The particles are renumbered in space (sort_particles) before every sort_every-th rebuild
  // of the neighbour list (0: never). Shear scatters a fixed numbering through memory; the
  // renumbering keeps the force loop local. Outputs are in id order, so it changes no result
  // beyond the order of force sums.
  int sort_every = 20;
  // The variant of the force loop's gap test (gap_kernels.hpp): the fastest one this CPU has by
  // default; choose_gap_kernel() measures the candidates on the system's own neighbour list.
  GapKernel gap_kernel = default_gap_kernel();

  // Times the gap test of every candidate kernel on the current neighbour list (after
  // compute_forces; on copies of its flags and springs, so that nothing of the state changes),
  // `rounds` times each in turn, and sets gap_kernel to the fastest (the least time of its rounds).
  struct KernelChoice {
    std::vector<GapKernel> candidates;
    std::vector<double> seconds;  // least time of a pass over the list, per candidate
  };
  KernelChoice choose_gap_kernel(std::span<const GapKernel> candidates, int rounds = 7);

  // Times `steps` steps of copies of the system (hooks and all) on each thread count of
  // `counts`, `rounds` times each in turn after one untimed step; the system itself is left as
  // it was. Returns the least time of a step per count (the step and its synchronisation).
  std::vector<double> time_threads(std::span<const int> counts, int steps, int rounds) const;

  // Forces for the current state (call once before the first step, and after changing the
  // state between steps).
  void compute_forces();
  // One velocity-Verlet step: half kick, drift (with boundary crossings), forces, half kick.
  void advance();
  // Completes the energy budget up to the current step. The work of a step's dissipative forces
  // needs the next step's velocities (below), so advance() leaves half of the last step's in
  // hand; this adds it with the velocities the next half kick will give, as the next step would.
  // A run calling it at some steps and not at others is the same to rounding. Call it before
  // reading `budget`.
  void settle_dissipation() { settle_held(true); }
  // Renumbers the particles bin by bin in space (Particles::id keeps their identity).
  void sort_particles();
  // Affine isotropic rescaling of the cell and positions by factor s (compression).
  void rescale(double s);

  // A touching pair as recorded: i, the branch vector x_i - x_j and the force on i.
  struct RecordedPair {
    std::uint32_t i;
    double b[3];
    double f[3];
  };
  // The pairs recorded on this step, by thread range and in order of i within each.
  template <class F>
  void for_each_recorded_pair(F&& f) const {
    for (const Partial& part : partials_)
      for (const RecordedPair& c : part.pairs) f(c);
  }

  double elastic_energy() const { return elastic_energy_; }
  double max_relative_overlap() const { return max_overlap_; }
  std::int64_t contacts() const { return contacts_; }

 private:
  // First half kick and drift (with boundary crossings) in one pass over the particles.
  void kick_drift();
  // Second half kick, with the kinetic stress sum (accumulate_stress) in the same pass.
  void kick();
  template <bool Stress>
  void kick_pass();
  // Dissipation of the step from the powers the force loop summed and the work of the walls;
  // wall_power_start is wall_power() at the start of the step.
  void account_dissipation(double wall_power_start);
  // Power delivered by the walls to the flow: minus the force on each wall particle times its
  // velocity.
  double wall_power() const;
  // The dissipation of a step is the work of the dashpots and of the tangential forces with the
  // full-step velocities: dt F_n . v_n, not the half-step velocities F_n was computed from.
  // Velocity Verlet applies the same F_n over both half kicks around step n, so
  // v_n = (v_{n-1/2} + v_{n+1/2}) / 2 exactly, and the work is half a dot product with the
  // velocities of this step's force loop plus half one with those of the next step's. Each
  // contact's force terms are therefore held over one step (`held`), and the next force loop
  // adds their second half for the pairs still touching and for those that separated;
  // settle_held() adds it for all of them before the list or the thread ranges change, or the
  // budget is read.
  // Per held contact: n (3), m_eff gamma_n v_n, F_t projected on the tangent plane (3), and
  // 1 if it slides, else 0.
  static constexpr std::size_t held_fields = 8;
  static constexpr std::uint32_t no_entry = 0xffffffffu;
  // Adds the second half of the held contacts' work at the current velocities (or, with
  // `kicked`, at those the next half kick will give from the current forces) and holds none.
  void settle_held(bool kicked);
  // Adds to `power` the second half of the work of held contact hq of `part`, at the velocities
  // after a half kick of h from the current forces (h = 0: the current velocities).
  struct Partial;
  void add_held_work(const Partial& part, std::size_t hq, double h, std::array<double, 3>& power) const;
  void hold_none();
  std::int64_t held_build_ = -1;  // the neighbour-list build the held entries belong to
  // The forces of a step (compute_forces without its settling of the held work).
  void forces();
  // Adds half works (the sums of Partial::power) and the spring-energy gains to the budget.
  void add_half_works(const std::array<double, 3>& power, double gain_t, double gain_s);
  // Per-contact results of one block of the force loop (structure of arrays, so that the loop
  // computing them vectorises); the energy fields only when the energy is tracked.
  struct PairBlock {
    static constexpr std::size_t size = 128;
    double F0[size], F1[size], F2[size], c0[size], c1[size], c2[size], xi0[size], xi1[size], xi2[size];
    double dx[size], dy[size], dz[size];
  };
  // What one thread accumulates over its range of particles i: scalars, the layer pairs in
  // order of i, and its spill arrays.
  struct Partial {
    double elastic = 0.0, work = 0.0, max_overlap = 0.0, released = 0.0, shear_crossings = 0.0;
    double max_displacement_sq = 0.0;  // of the neighbour-list displacements after the drift
    std::array<double, 9> virial{}, kinetic{};
    // Spring-energy gains of the step (all contacts, sliding ones).
    double gain_tangential = 0.0, gain_sliding = 0.0;
    // Sums of this step's half works (without the factor dt / 2): normal, tangential (all),
    // sliding; the first halves of this step's forces and the second halves of the held ones.
    std::array<double, 3> power{};
    std::int64_t touching = 0;
    std::vector<RecordedPair> pairs;
    // Spill arrays: forces and torques of the neighbours j beyond the range, one slot per
    // particle of spill_j.
    std::vector<std::uint32_t> spill_j;
    std::vector<std::size_t> spill_split;  // threads + 1: the first slot in each range
    std::vector<double> f, torque;
    std::vector<std::uint32_t> contact_entries;  // scratch of the force loop: touching entries
    // The contacts of the last step whose work is held (above): their entries, then a sentinel
    // entry; their terms by field (held_fields arrays of held + 1: each ends in a zero).
    std::size_t held = 0;
    std::vector<std::uint32_t> held_entries{no_entry};
    std::vector<double> held_terms = std::vector<double>(held_fields, 0.0), next_terms;
    PairBlock block;
  };
  template <bool Record, bool Energy, bool Virial>
  void pair_forces(std::size_t i_begin, std::size_t i_end, double U, Partial& out);
  // Splits the particles into `threads` ranges of about equal neighbour-list length.
  void update_ranges();
  // fn(c, begin, end) over the particles in `threads` ranges: the force loop's ranges where they
  // are current (each thread then kicks and drifts the particles whose forces it summed, in its
  // own cache), else equal pieces.
  template <class F>
  void for_particle_ranges(F&& fn) {
    const auto chunks = static_cast<std::size_t>(threads);
    if (ranges_.size() != chunks + 1 || ranges_.back() != p.n) return for_chunk_ranges(p.n, threads, fn);
    for_chunks(threads, [&](int c) {
      fn(c, ranges_[static_cast<std::size_t>(c)], ranges_[static_cast<std::size_t>(c) + 1]);
    });
  }
  std::vector<Partial> partials_;
  std::vector<double> packed_;  // x, y, z, R per particle (compute_forces)
  bool packed_current_ = false;  // packed_ written by the drift of this step (kick_drift)
  void refresh_packed();
  GapInput gap_input() const;  // the gap test's view of packed_, the list and the cell
  std::vector<std::uint32_t> held_slot_;  // per list entry: its slot among its range's held contacts, if any
  std::vector<std::uint32_t> spill_slot_;    // per list entry whose j lies beyond its range: the slot
  std::vector<std::uint32_t> spill_marker_;  // scratch of update_ranges
  std::vector<std::size_t> ranges_;  // threads + 1 particle indices
  std::int64_t ranges_build_ = -1;    // neighbour build the ranges were made for
  double elastic_energy_ = 0.0;
  double max_overlap_ = 0.0;
  std::int64_t contacts_ = 0;
};

// Diagnostics computed from the state (not needed by the dynamics).
struct StateSummary {
  double temperature = 0.0;  // <|v'|^2>/3, unweighted
  double kinetic_energy = 0.0;
  double kinetic_energy_lab = 0.0;
  double rotational_energy = 0.0;
  std::array<double, 3> peculiar_momentum{};
};
StateSummary summarize(const System& s);

// Subtracts the mass-weighted mean peculiar velocity, so the cell has no net flow relative to
// the streaming profile (the compression, which moves particles in z without changing their
// velocities, leaves a small one).
void remove_peculiar_momentum(System& s);

}  // namespace granular
