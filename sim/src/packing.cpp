#include "granular_sim/packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace granular {

namespace {
// Uniform double in [0,1) from the raw 64-bit stream: fixed across standard libraries, so a
// seed gives the same packing everywhere.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
// Numbers the particles slab by slab in z (then y, x), so that neighbours in space are neighbours
// in memory from the start (this order defines the particle ids).
void sort_by_position(System& s) {
  s.p.permute(spatial_order(s.p, s.cell.L));
  std::iota(s.p.id.begin(), s.p.id.end(), 0U);
}

// Diameters drawn uniformly until their volume is the closest to phi of the target cell: each
// drawn diameter is handed to `take`.
template <class Take>
void draw_diameters(std::mt19937_64& rng, const InsertionSpec& spec, const Take& take) {
  const double target_volume = spec.phi * spec.target_cell[0] * spec.target_cell[1] * spec.target_cell[2];
  double volume = 0.0;
  while (true) {
    const double d = spec.diameter_range[0] + (spec.diameter_range[1] - spec.diameter_range[0]) * uniform01(rng);
    const double v = std::numbers::pi / 6.0 * d * d * d;
    // Stop at the particle count whose volume is closest to the target.
    if (volume + v > target_volume) {
      if (volume + v - target_volume < target_volume - volume) take(d);
      break;
    }
    take(d);
    volume += v;
  }
}

}  // namespace

InsertionCount count_insertion(const InsertionSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  InsertionCount c;
  double volume = 0.0;
  draw_diameters(rng, spec, [&](double d) {
    ++c.particles;
    volume += std::numbers::pi / 6.0 * d * d * d;
  });
  c.phi = volume / (spec.target_cell[0] * spec.target_cell[1] * spec.target_cell[2]);
  return c;
}

double solid_fraction(const System& s) {
  double v = 0.0;
  for (double r : s.p.radius) v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return v / s.cell.volume();
}

void insert_random(System& s, const InsertionSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::vector<double> diameters;
  draw_diameters(rng, spec, [&](double d) { diameters.push_back(d); });
  const std::size_t n = diameters.size();
  s.p.resize(n);
  const double scale = std::cbrt(spec.phi / spec.phi_insert);
  for (int d = 0; d < 3; ++d) s.cell.L[d] = spec.target_cell[d] * scale;

  // Grid of bins one maximal diameter wide for the overlap test.
  const double d_max = spec.diameter_range[1];
  std::array<long, 3> nb{};
  for (int d = 0; d < 3; ++d) nb[d] = std::max(1L, static_cast<long>(s.cell.L[d] / d_max));
  std::vector<std::vector<std::uint32_t>> bins(static_cast<std::size_t>(nb[0] * nb[1] * nb[2]));
  auto bin_coord = [&](double x, int d) {
    return std::clamp(static_cast<long>(x / s.cell.L[d] * static_cast<double>(nb[d])), 0L, nb[d] - 1);
  };
  const Cell plain{s.cell.L, 0.0, 0.0};
  for (std::size_t i = 0; i < n; ++i) {
    s.p.set_radius(i, 0.5 * diameters[i]);
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      double* x = &s.p.x[3 * i];
      for (int d = 0; d < 3; ++d) x[d] = s.cell.L[d] * uniform01(rng);
      const std::array<long, 3> b{bin_coord(x[0], 0), bin_coord(x[1], 1), bin_coord(x[2], 2)};
      bool overlap = false;
      for (long dz = -1; dz <= 1 && !overlap; ++dz)
        for (long dy = -1; dy <= 1 && !overlap; ++dy)
          for (long dx = -1; dx <= 1 && !overlap; ++dx) {
            const long bx = (b[0] + dx + nb[0]) % nb[0], by = (b[1] + dy + nb[1]) % nb[1],
                       bz = (b[2] + dz + nb[2]) % nb[2];
            for (std::uint32_t j : bins[static_cast<std::size_t>((bz * nb[1] + by) * nb[0] + bx)]) {
              double rx, ry, rz;
              plain.separation(x, &s.p.x[3 * j], rx, ry, rz);
              const double rmin = s.p.radius[i] + s.p.radius[j];
              if (rx * rx + ry * ry + rz * rz < rmin * rmin) {
                overlap = true;
                break;
              }
            }
          }
      if (!overlap) {
        placed = true;
        bins[static_cast<std::size_t>((b[2] * nb[1] + b[1]) * nb[0] + b[0])].push_back(static_cast<std::uint32_t>(i));
      }
    }
    if (!placed)
      throw std::runtime_error(fmt::format("cannot insert particle {} of {} at phi_insert = {:g}", i, n,
                                           spec.phi_insert));
  }
  sort_by_position(s);
  for (std::size_t i = 0; i < n; ++i) s.p.v[3 * i] = s.cell.streaming_velocity(s.p.x[3 * i + 2]);
}

}  // namespace granular
