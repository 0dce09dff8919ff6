#pragma once
// Verlet half list (pairs i < j within R_i + R_j + skin) built from a cell list, with the
// tangential spring of each pair stored beside its entry. A rebuild carries every spring over
// to the new list, so contact history survives rebuilds and boundary crossings (pairs are keyed
// by index, never by image).
#include <cstdint>
#include <vector>

#include "granular_sim/cell.hpp"
#include "granular_sim/particles.hpp"

namespace granular {

class NeighbourList {
 public:
  double skin = 0.2;
  // Chunks of the build (see parallel.hpp); the list itself does not depend on it.
  int threads = 1;

  // Builds the list for the current positions, carrying springs over from the previous list.
  void build(const Particles& p, const Cell& cell);
  // Peculiar displacements since the last build, 3 per particle, which the integrator
  // accumulates.
  double* displacements() { return disp_.data(); }
  // The largest squared displacement after the integrator's pass over displacements() (the
  // integrator reduces it, so the rebuild test needs no pass of its own).
  void set_max_displacement_sq(double d2) { max_disp_sq_ = d2; }
  // Relative change of all pair distances by affine deformation (compression, shear).
  void add_affine_strain(double strain) { affine_strain_ += strain; }
  // Follows a renumbering of the particles (new_of_old[i] is the new index of particle i): the
  // same pairs and springs, listed under the new indices (a spring changes sign where the order
  // of its pair flips).
  void permute(const std::vector<std::uint32_t>& new_of_old);
  // True when some pair may have come closer than its listed cutoff.
  bool needs_rebuild() const;

  std::size_t entries() const { return j_.size(); }
  std::size_t begin(std::size_t i) const { return start_[i]; }
  std::size_t end(std::size_t i) const { return start_[i + 1]; }
  std::uint32_t neighbour(std::size_t k) const { return j_[k]; }
  // Flat views of the list for the force loop: entry k pairs owner(k) = i with neighbour(k) = j.
  const std::uint32_t* owners() const { return owner_.data(); }
  const std::uint32_t* neighbour_data() const { return j_.data(); }
  // Per entry: 1 if the pair touched at the last force evaluation (its spring is not zero).
  std::uint8_t* touching() { return touch_.data(); }
  double* spring(std::size_t k) { return &xi_[3 * k]; }
  double* springs() { return xi_.data(); }  // 3 per entry
  const double* spring(std::size_t k) const { return &xi_[3 * k]; }
  std::int64_t builds() const { return builds_; }

  // Raw state, for checkpoints: restoring it makes a resumed run bit-identical.
  struct State {
    std::vector<std::uint32_t> start, j;
    std::vector<double> xi, disp;
    double affine_strain = 0.0, max_cutoff = 0.0;
    std::int64_t builds = 0;
  };
  State state() const;
  void restore(State s);

 private:
  std::vector<std::uint32_t> start_, j_, owner_;
  std::vector<std::uint8_t> touch_;
  std::vector<double> xi_, disp_;
  double affine_strain_ = 0.0;
  double max_cutoff_ = 0.0;
  double max_disp_sq_ = 0.0;
  std::int64_t builds_ = 0;
  // scratch, kept to avoid allocation in the step
  std::vector<std::uint32_t> new_start_, new_j_, cell_start_, cell_members_, cell_fill_, cell_index_;
  std::vector<std::vector<std::uint32_t>> chunk_j_, chunk_candidates_;
  std::vector<double> new_xi_;
  // owner_ and touch_ from start_ and xi_ (after a build, a renumbering or a restore).
  void derive_entry_data();
};

}  // namespace granular
