#include "granular_sim/system.hpp"

#include "granular_sim/parallel.hpp"
#include "granular_sim/units.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstring>


namespace granular {

namespace {
// Half kick of particle i: v += h F/m, w += h T/I (both half kicks of the step use it).
inline void half_kick(std::size_t i, double h, double* __restrict v, double* __restrict w,
                      const double* __restrict f, const double* __restrict t, const double* __restrict inv_m,
                      const double* __restrict inv_i) {
  const double a = h * inv_m[i];
  const double b = h * inv_i[i];
  v[3 * i] += a * f[3 * i];
  v[3 * i + 1] += a * f[3 * i + 1];
  v[3 * i + 2] += a * f[3 * i + 2];
  w[3 * i] += b * t[3 * i];
  w[3 * i + 1] += b * t[3 * i + 1];
  w[3 * i + 2] += b * t[3 * i + 2];
}
// Wall seconds of fn().
template <class F>
double seconds_of(F&& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The least of `rounds` measurements timed(c) of each of `candidates` candidates, taken in turn
// within each round, so that a slow spell of the machine does not fall on one candidate alone.
template <class F>
std::vector<double> least_times(std::size_t candidates, int rounds, F&& timed) {
  std::vector<double> seconds(candidates, std::numeric_limits<double>::infinity());
  for (int r = 0; r < rounds; ++r)
    for (std::size_t c = 0; c < candidates; ++c) seconds[c] = std::min(seconds[c], timed(c));
  return seconds;
}
}  // namespace

void System::kick() {
  if (accumulate_stress)
    track_energy ? kick_pass<true, true>() : kick_pass<true, false>();
  else
    track_energy ? kick_pass<false, true>() : kick_pass<false, false>();
}

template <bool Stress, bool Energy>
void System::kick_pass() {
  const double h = 0.5 * dt;
  double* v = p.v.data();
  double* w = p.w.data();
  const double* f = p.f.data();
  const double* t = p.torque.data();
  const double* inv_m = p.inv_mass.data();
  const double* inv_i = p.inv_inertia.data();
  if constexpr (!Stress && !Energy) {
    for_chunk_ranges(p.n, threads, [=](int, std::size_t begin, std::size_t end) {
#pragma omp simd
      for (std::size_t i = begin; i < end; ++i) half_kick(i, h, v, w, f, t, inv_m, inv_i);
    });
    return;
  }
  partials_.resize(static_cast<std::size_t>(threads));
  // The energy terms, dotted with the new velocities. They are cleared as they are read, which
  // saves a pass over them before the next force loop.
  double* const terms = energy_.data();
  const std::size_t n3 = 3 * p.n;
  for_chunk_ranges(p.n, threads, [&](int c, std::size_t begin, std::size_t end) {
    const double* __restrict x = p.x.data();
    const double* __restrict mass = p.mass.data();
    const std::int64_t* __restrict species = p.species.data();
    const double gdot = cell.shear_rate, zm = 0.5 * cell.L[2];
    std::array<double, 9> k{};
    double power_n = 0.0, power_t = 0.0, power_s = 0.0;
    // Blocks that stay in L1: the kick (and kinetic stress) particle by particle, then the
    // powers as dot products over the flat components of the block.
    constexpr std::size_t block = 256;
    for (std::size_t b0 = begin; b0 < end; b0 += block) {
      const std::size_t b1 = std::min(end, b0 + block);
      for (std::size_t i = b0; i < b1; ++i) {
        half_kick(i, h, v, w, f, t, inv_m, inv_i);
        if constexpr (Stress) {
          if (species[i] != species_flowing) continue;  // walls are boundary, not material
          const double vp[3] = {v[3 * i] - gdot * (x[3 * i + 2] - zm), v[3 * i + 1], v[3 * i + 2]};
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) k[3 * a + b] += mass[i] * vp[a] * vp[b];
        }
      }
      if constexpr (Energy) {
        double* __restrict gn = terms;
        double* __restrict gt = terms + n3;
        double* __restrict gs = terms + 2 * n3;
        double* __restrict qs = terms + 3 * n3;
        const double* __restrict vv = v;
        const double* __restrict ww = w;
        const double* __restrict tt = t;
#pragma omp simd reduction(+ : power_n, power_t, power_s)
        for (std::size_t q = 3 * b0; q < 3 * b1; ++q) {
          power_n += gn[q] * vv[q];
          power_t += gt[q] * vv[q] + tt[q] * ww[q];
          power_s += gs[q] * vv[q] - qs[q] * ww[q];
          gn[q] = gt[q] = gs[q] = qs[q] = 0.0;
        }
      }
    }
    Partial& part = partials_[static_cast<std::size_t>(c)];
    part.kinetic = k;
    part.power = {power_n, power_t, power_s};
  });
  if constexpr (Energy) energy_terms_clear_ = true;
  if constexpr (Stress) {
    const double inv_v = 1.0 / cell.volume();
    for (const Partial& part : partials_)
      for (int c = 0; c < 9; ++c) stress.kinetic[c] += part.kinetic[c] * inv_v;
    ++stress.steps;
  }
}

void System::kick_drift() {
  cell.advance(dt);
  const double U = cell.image_velocity();
  const std::size_t n = p.n;
  partials_.resize(static_cast<std::size_t>(threads));
  packed_.resize(4 * n);
  for_chunk_ranges(n, threads, [&](int c, std::size_t begin, std::size_t end) {
    // Local copies: the compiler cannot tell that the stores below leave them alone.
    const double hk = 0.5 * dt, ht = dt, gdot = cell.shear_rate, Lx = cell.L[0], Ly = cell.L[1], Lz = cell.L[2];
    const double zm = 0.5 * Lz, offset = cell.offset;
    const bool periodic_z = cell.periodic_z;
    double* __restrict x = p.x.data();
    double* __restrict v = p.v.data();
    double* __restrict w = p.w.data();
    double* __restrict nonaffine = p.nonaffine_dx.data();
    double* __restrict disp = neighbours.displacements();
    std::int64_t* __restrict image = p.image.data();
    const double* __restrict f = p.f.data();
    const double* __restrict t = p.torque.data();
    const double* __restrict inv_m = p.inv_mass.data();
    const double* __restrict inv_i = p.inv_inertia.data();
    const double* __restrict mass = p.mass.data();
    const double* __restrict radius = p.radius.data();
    double* __restrict packed = packed_.data();  // the gap test's rows, written here for the force loop
    double crossing_work = 0.0, max_disp_sq = 0.0;
    // One scalar pass: vectorised over the stride-3 arrays, the loop spends more on shuffles
    // than it saves, and the boundary crossings come at the price of a well-predicted branch.
    for (std::size_t i = begin; i < end; ++i) {
      half_kick(i, hk, v, w, f, t, inv_m, inv_i);
      const double v0 = v[3 * i], v1 = v[3 * i + 1], v2 = v[3 * i + 2];
      // Drift; the peculiar streamwise velocity along the step takes u(z) at the mean height.
      const double z_old = x[3 * i + 2];
      double x0 = x[3 * i] + ht * v0, x1 = x[3 * i + 1] + ht * v1, x2 = z_old + ht * v2;
      const double vx_pec = v0 - 0.5 * (gdot * (z_old - zm) + gdot * (x2 - zm));
      nonaffine[i] += vx_pec * ht;
      const double d0 = disp[3 * i] + vx_pec * ht, d1 = disp[3 * i + 1] + v1 * ht, d2 = disp[3 * i + 2] + v2 * ht;
      disp[3 * i] = d0;
      disp[3 * i + 1] = d1;
      disp[3 * i + 2] = d2;
      max_disp_sq = std::max(max_disp_sq, d0 * d0 + d1 * d1 + d2 * d2);
      double vx = v0;
      // Lees-Edwards crossing: x shifts by the offset and v_x by the image velocity, so that the
      // peculiar velocity is continuous. The kinetic-energy jump is work done by the boundary.
      if (periodic_z && (x2 >= Lz || x2 < 0.0)) [[unlikely]] {
        const double s = x2 >= Lz ? 1.0 : -1.0;
        x2 -= s * Lz;
        x0 -= s * offset;
        vx = v0 - s * U;
        crossing_work += 0.5 * mass[i] * (vx * vx - v0 * v0);
        image[3 * i + 2] += static_cast<std::int64_t>(s);
      }
      if (x1 >= Ly || x1 < 0.0) [[unlikely]] {
        const double s = x1 >= Ly ? 1.0 : -1.0;
        x1 -= s * Ly;
        image[3 * i + 1] += static_cast<std::int64_t>(s);
      }
      if (x0 >= Lx || x0 < 0.0) [[unlikely]] {
        const double wraps = std::floor(x0 / Lx);
        x0 -= Lx * wraps;
        if (x0 >= Lx) x0 = 0.0;  // rounding of a value just below zero
        image[3 * i] += static_cast<std::int64_t>(wraps);
      }
      v[3 * i] = vx;
      x[3 * i] = x0;
      x[3 * i + 1] = x1;
      x[3 * i + 2] = x2;
      packed[4 * i] = x0;
      packed[4 * i + 1] = x1;
      packed[4 * i + 2] = x2;
      packed[4 * i + 3] = radius[i];
    }
    partials_[static_cast<std::size_t>(c)].shear_crossings = crossing_work;
    partials_[static_cast<std::size_t>(c)].max_displacement_sq = max_disp_sq;
  });
  double max_disp_sq = 0.0;
  for (const Partial& part : partials_) {
    budget.work_shear += part.shear_crossings;
    max_disp_sq = std::max(max_disp_sq, part.max_displacement_sq);
  }
  neighbours.set_max_displacement_sq(max_disp_sq);
  packed_current_ = true;
  time += dt;
  ++step;
  neighbours.add_affine_strain(std::abs(cell.shear_rate) * dt);
}

void System::advance() {
  const double wall_power_start = track_energy ? wall_power() : 0.0;
  kick_drift();
  compute_forces();
  kick();
  if (track_energy) account_dissipation(wall_power_start);
}

double System::wall_power() const {
  double power = 0.0;
  for (const std::size_t i : p.walls)
    power -= p.f[3 * i] * p.v[3 * i] + p.f[3 * i + 1] * p.v[3 * i + 1] + p.f[3 * i + 2] * p.v[3 * i + 2];
  return power;
}

void System::account_dissipation(double wall_power_start) {
  const double U = cell.image_velocity();
  // Powers at the new velocities: P_n = sum m_eff gamma_n v_n.n (dashpots), and for the
  // tangential forces P = sum F_t.v_slip over all and over the sliding contacts; the spring
  // energy gained over the step is not dissipated.
  double p_n = 0.0, p_t = 0.0, p_s = 0.0, image_n = 0.0, image_t = 0.0, image_s = 0.0, gain_t = 0.0,
         gain_s = 0.0;
  for (const Partial& part : partials_) {
    p_n += part.power[0];
    p_t += part.power[1];
    p_s += part.power[2];
    image_n += part.image_normal;
    image_t += part.image_tangential;
    image_s += part.image_sliding;
    gain_t += part.gain_tangential;
    gain_s += part.gain_sliding;
  }
  const double lost_n = (p_n + U * image_n) * dt;
  const double lost_t = -(p_t + U * image_t) * dt - gain_t;
  const double lost_s = -(p_s + U * image_s) * dt - gain_s;
  budget.dissipated_normal += lost_n;
  budget.dissipated_tangential += lost_t - lost_s;
  budget.dissipated_sliding += lost_s;
  // Work of the walls over the step: the trapezoidal rule on their power, from the forces at the
  // start and at the end of the step. The walls move by v dt exactly and velocity Verlet hands
  // the particles touching them the mean of the two forces, so this is the energy the step moves
  // across the walls.
  budget.work_walls += 0.5 * (wall_power_start + wall_power()) * dt;
}

void System::sort_particles() {
  const std::vector<std::uint32_t> order = spatial_order(p, cell.L);
  std::vector<std::uint32_t> new_of_old(p.n);
  for (std::size_t k = 0; k < p.n; ++k) new_of_old[order[k]] = static_cast<std::uint32_t>(k);
  p.permute(order);
  neighbours.permute(new_of_old);
  ranges_build_ = -1;
  packed_current_ = false;  // the rows are in the old order
}

void System::rescale(double s) {
  for (double& xi : p.x) xi *= s;
  for (double& L : cell.L) L *= s;
  cell.offset *= s;
  neighbours.add_affine_strain(std::abs(1.0 - s));
}

void System::update_ranges() {
  const auto chunks = static_cast<std::size_t>(threads);
  if (ranges_build_ == neighbours.builds() && ranges_.size() == chunks + 1 && ranges_.back() == p.n) return;
  // Chunk boundaries where the cumulative neighbour-list length passes c/threads of the total.
  ranges_.assign(chunks + 1, p.n);
  ranges_[0] = 0;
  const double total = static_cast<double>(neighbours.entries());
  std::size_t i = 0;
  for (std::size_t c = 1; c < chunks; ++c) {
    const double goal = total * static_cast<double>(c) / static_cast<double>(chunks);
    while (i < p.n && static_cast<double>(neighbours.begin(i)) < goal) ++i;
    ranges_[c] = i;
  }
  // Each range's neighbours j beyond it (the list has j > i), one spill slot per distinct j,
  // in order of first appearance; entries with such a j record their slot.
  partials_.resize(chunks);
  spill_slot_.assign(neighbours.entries(), 0);
  constexpr std::uint32_t none = 0xffffffffu;
  std::vector<std::uint32_t>& slot_of = spill_marker_;
  slot_of.assign(p.n, none);
  for (std::size_t c = 0; c < chunks; ++c) {
    std::vector<std::uint32_t>& spill_j = partials_[c].spill_j;
    spill_j.clear();
    const std::size_t end = ranges_[c + 1];
    for (std::size_t k = neighbours.begin(ranges_[c]); k < neighbours.begin(end); ++k) {
      const std::uint32_t j = neighbours.neighbour(k);
      if (j < end) continue;
      if (slot_of[j] == none) {
        slot_of[j] = static_cast<std::uint32_t>(spill_j.size());
        spill_j.push_back(j);
      }
      spill_slot_[k] = slot_of[j];
    }
    for (const std::uint32_t j : spill_j) slot_of[j] = none;
  }
  ranges_build_ = neighbours.builds();
}

// The force loop, in two passes over the neighbour entries of particles [i_begin, i_end).
// Pass 1 finds the touching entries (on AVX2 four at a time from packed position rows, elsewhere
// in a loop the compiler vectorises) and releases the springs of pairs that separated. Pass 2 evaluates the contact law of
// contact_law.cpp (the reference, tested on its own) for the touching pairs only, written out
// in scalars with the pair constants hoisted; sim/tests/test_force_kernel.cpp checks that both
// give the same forces. `Record` keeps the touching pairs for the layer stress, `Energy` sums
// the energy terms of the dissipation accounting, `Virial` sums the contact stress; none of
// them changes the forces.
template <bool Record, bool Energy, bool Virial>
void System::pair_forces(std::size_t i_begin, std::size_t i_end, double U, Partial& out) {
  const double* __restrict x = p.x.data();
  double* const f = p.f.data();
  double* const torque = p.torque.data();
  const double* __restrict v = p.v.data();
  const double* __restrict w = p.w.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict mass = p.mass.data();
  const std::uint32_t* __restrict owner = neighbours.owners();
  const std::uint32_t* __restrict jl = neighbours.neighbour_data();
  std::uint8_t* __restrict touch = neighbours.touching();
  double* __restrict springs = neighbours.springs();
  const double k_n = contact.k_n, k_t = contact.k_t, mu = contact.friction;
  const bool per_pair_gamma = contact.damping == DampingConvention::exact;
  const double gamma_ref = contact.gamma_n_reference, gt_over_gn = contact.gamma_t_over_gamma_n;
  const double Lx = cell.L[0], Ly = cell.L[1], Lz = cell.L[2];
  const double inv_Lx = 1.0 / Lx, inv_Ly = 1.0 / Ly, half_Lz = 0.5 * Lz;
  const double offset = cell.offset, dt_step = dt;
  const double z_images = cell.periodic_z ? 1.0 : 0.0;
  // Minimum-image separation x_i - x_j and the z image shift s of j: gap_kernels.hpp's
  // min_image_separation written out over local copies of the cell, which keeps this loop's
  // vectorised form (called through the struct, the compiler orders the pass's sums otherwise).
  const auto separation = [&](std::size_t i, std::size_t j, double& dx, double& dy, double& dz) {
    dz = x[3 * i + 2] - x[3 * j + 2];
    const double s = z_images * (static_cast<double>(dz > half_Lz) - static_cast<double>(dz < -half_Lz));
    dz -= s * Lz;
    dx = x[3 * i] - x[3 * j] - s * offset;
    dx -= Lx * std::nearbyint(dx * inv_Lx);
    dy = x[3 * i + 1] - x[3 * j + 1];
    dy -= Ly * std::nearbyint(dy * inv_Ly);
    return s;
  };

  // Pass 1: gap = r^2 - (R_i + R_j)^2 < 0 for touching pairs.
  const std::size_t k_begin = neighbours.begin(i_begin), k_end = neighbours.begin(i_end);
  out.contact_entries.resize(k_end - k_begin);
  std::uint32_t* __restrict contact_k = out.contact_entries.data();
  // The variant of the CPU (gap_kernels.hpp: all but generic agree to the bit).
  GapState st{touch, springs, contact_k, 0, 0.0};
  gap_pass(gap_kernel, gap_input(), k_begin, k_end, st);
  const std::size_t contacts = st.contacts;
  const double released_sq = st.released_sq;

  // Pass 2: the contact law for the touching pairs, a block of contacts at a time: a loop the
  // compiler vectorises computes the forces and updates the springs (distinct entries), then a
  // plain loop adds the forces to both particles.
  double elastic_n = 0.0, spring_sq = 0.0, work = 0.0, max_ov = 0.0;
  double image_n = 0.0, image_t = 0.0, image_s = 0.0, gain_t = 0.0, gain_s = 0.0;
  // Particles of this range are written in the shared arrays; neighbours j beyond it (j > i
  // always) in the range's own spill arrays, one slot per such neighbour (added after the loop).
  double* const terms = energy_.data();
  const std::uint32_t* __restrict slot = spill_slot_.data();
  const std::size_t n3 = 3 * p.n, spill3 = 3 * out.spill_j.size();
  double* const spill_f = out.f.data();
  double* const spill_torque = out.torque.data();
  double* const spill_terms = out.energy.data();
  // Where the sums of neighbour j of entry k go: 3 values in `shared` (arrays of 3n) or in the
  // range's `spill` (arrays of 3 per slot).
  const auto row_j = [&](double* shared, double* spill, std::size_t j, std::size_t k) {
    return j < i_end ? shared + 3 * j : spill + 3 * static_cast<std::size_t>(slot[k]);
  };
  double v00 = 0, v01 = 0, v02 = 0, v10 = 0, v11 = 0, v12 = 0, v20 = 0, v21 = 0, v22 = 0;
  // c_n = m_eff gamma_n: one gamma_n (lammps) or gamma_n proportional to 1/sqrt(m_eff) (exact).
  const double gamma_unit_mass = gamma_n_for(contact.restitution, k_n, 1.0);
  PairBlock& b = out.block;
  // The normal and tangential energy terms of the current owner, summed over its entries.
  std::size_t acc_owner = p.n;
  double acc[6] = {0, 0, 0, 0, 0, 0};
  const auto flush_owner_terms = [&] {
    if (acc_owner == p.n) return;
    double* ni = terms + 3 * acc_owner;
    double* ti = terms + n3 + 3 * acc_owner;
    for (int c = 0; c < 3; ++c) {
      ni[c] += acc[c];
      ti[c] += acc[3 + c];
    }
    std::fill(acc, acc + 6, 0.0);
  };
  for (std::size_t cb = 0; cb < contacts; cb += PairBlock::size) {
    const std::size_t m = std::min(PairBlock::size, contacts - cb);
    const std::uint32_t* __restrict kk = contact_k + cb;
#pragma omp simd reduction(+ : elastic_n, spring_sq, work, v00, v01, v02, v10, v11, v12, v20, v21, v22, \
                                image_n, image_t, gain_t) reduction(max : max_ov)
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t k = kk[q];
      const std::size_t i = owner[k], j = jl[k];
      double dx, dy, dz;
      const double s = separation(i, j, dx, dy, dz);
      const double R_i = radius[i], R_j = radius[j];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double inv_r = 1.0 / r;
      const double n0 = dx * inv_r, n1 = dy * inv_r, n2 = dz * inv_r;
      const double delta = R_i + R_j - r;
      const double m_i = mass[i], m_j = mass[j];
      const double m_eff = m_i * m_j / (m_i + m_j);
      const double c_n = per_pair_gamma ? gamma_unit_mass * std::sqrt(m_eff) : m_eff * gamma_ref;
      const double c_t = gt_over_gn * c_n;

      const double vr0 = v[3 * i] - v[3 * j] - s * U, vr1 = v[3 * i + 1] - v[3 * j + 1],
                   vr2 = v[3 * i + 2] - v[3 * j + 2];
      const double vn = vr0 * n0 + vr1 * n1 + vr2 * n2;
      const double fn = k_n * delta - c_n * vn;
      // Slip velocity v_rel - vn n - (R_i w_i + R_j w_j) x n.
      const double o0 = R_i * w[3 * i] + R_j * w[3 * j], o1 = R_i * w[3 * i + 1] + R_j * w[3 * j + 1],
                   o2 = R_i * w[3 * i + 2] + R_j * w[3 * j + 2];
      const double vt0 = vr0 - vn * n0 - (o1 * n2 - o2 * n1);
      const double vt1 = vr1 - vn * n1 - (o2 * n0 - o0 * n2);
      const double vt2 = vr2 - vn * n2 - (o0 * n1 - o1 * n0);
      const double x0 = springs[3 * k], x1 = springs[3 * k + 1], x2 = springs[3 * k + 2];
      // Spring: accumulate, then project onto the current tangent plane.
      double s0 = x0 + vt0 * dt_step, s1 = x1 + vt1 * dt_step, s2 = x2 + vt2 * dt_step;
      const double sn = s0 * n0 + s1 * n1 + s2 * n2;
      s0 -= sn * n0;
      s1 -= sn * n1;
      s2 -= sn * n2;
      double ft0 = -(k_t * s0 + c_t * vt0), ft1 = -(k_t * s1 + c_t * vt1), ft2 = -(k_t * s2 + c_t * vt2);
      const double ft_sq = ft0 * ft0 + ft1 * ft1 + ft2 * ft2;
      const double ft_max = mu * std::abs(fn);
      // Coulomb cap; a sliding spring is made consistent with the capped force.
      const bool sliding = ft_sq > ft_max * ft_max;
      const double scale = sliding ? ft_max / std::sqrt(ft_sq) : 1.0;
      const double dv = c_t / k_t;
      s0 = sliding ? scale * (s0 + dv * vt0) - dv * vt0 : s0;
      s1 = sliding ? scale * (s1 + dv * vt1) - dv * vt1 : s1;
      s2 = sliding ? scale * (s2 + dv * vt2) - dv * vt2 : s2;
      ft0 *= scale;
      ft1 *= scale;
      ft2 *= scale;
      // The new spring goes to the block and is stored by the scatter loop: AVX2 has no
      // scatter, and a store through the gathered index would keep the loop scalar.
      b.xi0[q] = s0;
      b.xi1[q] = s1;
      b.xi2[q] = s2;
      const double e_new = s0 * s0 + s1 * s1 + s2 * s2;

      const double F0 = fn * n0 + ft0, F1 = fn * n1 + ft1, F2 = fn * n2 + ft2;
      b.F0[q] = F0;
      b.F1[q] = F1;
      b.F2[q] = F2;
      // n x F_t; the torques are -R n x F_t on both particles.
      b.c0[q] = n1 * ft2 - n2 * ft1;
      b.c1[q] = n2 * ft0 - n0 * ft2;
      b.c2[q] = n0 * ft1 - n1 * ft0;
      if constexpr (Virial) {
        v00 += dx * F0; v01 += dx * F1; v02 += dx * F2;
        v10 += dy * F0; v11 += dy * F1; v12 += dy * F2;
        v20 += dz * F0; v21 += dz * F1; v22 += dz * F2;
      }
      if constexpr (Record) {
        b.dx[q] = dx;
        b.dy[q] = dy;
        b.dz[q] = dz;
      }
      if constexpr (Energy) {
        const double d = c_n * vn;  // dashpot force along n
        b.dn0[q] = d * n0;
        b.dn1[q] = d * n1;
        b.dn2[q] = d * n2;
        // F_t without the rounding residue along n, so that F_t.v_rel = F_t.v_slip + spin terms.
        const double ftn = ft0 * n0 + ft1 * n1 + ft2 * n2;
        const double p0 = ft0 - ftn * n0, p1 = ft1 - ftn * n1, p2 = ft2 - ftn * n2;
        b.ft0[q] = p0;
        b.ft1[q] = p1;
        b.ft2[q] = p2;
        const double gain = 0.5 * k_t * (e_new - (x0 * x0 + x1 * x1 + x2 * x2));
        image_n -= s * d * n0;
        image_t -= s * p0;
        gain_t += gain;
        // The sliding sums come from the loop over the sliding contacts below (GCC 12
        // miscompiles a conditional reduction here: sum -= c ? x : 0 gives wrong sums).
        b.image[q] = s * p0;
        b.gain[q] = gain;
        b.sliding_q[q] = sliding;
      }
      elastic_n += delta * delta;
      spring_sq += e_new;
      work += s * F0;
      max_ov = std::max(max_ov, delta / (2.0 * std::min(R_i, R_j)));
    }
    std::size_t sliding = 0;
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t k = kk[q];
      const std::size_t i = owner[k], j = jl[k];
      const double R_i = radius[i], R_j = radius[j];
      springs[3 * k] = b.xi0[q];
      springs[3 * k + 1] = b.xi1[q];
      springs[3 * k + 2] = b.xi2[q];
      f[3 * i] += b.F0[q];
      f[3 * i + 1] += b.F1[q];
      f[3 * i + 2] += b.F2[q];
      double* fj = row_j(f, spill_f, j, k);
      double* tj = row_j(torque, spill_torque, j, k);
      fj[0] -= b.F0[q];
      fj[1] -= b.F1[q];
      fj[2] -= b.F2[q];
      torque[3 * i] -= R_i * b.c0[q];
      torque[3 * i + 1] -= R_i * b.c1[q];
      torque[3 * i + 2] -= R_i * b.c2[q];
      tj[0] -= R_j * b.c0[q];
      tj[1] -= R_j * b.c1[q];
      tj[2] -= R_j * b.c2[q];
      if constexpr (Record)
        out.pairs.push_back({static_cast<std::uint32_t>(i), {b.dx[q], b.dy[q], b.dz[q]}, {b.F0[q], b.F1[q], b.F2[q]}});
      if constexpr (Energy) {
        // The four sub-arrays: normal, tangential, sliding, sliding spin terms. The entries of
        // one owner i are consecutive: its normal and tangential terms are summed in registers
        // and stored when the owner changes, so that only the neighbour's go through memory.
        if (i != acc_owner) {
          flush_owner_terms();
          acc_owner = i;
        }
        acc[0] += b.dn0[q];
        acc[1] += b.dn1[q];
        acc[2] += b.dn2[q];
        acc[3] += b.ft0[q];
        acc[4] += b.ft1[q];
        acc[5] += b.ft2[q];
        double* nj = row_j(terms, spill_terms, j, k);
        double* tj_ = row_j(terms + n3, spill_terms + spill3, j, k);
        nj[0] -= b.dn0[q];
        nj[1] -= b.dn1[q];
        nj[2] -= b.dn2[q];
        tj_[0] -= b.ft0[q];
        tj_[1] -= b.ft1[q];
        tj_[2] -= b.ft2[q];
        // The sliding contacts of the block, listed in place for the loop below.
        const std::uint32_t slides = b.sliding_q[q];
        b.sliding_q[sliding] = static_cast<std::uint32_t>(q);
        sliding += slides;
      }
    }
    for (std::size_t u = 0; u < sliding; ++u) {
      const std::size_t q = b.sliding_q[u], k = kk[q];
      const std::size_t i = owner[k], j = jl[k];
      image_s -= b.image[q];
      gain_s += b.gain[q];
      double* si = terms + 2 * n3 + 3 * i;
      double* sj = row_j(terms + 2 * n3, spill_terms + 2 * spill3, j, k);
      double* qi = terms + 3 * n3 + 3 * i;
      double* qj = row_j(terms + 3 * n3, spill_terms + 3 * spill3, j, k);
      si[0] += b.ft0[q];
      si[1] += b.ft1[q];
      si[2] += b.ft2[q];
      sj[0] -= b.ft0[q];
      sj[1] -= b.ft1[q];
      sj[2] -= b.ft2[q];
      qi[0] += radius[i] * b.c0[q];
      qi[1] += radius[i] * b.c1[q];
      qi[2] += radius[i] * b.c2[q];
      qj[0] += radius[j] * b.c0[q];
      qj[1] += radius[j] * b.c1[q];
      qj[2] += radius[j] * b.c2[q];
    }
  }
  if constexpr (Energy) flush_owner_terms();
  const double vir[9] = {v00, v01, v02, v10, v11, v12, v20, v21, v22};
  out.elastic = 0.5 * k_n * elastic_n + 0.5 * k_t * spring_sq;
  out.work = work * U * dt_step;
  out.max_overlap = max_ov;
  out.released = 0.5 * k_t * released_sq;
  std::copy(vir, vir + 9, out.virial.begin());
  out.touching = static_cast<std::int64_t>(contacts);
  out.image_normal = image_n;
  out.image_tangential = image_t;
  out.image_sliding = image_s;
  out.gain_tangential = gain_t;
  out.gain_sliding = gain_s;
}

// Position and radius of every particle in one row of four, for the gap test of the force loop.
void System::refresh_packed() {
  packed_.resize(4 * p.n);
  for_chunk_ranges(p.n, threads, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      packed_[4 * i] = p.x[3 * i];
      packed_[4 * i + 1] = p.x[3 * i + 1];
      packed_[4 * i + 2] = p.x[3 * i + 2];
      packed_[4 * i + 3] = p.radius[i];
    }
  });
}

GapInput System::gap_input() const {
  return {packed_.data(), neighbours.owners(), neighbours.neighbour_data(), cell.L[0], cell.L[1], cell.L[2],
          1.0 / cell.L[0], 1.0 / cell.L[1], 0.5 * cell.L[2], cell.offset, cell.periodic_z ? 1.0 : 0.0};
}

System::KernelChoice System::choose_gap_kernel(std::span<const GapKernel> candidates, int rounds) {
  KernelChoice out;
  out.candidates.assign(candidates.begin(), candidates.end());
  out.seconds.assign(candidates.size(), std::numeric_limits<double>::infinity());
  const std::size_t entries = p.n > 0 ? neighbours.begin(p.n) : 0;
  if (candidates.empty() || entries == 0 || neighbours.needs_rebuild()) return out;
  refresh_packed();
  const GapInput in = gap_input();
  std::vector<std::uint8_t> touch(entries);
  std::vector<double> springs(3 * entries);
  std::vector<std::uint32_t> contact_k(entries);
  out.seconds = least_times(candidates.size(), rounds, [&](std::size_t c) {
    std::copy(neighbours.touching(), neighbours.touching() + entries, touch.begin());
    std::copy(neighbours.springs(), neighbours.springs() + 3 * entries, springs.begin());
    GapState st{touch.data(), springs.data(), contact_k.data(), 0, 0.0};
    return seconds_of([&] { gap_pass(candidates[c], in, 0, entries, st); });
  });
  gap_kernel = fastest(out.candidates, out.seconds);
  return out;
}

std::vector<double> System::time_threads(std::span<const int> counts, int steps, int rounds) const {
  return least_times(counts.size(), rounds, [&](std::size_t c) {
    System copy = *this;
    copy.threads = counts[c];
    copy.advance();  // the ranges and scratch arrays of this count, untimed
    return seconds_of([&] {
             for (int k = 0; k < steps; ++k) copy.advance();
           }) /
           std::max(steps, 1);
  });
}

void System::compute_forces() {
  neighbours.threads = threads;
  if (neighbours.needs_rebuild()) {
    if (sort_every > 0 && neighbours.builds() > 0 && neighbours.builds() % sort_every == 0) sort_particles();
    neighbours.build(p, cell);
  }
  update_ranges();
  // The drift of advance() wrote the rows; any other caller may have moved the particles.
  if (!packed_current_) refresh_packed();
  packed_current_ = false;

  const auto chunks = static_cast<std::size_t>(threads);
  partials_.resize(chunks);

  const double U = cell.image_velocity();
  const bool record_pairs = accumulate_stress && pair_observer && record_pairs_every > 0 &&
                            stress.steps % record_pairs_every == 0;
  const std::size_t n3 = 3 * p.n;
  using Kernel = void (System::*)(std::size_t, std::size_t, double, Partial&);
  // [record][energy][virial]
  constexpr Kernel kernels[2][2][2] = {
      {{&System::pair_forces<false, false, false>, &System::pair_forces<false, false, true>},
       {&System::pair_forces<false, true, false>, &System::pair_forces<false, true, true>}},
      {{&System::pair_forces<true, false, false>, &System::pair_forces<true, false, true>},
       {&System::pair_forces<true, true, false>, &System::pair_forces<true, true, true>}}};
  const Kernel kernel = kernels[record_pairs][track_energy][accumulate_stress];
  if (track_energy && energy_.size() != energy_terms * p.n) {
    energy_.assign(energy_terms * p.n, 0.0);
    energy_terms_clear_ = true;
  }
  for_chunks(threads, [&](int c) {
    Partial& part = partials_[static_cast<std::size_t>(c)];
    const std::size_t b = ranges_[static_cast<std::size_t>(c)], e = ranges_[static_cast<std::size_t>(c) + 1];
    // This range's particles in the shared arrays, its neighbours beyond it in its spill arrays.
    const std::size_t spill = part.spill_j.size();
    part.f.assign(3 * spill, 0.0);
    part.torque.assign(3 * spill, 0.0);
    std::fill(p.f.begin() + static_cast<std::ptrdiff_t>(3 * b), p.f.begin() + static_cast<std::ptrdiff_t>(3 * e), 0.0);
    std::fill(p.torque.begin() + static_cast<std::ptrdiff_t>(3 * b),
              p.torque.begin() + static_cast<std::ptrdiff_t>(3 * e), 0.0);
    if (track_energy) {
      part.energy.assign(energy_terms * spill, 0.0);
      if (!energy_terms_clear_)
        for (std::size_t sub = 0; sub < energy_terms / 3; ++sub)
          std::fill(energy_.begin() + static_cast<std::ptrdiff_t>(sub * n3 + 3 * b),
                    energy_.begin() + static_cast<std::ptrdiff_t>(sub * n3 + 3 * e), 0.0);
    }
    part.pairs.clear();
    (this->*kernel)(b, e, U, part);
  });
  if (track_energy) energy_terms_clear_ = false;
  // The spills, in range order (deterministic for a fixed number of threads).
  // The slots of one range are distinct particles, so each range's are added in parallel.
  for (std::size_t c = 0; c + 1 < chunks; ++c) {
    const Partial& part = partials_[c];
    const std::size_t count = 3 * part.spill_j.size();
    for_chunk_ranges(part.spill_j.size(), threads, [&](int, std::size_t begin, std::size_t end) {
      for (std::size_t u = begin; u < end; ++u) {
        const std::size_t j3 = 3 * static_cast<std::size_t>(part.spill_j[u]);
        for (std::size_t d = 0; d < 3; ++d) {
          p.f[j3 + d] += part.f[3 * u + d];
          p.torque[j3 + d] += part.torque[3 * u + d];
          if (track_energy)
            for (std::size_t sub = 0; sub < energy_terms / 3; ++sub)
              energy_[sub * n3 + j3 + d] += part.energy[sub * count + 3 * u + d];
        }
      }
    });
  }

  double elastic = 0.0, work = 0.0, max_ov = 0.0, released = 0.0;
  std::array<double, 9> virial{};
  std::int64_t touching = 0;
  for (const Partial& part : partials_) {
    elastic += part.elastic;
    work += part.work;
    max_ov = std::max(max_ov, part.max_overlap);
    released += part.released;
    for (int k = 0; k < 9; ++k) virial[k] += part.virial[k];
    touching += part.touching;
  }
  elastic_energy_ = elastic;
  max_overlap_ = max_ov;
  contacts_ = touching;
  budget.work_shear += work;
  budget.dissipated_tangential += released;
  if (external_force) external_force(p);
  if (accumulate_stress) {
    const double inv_v = 1.0 / cell.volume();
    for (int k = 0; k < 9; ++k) stress.contact[k] += virial[k] * inv_v;
    if (record_pairs) pair_observer(*this);
  }
}

StateSummary summarize(const System& s) {
  const Particles& p = s.p;
  StateSummary out;
  double v2 = 0.0;
  std::size_t flowing = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    if (p.species[i] != species_flowing) continue;
    ++flowing;
    const double vp[3] = {p.v[3 * i] - s.cell.streaming_velocity(p.x[3 * i + 2]), p.v[3 * i + 1],
                          p.v[3 * i + 2]};
    double vp2 = 0.0, vl2 = 0.0, w2 = 0.0;
    for (int d = 0; d < 3; ++d) {
      vp2 += vp[d] * vp[d];
      vl2 += p.v[3 * i + d] * p.v[3 * i + d];
      w2 += p.w[3 * i + d] * p.w[3 * i + d];
      out.peculiar_momentum[d] += p.mass[i] * vp[d];
    }
    v2 += vp2;
    out.kinetic_energy += 0.5 * p.mass[i] * vp2;
    out.kinetic_energy_lab += 0.5 * p.mass[i] * vl2;
    out.rotational_energy += 0.5 * p.inertia[i] * w2;
  }
  out.temperature = flowing ? v2 / (3.0 * static_cast<double>(flowing)) : 0.0;
  return out;
}

void remove_peculiar_momentum(System& s) {
  const StateSummary sum = summarize(s);
  double mass = 0.0;
  for (double m : s.p.mass) mass += m;
  for (std::size_t i = 0; i < s.p.n; ++i)
    if (s.p.species[i] == species_flowing)
      for (int d = 0; d < 3; ++d) s.p.v[3 * i + d] -= sum.peculiar_momentum[d] / mass;
}

}  // namespace granular
