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
// Half the work of one contact's dissipative terms (System::held_fields: n, m_eff gamma_n v_n,
// F_t on the tangent plane, 1 if it slides) at the relative velocity v (image shift included)
// and the spin sum o = R_i w_i + R_j w_j, without the factor dt / 2: the normal dashpot's, and
// F_t.v minus the power of its torques, o . (n x F_t), for all contacts and for sliding ones.
struct HalfWork {
  double normal, tangential, sliding;
};
inline HalfWork half_work(double n0, double n1, double n2, double d, double p0, double p1, double p2, double slides,
                          double v0, double v1, double v2, double o0, double o1, double o2) {
  const double t = p0 * v0 + p1 * v1 + p2 * v2 -
                   (o0 * (n1 * p2 - n2 * p1) + o1 * (n2 * p0 - n0 * p2) + o2 * (n0 * p1 - n1 * p0));
  return {d * (n0 * v0 + n1 * v1 + n2 * v2), t, slides * t};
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

void System::kick() { accumulate_stress ? kick_pass<true>() : kick_pass<false>(); }

template <bool Stress>
void System::kick_pass() {
  const double h = 0.5 * dt;
  double* v = p.v.data();
  double* w = p.w.data();
  const double* f = p.f.data();
  const double* t = p.torque.data();
  const double* inv_m = p.inv_mass.data();
  const double* inv_i = p.inv_inertia.data();
  if constexpr (!Stress) {
    for_particle_ranges([=](int, std::size_t begin, std::size_t end) {
#pragma omp simd
      for (std::size_t i = begin; i < end; ++i) half_kick(i, h, v, w, f, t, inv_m, inv_i);
    });
    return;
  }
  partials_.resize(static_cast<std::size_t>(threads));
  for_particle_ranges([&](int c, std::size_t begin, std::size_t end) {
    const double* __restrict x = p.x.data();
    const double* __restrict mass = p.mass.data();
    const std::int64_t* __restrict species = p.species.data();
    const double gdot = cell.shear_rate, zm = 0.5 * cell.L[2];
    std::array<double, 9> k{};
    for (std::size_t i = begin; i < end; ++i) {
      half_kick(i, h, v, w, f, t, inv_m, inv_i);
      if (species[i] != species_flowing) continue;  // walls are boundary, not material
      const double vp[3] = {v[3 * i] - gdot * (x[3 * i + 2] - zm), v[3 * i + 1], v[3 * i + 2]};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) k[3 * a + b] += mass[i] * vp[a] * vp[b];
    }
    partials_[static_cast<std::size_t>(c)].kinetic = k;
  });
  const double inv_v = 1.0 / cell.volume();
  for (const Partial& part : partials_)
    for (int c = 0; c < 9; ++c) stress.kinetic[c] += part.kinetic[c] * inv_v;
  ++stress.steps;
}

void System::kick_drift() {
  cell.advance(dt);
  const double U = cell.image_velocity();
  const std::size_t n = p.n;
  partials_.resize(static_cast<std::size_t>(threads));
  packed_.resize(4 * n);
  for_particle_ranges([&](int c, std::size_t begin, std::size_t end) {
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
  // The held work is kept by thread range (a count set between steps changes them).
  if (partials_.size() != static_cast<std::size_t>(threads)) settle_held(true);
  const double wall_power_start = track_energy ? wall_power() : 0.0;
  kick_drift();
  forces();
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
  // The half works of the force loop (this step's forces with the velocities they were computed
  // from, the held ones of the last step with these) and the spring energy gained over the step,
  // which is stored, not dissipated.
  std::array<double, 3> power{};
  double gain_t = 0.0, gain_s = 0.0;
  for (const Partial& part : partials_) {
    for (int c = 0; c < 3; ++c) power[c] += part.power[c];
    gain_t += part.gain_tangential;
    gain_s += part.gain_sliding;
  }
  add_half_works(power, gain_t, gain_s);
  // Work of the walls over the step: the trapezoidal rule on their power, from the forces at the
  // start and at the end of the step. The walls move by v dt exactly and velocity Verlet hands
  // the particles touching them the mean of the two forces, so this is the energy the step moves
  // across the walls.
  budget.work_walls += 0.5 * (wall_power_start + wall_power()) * dt;
}

void System::add_half_works(const std::array<double, 3>& power, double gain_t, double gain_s) {
  const double lost_n = 0.5 * dt * power[0];
  const double lost_t = -0.5 * dt * power[1] - gain_t;
  const double lost_s = -0.5 * dt * power[2] - gain_s;
  budget.dissipated_normal += lost_n;
  budget.dissipated_tangential += lost_t - lost_s;
  budget.dissipated_sliding += lost_s;
}

void System::hold_none() {
  for (Partial& part : partials_) {
    part.held = 0;
    part.held_entries.assign(1, no_entry);
    part.held_terms.assign(held_fields, 0.0);  // one slot of zeros per field
  }
}

void System::add_held_work(const Partial& part, std::size_t hq, double h, std::array<double, 3>& power) const {
  const std::size_t k = part.held_entries[hq];
  const std::size_t i = neighbours.owners()[k], j = neighbours.neighbour(k);
  double dx, dy, dz;
  const double s = min_image_separation(gap_input(), &p.x[3 * i], &p.x[3 * j], dx, dy, dz);
  const std::size_t hc = part.held + 1;
  double r[held_fields];
  for (std::size_t e = 0; e < held_fields; ++e) r[e] = part.held_terms[e * hc + hq];
  // Velocity of particle i after a half kick of h from the current forces, as half_kick does it.
  const auto velocity = [&](const std::vector<double>& v, const std::vector<double>& rate,
                            const std::vector<double>& inv, std::size_t a, int d) {
    return v[3 * a + d] + h * inv[a] * rate[3 * a + d];
  };
  double vr[3], o[3];
  for (int d = 0; d < 3; ++d) {
    vr[d] = velocity(p.v, p.f, p.inv_mass, i, d) - velocity(p.v, p.f, p.inv_mass, j, d);
    o[d] = p.radius[i] * velocity(p.w, p.torque, p.inv_inertia, i, d) +
           p.radius[j] * velocity(p.w, p.torque, p.inv_inertia, j, d);
  }
  vr[0] -= s * cell.image_velocity();
  const HalfWork hw = half_work(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], vr[0], vr[1], vr[2], o[0], o[1], o[2]);
  power[0] += hw.normal;
  power[1] += hw.tangential;
  power[2] += hw.sliding;
}

void System::settle_held(bool kicked) {
  if (std::all_of(partials_.begin(), partials_.end(), [](const Partial& part) { return part.held == 0; })) return;
  // Held entries of another list (built outside compute_forces) cannot be read.
  if (held_build_ != neighbours.builds()) return hold_none();
  std::array<double, 3> power{};
  for (const Partial& part : partials_)
    for (std::size_t hq = 0; hq < part.held; ++hq) add_held_work(part, hq, kicked ? 0.5 * dt : 0.0, power);
  hold_none();
  add_half_works(power, 0.0, 0.0);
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
  settle_held(false);  // the held contacts are kept by range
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
  // in ascending order of j; entries with such a j record their slot.
  partials_.resize(chunks);
  spill_slot_.assign(neighbours.entries(), 0);
  constexpr std::uint32_t none = 0xffffffffu;
  std::vector<std::uint32_t>& slot_of = spill_marker_;
  slot_of.assign(p.n, none);
  for (std::size_t c = 0; c < chunks; ++c) {
    std::vector<std::uint32_t>& spill_j = partials_[c].spill_j;
    spill_j.clear();
    const std::size_t end = ranges_[c + 1];
    const std::size_t k_begin = neighbours.begin(ranges_[c]), k_end = neighbours.begin(end);
    for (std::size_t k = k_begin; k < k_end; ++k) {
      const std::uint32_t j = neighbours.neighbour(k);
      if (j >= end && slot_of[j] == none) {
        slot_of[j] = 0;
        spill_j.push_back(j);
      }
    }
    std::sort(spill_j.begin(), spill_j.end());
    for (std::size_t u = 0; u < spill_j.size(); ++u) slot_of[spill_j[u]] = static_cast<std::uint32_t>(u);
    for (std::size_t k = k_begin; k < k_end; ++k) {
      const std::uint32_t j = neighbours.neighbour(k);
      if (j >= end) spill_slot_[k] = slot_of[j];
    }
    for (const std::uint32_t j : spill_j) slot_of[j] = none;
    // The slots whose j lies in range t, for t > c: [spill_split[t], spill_split[t + 1]).
    std::vector<std::size_t>& split = partials_[c].spill_split;
    split.resize(chunks + 1);
    for (std::size_t t = 0; t <= chunks; ++t)  // 0 up to range c + 1, all slots at the end
      split[t] = static_cast<std::size_t>(std::lower_bound(spill_j.begin(), spill_j.end(), ranges_[t]) - spill_j.begin());
  }
  ranges_build_ = neighbours.builds();
}

// The force loop, in two passes over the neighbour entries of particles [i_begin, i_end).
// Pass 1 finds the touching entries (on AVX2 four at a time from packed position rows, elsewhere
// in a loop the compiler vectorises) and releases the springs of pairs that separated. Pass 2 evaluates the contact law of
// contact_law.cpp (the reference, tested on its own) for the touching pairs only, written out
// in scalars with the pair constants hoisted; sim/tests/test_force_kernel.cpp checks that both
// give the same forces. `Record` keeps the touching pairs for the layer stress, `Energy` sums
// the half works of the dissipation (and holds this step's terms), `Virial` sums the contact stress; none of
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
  out.contact_entries.resize(k_end - k_begin + 1);  // and a sentinel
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
  double power_n = 0.0, power_t = 0.0, power_s = 0.0, gain_t = 0.0, gain_s = 0.0;
  // Particles of this range are written in the shared arrays; neighbours j beyond it (j > i
  // always) in the range's own spill arrays, one slot per such neighbour (added after the loop).
  const std::uint32_t* __restrict slot = spill_slot_.data();
  double* const spill_f = out.f.data();
  double* const spill_torque = out.torque.data();
  // Where the sums of neighbour j of entry k go: 3 values in `shared` (arrays of 3n) or in the
  // range's `spill` (arrays of 3 per slot).
  const auto row_j = [&](double* shared, double* spill, std::size_t j, std::size_t k) {
    return j < i_end ? shared + 3 * j : spill + 3 * static_cast<std::size_t>(slot[k]);
  };
  double v00 = 0, v01 = 0, v02 = 0, v10 = 0, v11 = 0, v12 = 0, v20 = 0, v21 = 0, v22 = 0;
  // c_n = m_eff gamma_n: one gamma_n (lammps) or gamma_n proportional to 1/sqrt(m_eff) (exact).
  const double gamma_unit_mass = gamma_n_for(contact.restitution, k_n, 1.0);
  PairBlock& b = out.block;
  // The held contacts of the last step (system.hpp): an entry's slot is read through
  // held_slot_ and checked against the entry held there, which is the sentinel beyond the last.
  constexpr std::size_t HF = held_fields;
  std::uint32_t* __restrict held_slot = held_slot_.data();
  const std::uint32_t* __restrict held_k = out.held_entries.data();
  const double* __restrict held = out.held_terms.data();
  const std::uint32_t held_count = static_cast<std::uint32_t>(out.held);
  // Terms are stored by field, each field over the contacts and a slot of zeros.
  const std::size_t HC = held_count + 1, NC = contacts + 1;
  if constexpr (Energy) out.next_terms.resize(HF * NC);
  double* __restrict next = out.next_terms.data();
  for (std::size_t cb = 0; cb < contacts; cb += PairBlock::size) {
    const std::size_t m = std::min(PairBlock::size, contacts - cb);
    const std::uint32_t* __restrict kk = contact_k + cb;
#pragma omp simd reduction(+ : elastic_n, spring_sq, work, v00, v01, v02, v10, v11, v12, v20, v21, v22, \
                                power_n, power_t, power_s, gain_t, gain_s) reduction(max : max_ov)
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
        // The second half of the held work of this pair, if it touched at the last step: the
        // terms of that step's forces dotted with these velocities (zero weight otherwise).
        const std::uint32_t slot_k = held_slot[k];
        const std::size_t hq = slot_k < held_count ? slot_k : held_count;
        const double was = static_cast<double>(held_k[hq] == kk[q]);
        const double hr0 = held[hq], hr1 = held[HC + hq], hr2 = held[2 * HC + hq], hr3 = held[3 * HC + hq],
                     hr4 = held[4 * HC + hq], hr5 = held[5 * HC + hq], hr6 = held[6 * HC + hq], hr7 = held[7 * HC + hq];
        const HalfWork held_half = half_work(hr0, hr1, hr2, hr3, hr4, hr5, hr6, hr7, vr0, vr1, vr2, o0, o1, o2);
        power_n += was * held_half.normal;
        power_t += was * held_half.tangential;
        power_s += was * held_half.sliding;
        // The first half of this step's: with the velocities the forces came from.
        const double d = c_n * vn;  // dashpot force along n
        // F_t without the rounding residue along n, so that F_t.v_rel = F_t.v_slip + spin terms.
        const double ftn = ft0 * n0 + ft1 * n1 + ft2 * n2;
        const double p0 = ft0 - ftn * n0, p1 = ft1 - ftn * n1, p2 = ft2 - ftn * n2;
        const double slides = sliding ? 1.0 : 0.0;
        const HalfWork own_half = half_work(n0, n1, n2, d, p0, p1, p2, slides, vr0, vr1, vr2, o0, o1, o2);
        power_n += own_half.normal;
        power_t += own_half.tangential;
        power_s += own_half.sliding;
        const double gain = 0.5 * k_t * (e_new - (x0 * x0 + x1 * x1 + x2 * x2));
        gain_t += gain;
        gain_s += slides * gain;
        // This contact's terms, held for the next step.
        double* __restrict h = next + cb + q;
        h[0] = n0;
        h[NC] = n1;
        h[2 * NC] = n2;
        h[3 * NC] = d;
        h[4 * NC] = p0;
        h[5 * NC] = p1;
        h[6 * NC] = p2;
        h[7 * NC] = slides;
      }
      elastic_n += delta * delta;
      spring_sq += e_new;
      work += s * F0;
      max_ov = std::max(max_ov, delta / (2.0 * std::min(R_i, R_j)));
    }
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
        held_slot[k] = static_cast<std::uint32_t>(cb + q);
      }
    }
  }
  if constexpr (Energy) {
    // The held contacts that no longer touch: the second half of their work at these velocities.
    std::array<double, 3> separated{};
    for (std::uint32_t hq = 0; hq < held_count; ++hq)
      if (!touch[held_k[hq]]) add_held_work(out, hq, 0.0, separated);
    power_n += separated[0];
    power_t += separated[1];
    power_s += separated[2];
    // This step's contacts are held in turn; the sentinel and the slot of zeros end the lists.
    contact_k[contacts] = no_entry;
    for (std::size_t c = 0; c < HF; ++c) next[c * NC + contacts] = 0.0;
    std::swap(out.held_entries, out.contact_entries);
    std::swap(out.held_terms, out.next_terms);
    out.held = contacts;
  }
  const double vir[9] = {v00, v01, v02, v10, v11, v12, v20, v21, v22};
  out.elastic = 0.5 * k_n * elastic_n + 0.5 * k_t * spring_sq;
  out.work = work * U * dt_step;
  out.max_overlap = max_ov;
  out.released = 0.5 * k_t * released_sq;
  std::copy(vir, vir + 9, out.virial.begin());
  out.touching = static_cast<std::int64_t>(contacts);
  out.power = {power_n, power_t, power_s};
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
  // Outside a step: the held work is what the next step would have added, and these forces'
  // own work is not a step's (their first half kick is the next step's start).
  settle_held(true);
  forces();
  hold_none();
}

void System::forces() {
  neighbours.threads = threads;
  // Held work refers to list entries and thread ranges: it is settled before either changes,
  // and when the budget is no longer kept.
  const bool rebuild = neighbours.needs_rebuild();
  if (rebuild || !track_energy) settle_held(false);
  if (rebuild) {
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
  using Kernel = void (System::*)(std::size_t, std::size_t, double, Partial&);
  // [record][energy][virial]
  constexpr Kernel kernels[2][2][2] = {
      {{&System::pair_forces<false, false, false>, &System::pair_forces<false, false, true>},
       {&System::pair_forces<false, true, false>, &System::pair_forces<false, true, true>}},
      {{&System::pair_forces<true, false, false>, &System::pair_forces<true, false, true>},
       {&System::pair_forces<true, true, false>, &System::pair_forces<true, true, true>}}};
  const Kernel kernel = kernels[record_pairs][track_energy][accumulate_stress];
  if (track_energy && held_slot_.size() < neighbours.entries()) held_slot_.resize(neighbours.entries(), no_entry);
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
    part.pairs.clear();
    (this->*kernel)(b, e, U, part);
  });
  // The spills, each by the thread of the range its particle lies in (whose cache holds it for
  // the kicks), in range order for every particle (deterministic for a fixed number of threads).
  if (chunks > 1)
    for_chunks(threads, [&](int t) {
      const auto tu = static_cast<std::size_t>(t);
      for (std::size_t c = 0; c < tu; ++c) {
        const Partial& part = partials_[c];
        for (std::size_t u = part.spill_split[tu]; u < part.spill_split[tu + 1]; ++u) {
          const std::size_t j3 = 3 * static_cast<std::size_t>(part.spill_j[u]);
          for (std::size_t d = 0; d < 3; ++d) {
            p.f[j3 + d] += part.f[3 * u + d];
            p.torque[j3 + d] += part.torque[3 * u + d];
          }
        }
      }
    });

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
  held_build_ = neighbours.builds();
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
