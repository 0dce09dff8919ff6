#pragma once
// Verlet half list (pairs i < j within R_i + R_j + skin) built from a cell list, with the
// tangential spring of each pair stored beside its entry. A rebuild carries every spring over
// to the new list, so contact history survives rebuilds and boundary crossings (pairs are keyed
// by index, never by image).
#include <cstdint>
#include <vector>

#include "granular/cell.hpp"
#include "granular/particles.hpp"

namespace granular {

class NeighbourList {
 public:
  double skin = 0.2;
  // Chunks of the build and of the rebuild test (see parallel.hpp); the list itself does not
  // depend on it.
  int threads = 1;

  // Builds the list for the current positions, carrying springs over from the previous list.
  void build(const Particles& p, const Cell& cell);
  // Accumulates the peculiar displacement of particle i since the last build.
  void add_displacement(std::size_t i, double dx, double dy, double dz) {
    disp_[3 * i] += dx;
    disp_[3 * i + 1] += dy;
    disp_[3 * i + 2] += dz;
  }
  // Relative change of all pair distances by affine deformation (compression, shear).
  void add_affine_strain(double strain) { affine_strain_ += strain; }
  // True when some pair may have come closer than its listed cutoff.
  bool needs_rebuild() const;

  std::size_t entries() const { return j_.size(); }
  std::size_t begin(std::size_t i) const { return start_[i]; }
  std::size_t end(std::size_t i) const { return start_[i + 1]; }
  std::uint32_t neighbour(std::size_t k) const { return j_[k]; }
  double* spring(std::size_t k) { return &xi_[3 * k]; }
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
  std::vector<std::uint32_t> start_, j_;
  std::vector<double> xi_, disp_;
  double affine_strain_ = 0.0;
  double max_cutoff_ = 0.0;
  std::int64_t builds_ = 0;
  // scratch, kept to avoid allocation in the step
  std::vector<std::uint32_t> new_start_, new_j_, cell_start_, cell_members_, cell_fill_, cell_index_;
  std::vector<std::vector<std::uint32_t>> chunk_j_, chunk_candidates_;
  std::vector<double> new_xi_;
};

}  // namespace granular
