#include "granular/system.hpp"

#include "granular/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace granular {

void System::kick() {
  const double h = 0.5 * dt;
  const std::size_t n = p.n;
  for_chunk_ranges(n, threads, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const double a = h * p.inv_mass[i];
      const double b = h * p.inv_inertia[i];
      for (int d = 0; d < 3; ++d) {
        p.v[3 * i + d] += a * p.f[3 * i + d];
        p.w[3 * i + d] += b * p.torque[3 * i + d];
      }
    }
  });
}

void System::drift() {
  cell.advance(dt);
  const double U = cell.image_velocity();
  const std::array<double, 3>& L = cell.L;
  const std::size_t n = p.n;
  partials_.resize(static_cast<std::size_t>(threads));
  for_chunk_ranges(n, threads, [&](int c, std::size_t begin, std::size_t end) {
    double crossing_work = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      double* x = &p.x[3 * i];
      double* v = &p.v[3 * i];
      const double u_old = cell.streaming_velocity(x[2]);
      for (int d = 0; d < 3; ++d) x[d] += dt * v[d];
      // Peculiar streamwise velocity along the step, with u(z) taken at the mean height.
      const double vx_pec = v[0] - 0.5 * (u_old + cell.streaming_velocity(x[2]));
      p.nonaffine_dx[i] += vx_pec * dt;
      neighbours.add_displacement(i, vx_pec * dt, v[1] * dt, v[2] * dt);

      // Lees-Edwards crossing: x shifts by the offset and v_x by the image velocity, so that the
      // peculiar velocity is continuous. The kinetic-energy jump is work done by the boundary.
      if (cell.periodic_z && (x[2] >= L[2] || x[2] < 0.0)) {
        const double s = x[2] >= L[2] ? 1.0 : -1.0;
        x[2] -= s * L[2];
        x[0] -= s * cell.offset;
        const double vx_old = v[0];
        v[0] -= s * U;
        crossing_work += 0.5 * p.mass[i] * (v[0] * v[0] - vx_old * vx_old);
        p.image[3 * i + 2] += static_cast<std::int64_t>(s);
      }
      if (x[1] >= L[1] || x[1] < 0.0) {
        const double s = x[1] >= L[1] ? 1.0 : -1.0;
        x[1] -= s * L[1];
        p.image[3 * i + 1] += static_cast<std::int64_t>(s);
      }
      const double wraps = std::floor(x[0] / L[0]);
      x[0] -= L[0] * wraps;
      if (x[0] >= L[0]) x[0] = 0.0;  // rounding of a value just below zero
      p.image[3 * i] += static_cast<std::int64_t>(wraps);
    }
    partials_[static_cast<std::size_t>(c)].shear_crossings = crossing_work;
  });
  for (const Partial& part : partials_) budget.work_shear += part.shear_crossings;
  time += dt;
  ++step;
  neighbours.add_affine_strain(std::abs(cell.shear_rate) * dt);
}

void System::advance() {
  kick();
  drift();
  compute_forces();
  kick();
  if (track_energy) account_dissipation();
  if (accumulate_stress) accumulate_kinetic_stress();
}

void System::account_dissipation() {
  const double U = cell.image_velocity();
  // Each chunk sums its own pairs; the sums are combined in chunk order.
  for_chunks(threads, [&](int chunk) {
    Partial& part = partials_[static_cast<std::size_t>(chunk)];
    double sums[3] = {0.0, 0.0, 0.0};  // normal, tangential (sticking), sliding
    for (const TouchingPair& c : part.pairs) {
      const double* vi = &p.v[3 * c.i];
      const double* vj = &p.v[3 * c.j];
      const Eigen::Vector3d n(c.n);
      const Eigen::Vector3d v_rel(vi[0] - vj[0] - c.s * U, vi[1] - vj[1], vi[2] - vj[2]);
      const double vn = v_rel.dot(n);
      const Eigen::Vector3d spin = p.radius[c.i] * Eigen::Vector3d(&p.w[3 * c.i]) +
                                   p.radius[c.j] * Eigen::Vector3d(&p.w[3 * c.j]);
      const Eigen::Vector3d v_slip = v_rel - vn * n - spin.cross(n);
      sums[0] += c.damping_force * vn * dt;
      const double lost_t = -Eigen::Vector3d(c.f_t).dot(v_slip) * dt - c.spring_energy_gain;
      sums[c.sliding ? 2 : 1] += lost_t;
    }
    for (int k = 0; k < 3; ++k) part.dissipated[k] = sums[k];
  });
  double diss_n = 0.0, diss_t = 0.0, diss_s = 0.0;
  for (const Partial& part : partials_) {
    diss_n += part.dissipated[0];
    diss_t += part.dissipated[1];
    diss_s += part.dissipated[2];
  }
  budget.dissipated_normal += diss_n;
  budget.dissipated_tangential += diss_t;
  budget.dissipated_sliding += diss_s;
  // Power delivered by the walls: minus the force on each wall particle times its velocity.
  double wall_power = 0.0;
  for (const std::size_t i : p.walls)
    wall_power -= p.f[3 * i] * p.v[3 * i] + p.f[3 * i + 1] * p.v[3 * i + 1] + p.f[3 * i + 2] * p.v[3 * i + 2];
  budget.work_walls += wall_power * dt;
}

void System::apply_body_force() {
  for (std::size_t i = 0; i < p.n; ++i)
    if (p.species[i] == 0) p.f[3 * i + 2] += p.mass[i] * body_force.g * (p.x[3 * i + 2] > body_force.z0 ? 1.0 : -1.0);
}

void System::accumulate_layer_stress() {
  const double h = layer_thickness;
  const auto layers = static_cast<std::size_t>(std::llround(cell.L[2] / h));
  if (stress.layer_contact.size() != 9 * layers) stress.layer_contact.assign(9 * layers, 0.0);
  const double inv_v = 1.0 / (cell.L[0] * cell.L[1] * h);
  const auto layer_of = [&](double z) {
    return static_cast<std::size_t>(std::clamp(std::floor(z / h), 0.0, static_cast<double>(layers - 1)));
  };
  for (const Partial& part : partials_)
  for (const TouchingPair& c : part.pairs) {
    const double b[3] = {c.r * c.n[0], c.r * c.n[1], c.r * c.n[2]};  // x_i - x_j
    const double z_i = p.x[3 * c.i + 2], z_j = z_i - b[2];
    const double lo = std::min(z_i, z_j), hi = std::max(z_i, z_j);
    const std::size_t l_lo = layer_of(lo), l_hi = layer_of(hi);
    for (std::size_t l = l_lo; l <= l_hi; ++l) {
      // Share of the branch vector inside layer l (all of it when the branch lies in one layer).
      const double share = l_lo == l_hi ? 1.0
                                        : (std::min(hi, (static_cast<double>(l) + 1.0) * h) -
                                           std::max(lo, static_cast<double>(l) * h)) / (hi - lo);
      double* out = &stress.layer_contact[9 * l];
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < 3; ++k) out[3 * a + k] += share * b[a] * c.f[k] * inv_v;
    }
  }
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
  ranges_build_ = neighbours.builds();
}

void System::pair_forces(std::size_t i_begin, std::size_t i_end, double U, bool record_pairs, double* f,
                         double* torque, Partial& out) {
  double elastic = 0.0, work = 0.0, max_ov = 0.0, released = 0.0;
  std::array<double, 9> virial{};
  std::int64_t touching = 0;
  for (std::size_t i = i_begin; i < i_end; ++i) {
    const double* x_i = &p.x[3 * i];
    const Eigen::Vector3d v_i(&p.v[3 * i]);
    const Eigen::Vector3d w_i(&p.w[3 * i]);
    const double R_i = p.radius[i];
    const double m_i = p.mass[i];
    for (std::size_t k = neighbours.begin(i); k < neighbours.end(i); ++k) {
      const std::size_t j = neighbours.neighbour(k);
      double dx, dy, dz;
      const int s = cell.separation(x_i, &p.x[3 * j], dx, dy, dz);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double R_sum = R_i + p.radius[j];
      double* spring = neighbours.spring(k);
      if (r2 >= R_sum * R_sum) {
        // Separated pairs lose their history; the energy left in the spring is dissipated.
        if (spring[0] != 0.0 || spring[1] != 0.0 || spring[2] != 0.0) {
          released += 0.5 * contact.k_t * (spring[0] * spring[0] + spring[1] * spring[1] + spring[2] * spring[2]);
          spring[0] = spring[1] = spring[2] = 0.0;
        }
        continue;
      }
      const double r = std::sqrt(r2);
      PairGeometry g{Eigen::Vector3d(dx, dy, dz) / r, r, R_sum - r};
      PairKinematics kin{v_i - Eigen::Vector3d(&p.v[3 * j]) - Eigen::Vector3d(s * U, 0.0, 0.0),
                         w_i, Eigen::Vector3d(&p.w[3 * j]), R_i, p.radius[j],
                         m_i * p.mass[j] / (m_i + p.mass[j])};
      Eigen::Map<Eigen::Vector3d> xi(spring);
      Eigen::Vector3d xi_local = xi;
      const double e_t_old = 0.5 * contact.k_t * xi_local.squaredNorm();
      const ContactResult c = contact_force(contact, g, kin, dt, xi_local);
      xi = xi_local;
      const double e_t = 0.5 * contact.k_t * xi_local.squaredNorm();

      for (int d = 0; d < 3; ++d) {
        f[3 * i + d] += c.force[d];
        f[3 * j + d] -= c.force[d];
        torque[3 * i + d] += c.torque_i[d];
        torque[3 * j + d] += c.torque_j[d];
      }
      const double rvec[3] = {dx, dy, dz};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) virial[3 * a + b] += rvec[a] * c.force[b];

      elastic += 0.5 * contact.k_n * g.delta * g.delta + e_t;
      ++touching;
      if (record_pairs)
        out.pairs.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), static_cast<double>(s), r,
                             {g.n[0], g.n[1], g.n[2]}, {c.force[0], c.force[1], c.force[2]}, c.damping_force,
                             {c.force_t[0], c.force_t[1], c.force_t[2]}, e_t - e_t_old, c.sliding});
      work += s * U * c.force[0] * dt;
      max_ov = std::max(max_ov, g.delta / (2.0 * std::min(R_i, p.radius[j])));
    }
  }
  out.elastic = elastic;
  out.work = work;
  out.max_overlap = max_ov;
  out.released = released;
  out.virial = virial;
  out.touching = touching;
}

void System::compute_forces() {
  neighbours.threads = threads;
  if (neighbours.needs_rebuild()) neighbours.build(p, cell);
  update_ranges();
  const auto chunks = static_cast<std::size_t>(threads);
  partials_.resize(chunks);

  const double U = cell.image_velocity();
  const bool record_pairs = track_energy || (accumulate_stress && layer_thickness > 0.0);
  const std::size_t n3 = 3 * p.n;
  for_chunks(threads, [&](int c) {
    Partial& part = partials_[static_cast<std::size_t>(c)];
    double* f = p.f.data();
    double* t = p.torque.data();
    if (c > 0) {  // later chunks write their own arrays, summed below in chunk order
      part.f.resize(n3);
      part.torque.resize(n3);
      f = part.f.data();
      t = part.torque.data();
    }
    std::fill(f, f + n3, 0.0);
    std::fill(t, t + n3, 0.0);
    part.pairs.clear();
    pair_forces(ranges_[static_cast<std::size_t>(c)], ranges_[static_cast<std::size_t>(c) + 1], U, record_pairs, f,
                t, part);
  });
  if (chunks > 1) {
    for_chunk_ranges(n3, threads, [&](int, std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        double fk = p.f[k], tk = p.torque[k];
        for (std::size_t o = 1; o < chunks; ++o) {
          fk += partials_[o].f[k];
          tk += partials_[o].torque[k];
        }
        p.f[k] = fk;
        p.torque[k] = tk;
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
  if (body_force.g != 0.0) apply_body_force();
  if (accumulate_stress) {
    const double inv_v = 1.0 / cell.volume();
    for (int k = 0; k < 9; ++k) stress.contact[k] += virial[k] * inv_v;
    if (layer_thickness > 0.0) accumulate_layer_stress();
  }
}

void System::accumulate_kinetic_stress() {
  const std::size_t n = p.n;
  partials_.resize(static_cast<std::size_t>(threads));
  for_chunk_ranges(n, threads, [&](int c, std::size_t begin, std::size_t end) {
    std::array<double, 9> k{};
    for (std::size_t i = begin; i < end; ++i) {
      if (p.species[i] != 0) continue;  // walls are boundary, not material
      const double vp[3] = {p.v[3 * i] - cell.streaming_velocity(p.x[3 * i + 2]), p.v[3 * i + 1],
                            p.v[3 * i + 2]};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) k[3 * a + b] += p.mass[i] * vp[a] * vp[b];
    }
    partials_[static_cast<std::size_t>(c)].kinetic = k;
  });
  const double inv_v = 1.0 / cell.volume();
  for (const Partial& part : partials_)
    for (int c = 0; c < 9; ++c) stress.kinetic[c] += part.kinetic[c] * inv_v;
  ++stress.steps;
}

StateSummary summarize(const System& s) {
  const Particles& p = s.p;
  StateSummary out;
  double v2 = 0.0;
  std::size_t flowing = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    if (p.species[i] != 0) continue;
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
    if (s.p.species[i] == 0)
      for (int d = 0; d < 3; ++d) s.p.v[3 * i + d] -= sum.peculiar_momentum[d] / mass;
}

}  // namespace granular
