#include "granular/run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <numeric>

#include "granular/checkpoint.hpp"
#include "granular/h5md.hpp"
#include "granular/packing.hpp"
#include "granular/progress.hpp"
#include "granular/system.hpp"
#include "granular/units.hpp"

#ifndef GRANULAR_VERSION
#define GRANULAR_VERSION "unknown"
#endif

namespace granular {

namespace {

struct Schedule {
  std::int64_t compress = 0, prepare = 0, measure = 0, sample = 0;
  std::int64_t measure_start() const { return compress + prepare; }
  std::int64_t total() const { return compress + prepare + measure; }
  bool sample_point(std::int64_t step) const {
    const std::int64_t k = step - measure_start();
    return ((k % sample) + sample) % sample == 0;
  }
};

h5md::ObservableSample observe(const System& s, const StateSummary& sum) {
  h5md::ObservableSample o;
  o.strain = s.cell.shear_rate * s.time;
  const double inv = s.stress.steps > 0 ? 1.0 / static_cast<double>(s.stress.steps) : std::nan("");
  for (int c = 0; c < 9; ++c) {
    o.stress_contact[c] = s.stress.contact[c] * inv;
    o.stress_kinetic[c] = s.stress.kinetic[c] * inv;
  }
  o.temperature = sum.temperature;
  o.kinetic_energy = sum.kinetic_energy;
  o.kinetic_energy_lab = sum.kinetic_energy_lab;
  o.rotational_energy = sum.rotational_energy;
  o.elastic_energy = s.elastic_energy();
  o.work_shear = s.budget.work_shear;
  o.dissipated_normal = s.budget.dissipated_normal;
  o.dissipated_tangential = s.budget.dissipated_tangential;
  o.dissipated_sliding = s.budget.dissipated_sliding;
  return o;
}

void append_frame(h5md::Writer& w, const System& s, const StateSummary& sum, std::vector<double>& unwrapped) {
  const Particles& p = s.p;
  unwrapped = p.x;
  for (std::size_t i = 0; i < p.n; ++i)
    for (int d = 1; d < 3; ++d) unwrapped[3 * i + d] += static_cast<double>(p.image[3 * i + d]) * s.cell.L[d];
  h5md::FrameView f{s.step, s.time, s.cell.offset, unwrapped, p.nonaffine_dx, p.v, p.w};
  w.append(f, observe(s, sum));
}

void check_stability(const System& s, const StateSummary& sum, double dt_over_tc) {
  constexpr double max_overlap = 0.2;  // of the smaller diameter; dense flows stay below 1e-2
  if (!std::isfinite(sum.kinetic_energy_lab) || !std::isfinite(s.elastic_energy()) ||
      s.max_relative_overlap() > max_overlap)
    throw UnstableRun(fmt::format(
        "unstable dynamics at step {} (strain {:.3g}): maximum overlap {:.3g} of the smaller diameter "
        "(limit {}), kinetic energy {:.3g}; reduce run.dt_over_tc (now {:g})",
        s.step, s.cell.shear_rate * s.time, s.max_relative_overlap(), max_overlap, sum.kinetic_energy_lab,
        dt_over_tc));
}

void print_timing(const char* phase, std::int64_t steps, std::size_t n, double wall) {
  if (steps <= 0) return;
  fmt::print("timing phase={} steps={} particles={} wall_s={:.3f} particle_steps_per_s={:.4g}\n", phase, steps, n,
             wall, static_cast<double>(steps) * static_cast<double>(n) / std::max(wall, 1e-9));
  std::fflush(stdout);
}

}  // namespace

void run_scene(const Scene& scene, const RunOptions& opt) {
  std::filesystem::create_directories(opt.out_dir);
  const auto traj_path = opt.out_dir / "trajectory.h5";
  const auto ckpt_path = opt.out_dir / "checkpoint.h5";

  System s;
  s.contact = make_contact_params(scene.k_n, scene.kt_over_kn, scene.friction, scene.restitution, scene.damping);
  const double t_c = contact_time(scene.k_n, reference_m_eff, s.contact.gamma_n_reference);
  s.dt = scene.dt_over_tc * t_c;
  s.cell.shear_rate = scene.shear_rate;
  s.neighbours.skin = scene.skin;

  const double steps_per_strain = 1.0 / (scene.shear_rate * s.dt);
  Schedule sched;
  sched.compress = std::llround(scene.strain_compress * steps_per_strain);
  sched.prepare = std::llround(scene.strain_prepare * steps_per_strain);
  sched.sample = std::max<std::int64_t>(1, std::llround(scene.sample_every * steps_per_strain));
  sched.measure = sched.sample * std::max<std::int64_t>(1, std::llround(scene.strain_measure / scene.sample_every));

  std::unique_ptr<h5md::Writer> writer;
  const std::array<double, 3> target = scene.cell_size;
  double L_insert = 0.0;
  if (opt.resume && std::filesystem::exists(ckpt_path)) {
    const CheckpointInfo info = read_checkpoint(ckpt_path, s);
    if (info.scene_toml != scene.resolved_toml)
      throw SceneError(scene.file + ": the scene (after --set) differs from the one of the run in " +
                       opt.out_dir.string() + "; resume needs the same scene and overrides");
    writer = std::make_unique<h5md::Writer>(traj_path, info.frames);
    L_insert = target[0] * std::cbrt(scene.phi / scene.phi_insert);
    if (!opt.quiet) fmt::print(stderr, "resuming {} at step {} ({} frames kept)\n", traj_path.string(), s.step, info.frames);
  } else {
    insert_random(s, {target, scene.phi, scene.phi_insert, scene.diameter_range, static_cast<std::uint64_t>(scene.seed)});
    L_insert = s.cell.L[0];
    s.compute_forces();
    std::vector<std::int64_t> ids(s.p.n);
    std::iota(ids.begin(), ids.end(), 0);
    std::vector<double> diam(s.p.n);
    for (std::size_t i = 0; i < s.p.n; ++i) diam[i] = 2.0 * s.p.radius[i];
    double vol = 0.0;
    for (double d : diam) vol += std::numbers::pi / 6.0 * d * d * d;
    h5md::RunInfo info;
    info.scene_toml = scene.resolved_toml;
    info.scene_file = scene.file;
    info.version = GRANULAR_VERSION;
    info.flow = scene.flow;
    info.seed = scene.seed;
    info.shear_rate = scene.shear_rate;
    info.dt = s.dt;
    info.phi = vol / (target[0] * target[1] * target[2]);
    info.box = target;
    writer = std::make_unique<h5md::Writer>(traj_path, info, ids, diam, s.p.mass);
    if (!opt.quiet)
      fmt::print(stderr, "{}: N = {}, phi = {:.4f}, dt = {:.5g} (t_c/{:g}), {} steps ({} compress, {} prepare, {} measure)\n",
                 scene.file, s.p.n, info.phi, s.dt, 1.0 / scene.dt_over_tc, sched.total(), sched.compress,
                 sched.prepare, sched.measure);
  }

  std::vector<double> unwrapped;
  struct Phase {
    const char* name;
    std::int64_t begin, end;
  };
  const Phase phases[] = {{"compress", 0, sched.compress},
                          {"prepare", sched.compress, sched.measure_start()},
                          {"measure", sched.measure_start(), sched.total()}};
  for (const Phase& ph : phases) {
    // A fresh run writes the first frame at the start of the measuring window.
    if (ph.begin == sched.measure_start() && s.step == ph.begin && writer->frames() == 0) {
      s.budget = {};
      std::fill(s.p.nonaffine_dx.begin(), s.p.nonaffine_dx.end(), 0.0);
      const StateSummary sum = summarize(s);
      append_frame(*writer, s, sum, unwrapped);
      writer->flush();
      s.stress = {};
      write_checkpoint(ckpt_path, s, {scene.resolved_toml, writer->frames()});
    }
    if (s.step >= ph.end) continue;
    Progress progress(ph.name, ph.end - ph.begin, opt.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t first = s.step;
    while (s.step < ph.end) {
      if (s.step < sched.compress) {
        // Linear approach of the cell edge to its target, affine for the particles.
        auto edge = [&](std::int64_t k) {
          return L_insert + (target[0] - L_insert) * static_cast<double>(k) / static_cast<double>(sched.compress);
        };
        s.rescale(edge(s.step + 1) / edge(s.step));
        if (s.step + 1 == sched.compress) s.cell.L = target;  // no rounding residue in the final cell
      }
      s.advance();
      if (s.step == sched.compress) remove_peculiar_momentum(s);
      progress.update(s.step - ph.begin);
      if (!sched.sample_point(s.step)) continue;
      const StateSummary sum = summarize(s);
      check_stability(s, sum, scene.dt_over_tc);
      if (s.step == sched.measure_start()) continue;  // the first frame is written by the next phase
      if (s.step > sched.measure_start()) {
        append_frame(*writer, s, sum, unwrapped);
        writer->flush();
      }
      s.stress = {};
      write_checkpoint(ckpt_path, s, {scene.resolved_toml, writer->frames()});
    }
    progress.finish();
    print_timing(ph.name, s.step - first,  s.p.n,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  writer->mark_complete();
}

}  // namespace granular
