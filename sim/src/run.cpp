#include "granular_sim/run.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <optional>
#include <string_view>

#include "granular_sim/checkpoint.hpp"
#include "granular_sim/concave.hpp"
#include "granular_sim/initial_state.hpp"
#include "granular_sim/packing.hpp"
#include "granular_sim/parallel.hpp"
#include "granular_sim/progress.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"
#include "granular_trajectory/disk.hpp"
#include "granular_trajectory/folder_lock.hpp"
#include "granular_trajectory/h5md.hpp"
#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/input_error.hpp"
#include "monitors.hpp"
#include "run_folder.hpp"

#ifndef GRANULAR_VERSION
#define GRANULAR_VERSION "unknown"
#endif

namespace granular {

namespace {

// Steps of each phase. Homogeneous shear: compress, prepare, measure. Concave flow: compress and
// `homogeneous` in the Lees-Edwards cell (skipped when the state comes from initial.from), then
// the walls and the body force are switched on for prepare and measure.
bool is_concave(const Scene& scene) { return scene.flow == Flow::concave; }


h5md::ObservableSample observe(const System& s, const StateSummary& sum, double shear_rate, std::size_t layers) {
  h5md::ObservableSample o;
  o.strain = shear_rate * s.time;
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
  if (layers > 0) {
    o.layer_stress_contact.assign(9 * layers, 0.0);
    const double inv_layer =
        s.stress.layer_steps > 0 ? 1.0 / static_cast<double>(s.stress.layer_steps) : std::nan("");
    for (std::size_t k = 0; k < std::min(o.layer_stress_contact.size(), s.stress.layer_contact.size()); ++k)
      o.layer_stress_contact[k] = s.stress.layer_contact[k] * inv_layer;
    o.work_walls = s.budget.work_walls;
  }
  return o;
}

// Scratch of append_frame, kept across frames.
struct FrameBuffers {
  std::vector<double> unwrapped, nonaffine_dx, v, w;
};

// Positions as written: y and z unwrapped; x wrapped in the Lees-Edwards frame, or unwrapped
// where there is no Lees-Edwards boundary (concave flow).

h5md::ObservableSample append_frame(h5md::Writer& w, const System& s, const StateSummary& sum, const Scene& scene,
                                    FrameBuffers& buffers) {
  const Particles& p = s.p;
  // Frames list the particles in id order, whatever the slot order of the moment.
  std::vector<double>& unwrapped = buffers.unwrapped;
  p.to_id_order(p.x, 3, unwrapped);
  const int first = is_concave(scene) ? 0 : 1;
  for (std::size_t i = 0; i < p.n; ++i)
    for (int d = first; d < 3; ++d)
      unwrapped[3 * p.id[i] + d] += static_cast<double>(p.image[3 * i + d]) * s.cell.L[d];
  p.to_id_order(p.nonaffine_dx, 1, buffers.nonaffine_dx);
  p.to_id_order(p.v, 3, buffers.v);
  p.to_id_order(p.w, 3, buffers.w);
  h5md::FrameView f{s.step, s.time, s.cell.offset, unwrapped, buffers.nonaffine_dx, buffers.v, buffers.w};
  const h5md::ObservableSample o = observe(s, sum, scene.shear_rate, layer_count(scene));
  w.append(f, o);
  return o;
}


// One line per phase on stdout and appended to OUT/timing.txt (a resumed run appends its own
// phases, so the file sums to the cost of the whole run).
void print_timing(const std::filesystem::path& file, const char* phase, std::int64_t steps, std::size_t n,
                  double wall, int threads, GapKernel kernel) {
  if (steps <= 0) return;
  const std::string line = fmt::format(
      "timing phase={} steps={} particles={} wall_s={:.3f} particle_steps_per_s={:.4g} threads={} kernel={}\n", phase,
      steps, n, wall, static_cast<double>(steps) * static_cast<double>(n) / std::max(wall, 1e-9), threads,
      kernel_name(kernel));
  fmt::print("{}", line);
  std::fflush(stdout);
  const std::string what = fmt::format("the timing of phase {}", phase);
  require_space(file, line.size(), what);
  std::FILE* f = std::fopen(file.c_str(), "a");
  if (!f) throw WriteError(file, what, "cannot open it");
  const bool written = std::fputs(line.c_str(), f) >= 0 && std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !written) throw WriteError(file, what, "the write failed (is the disk full?)");
}



// Steps between frames, before make_schedule's floor of one step (check_schedule refuses fewer
// than min_sample_steps).
std::int64_t sample_steps(const Scene& scene, double dt) {
  return std::llround(scene.sample_every * (1.0 / (scene.shear_rate * dt)));
}

}  // namespace

double scene_timestep(const Scene& scene) {
  const ContactParams c =
      make_contact_params(scene.k_n, scene.kt_over_kn, scene.friction, scene.restitution, scene.damping);
  return scene.dt_over_tc * contact_time(scene.k_n, reference_m_eff, c.gamma_n_reference);
}


Schedule make_schedule(const Scene& scene, double dt) {
  const double steps_per_strain = 1.0 / (scene.shear_rate * dt);
  Schedule sched;
  if (!(is_concave(scene) && !scene.initial_from.empty())) {
    sched.compress = std::llround(scene.strain_compress * steps_per_strain);
    sched.homogeneous = is_concave(scene) ? std::llround(scene.strain_homogeneous * steps_per_strain) : 0;
  }
  sched.prepare = std::llround(scene.strain_prepare * steps_per_strain);
  sched.sample = std::max<std::int64_t>(1, sample_steps(scene, dt));
  sched.measure = sched.sample * std::max<std::int64_t>(1, std::llround(scene.strain_measure / scene.sample_every));
  return sched;
}

double expected_particles(const Scene& scene) {
  const double a = scene.diameter_range[0], b = scene.diameter_range[1];
  const double mean_d3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  const double volume = scene.cell_size[0] * scene.cell_size[1] * scene.cell_size[2];
  return scene.phi * volume / (std::numbers::pi / 6.0 * mean_d3);
}

namespace {

std::uint64_t machine_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                               : std::uint64_t{1} << 40;
}

// About the memory of a particle in the engine: its state, its entries in the neighbour list
// (springs, held dissipation terms), the frame buffers; an upper estimate.
constexpr double bytes_per_particle = 4096.0;

std::string cell_text(const Scene& scene) {
  return fmt::format("[{:g}, {:g}, {:g}]", scene.cell_size[0], scene.cell_size[1], scene.cell_size[2]);
}

}  // namespace

void check_scene_feasible(const Scene& scene, bool allow_long) {
  const auto err = [&](const std::string& what) { return SceneError(scene.file + ": " + what); };
  const bool concave = is_concave(scene);
  const bool inserts = !(concave && !scene.initial_from.empty());  // otherwise the state of initial.from
  const double d_max = scene.diameter_range[1];
  const double shortest = std::min({scene.cell_size[0], scene.cell_size[1], scene.cell_size[2]});

  // A particle and its skin must fit in half the cell, or it meets its own periodic image.
  if (inserts && d_max + scene.skin > 0.5 * shortest)
    throw err(fmt::format(
        "particles.diameter_range = [{:g}, {:g}] with neighbour.skin = {:g} in cell.size {}: a "
        "particle of {:g} d with its skin spans more than half the smallest cell edge ({:g} d) and "
        "would touch its own periodic image (allowed: particles.diameter_range up to {:g})",
        scene.diameter_range[0], d_max, scene.skin, cell_text(scene), d_max, 0.5 * shortest,
        0.5 * shortest - scene.skin));

  // Step counts in floating point first: a count beyond 2^53 is neither counted nor rounded.
  const double dt = scene_timestep(scene);
  const double per_strain = 1.0 / (scene.shear_rate * dt);
  struct Part {
    const char* key;
    double strain;
  };
  std::vector<Part> parts;
  if (inserts) parts.push_back({"run.strain_compress", scene.strain_compress});
  if (inserts && concave) parts.push_back({"run.strain_homogeneous", scene.strain_homogeneous});
  parts.push_back({"run.strain_prepare", scene.strain_prepare});
  parts.push_back({"run.strain_measure", scene.strain_measure});
  parts.push_back({"run.sample_every", scene.sample_every});
  double total = 0.0;
  for (const Part& part : parts) {
    const double steps = part.strain * per_strain;
    if (!(steps < max_steps))
      throw err(fmt::format(
          "{} = {:g} is {:.3g} timesteps (dt = run.dt_over_tc t_c = {:.3g}, flow.shear_rate = {:g}), "
          "more than the {:.3g} (2^53) the engine counts: raise run.dt_over_tc (now {:g}) or "
          "flow.shear_rate, or lower {}",
          part.key, part.strain, steps, dt, scene.shear_rate, max_steps, scene.dt_over_tc, part.key));
    if (std::string_view(part.key) != "run.sample_every") total += steps;
  }
  if (!(total < max_steps))
    throw err(
        fmt::format("the run is {:.3g} timesteps, more than the {:.3g} (2^53) the engine counts: raise "
                    "run.dt_over_tc (now {:g}) or lower the strains",
                    total, max_steps, scene.dt_over_tc));

  // A concave run from initial.from has neither compression nor homogeneous phase: without a step
  // of preparation the first frame's interval averages (the stresses) would average no step.
  if (!inserts && std::llround(scene.strain_prepare * per_strain) < 1)
    throw err(fmt::format(
        "run.strain_prepare = {:g} is {:.3g} timesteps: a concave run from initial.from starts its "
        "measuring window with it, and the first frame's stresses (interval averages) need at least "
        "one step before it (allowed: run.strain_prepare >= {:.3g}; one run.sample_every, {:g}, is usual)",
        scene.strain_prepare, scene.strain_prepare * per_strain, 0.5 / per_strain, scene.sample_every));

  // The compression: at least one step, and slow enough that the affine rescaling does not push
  // neighbouring particles into each other beyond the overlap limit within a contact time.
  if (inserts) {
    if (std::llround(scene.strain_compress * per_strain) < 1)
      throw err(fmt::format(
          "run.strain_compress = {:g} is {:.3g} timesteps: the compression from particles.phi_insert "
          "= {:g} to particles.phi = {:g} must take at least one step (allowed: run.strain_compress "
          ">= {:.3g})",
          scene.strain_compress, scene.strain_compress * per_strain, scene.phi_insert, scene.phi,
          0.5 / per_strain));
    const ContactParams c =
        make_contact_params(scene.k_n, scene.kt_over_kn, scene.friction, scene.restitution, scene.damping);
    const double t_c = contact_time(scene.k_n, reference_m_eff, c.gamma_n_reference);
    const double squeeze = std::cbrt(scene.phi / scene.phi_insert) - 1.0;  // relative change of the edges
    const double closing = squeeze * scene.shear_rate / scene.strain_compress * t_c;  // d per contact time
    if (closing > max_overlap)
      throw err(
          fmt::format("run.strain_compress = {:g} compresses the cell from particles.phi_insert = {:g} to "
                      "particles.phi = {:g} so fast that neighbouring particles close by {:.3g} d within a "
                      "contact time (t_c = {:.4g}), more than the overlap limit of {:g} d (allowed: "
                      "run.strain_compress >= {:.3g}, or a larger particles.phi_insert)",
                      scene.strain_compress, scene.phi_insert, scene.phi, closing, t_c, max_overlap,
                      squeeze * scene.shear_rate * t_c / max_overlap));
  }

  // Memory, before anything is allocated: the particles, the grid of the enlarged insertion cell
  // and its neighbour cells, the layers of the concave flow.
  const double n = expected_particles(scene);
  const double memory = static_cast<double>(machine_memory());
  const double particle_bytes = n * bytes_per_particle;
  if (particle_bytes > memory)
    throw err(fmt::format(
        "cell.size {} at particles.phi = {:g} holds about {:.3g} particles, which need about {} of "
        "memory, more than this machine's {}: lower cell.size",
        cell_text(scene), scene.phi, n, byte_text(particle_bytes), byte_text(memory)));
  if (inserts) {
    const double scale = std::cbrt(scene.phi / scene.phi_insert);
    double bins = 1.0, cells = 1.0;
    for (int d = 0; d < 3; ++d) {
      bins *= std::max(1.0, std::floor(scene.cell_size[d] * scale / d_max));
      cells *= std::max(1.0, std::floor(scene.cell_size[d] * scale / (d_max + scene.skin)));
    }
    const double grid_bytes = 24.0 * bins + 12.0 * cells;
    if (particle_bytes + grid_bytes > memory || cells > 4e9)
      throw err(fmt::format(
          "particles.phi_insert = {:g} inserts the particles in a cell {:.3g} times cell.size ({:.3g} "
          "d wide), whose grids of {:.3g} bins and {:.3g} neighbour cells need about {} of memory, "
          "more than this machine's {}: raise particles.phi_insert",
          scene.phi_insert, scale, scale * scene.cell_size[0], bins, cells, byte_text(grid_bytes),
          byte_text(memory)));
  }
  if (concave) {
    const double layers = scene.cell_size[2] / scene.layer_thickness;
    const double layer_bytes = 8.0 * 9.0 * 8.0 * layers;  // the sums, their thread copies, a frame
    if (particle_bytes + layer_bytes > memory)
      throw err(fmt::format(
          "flow.layer_thickness = {:g} makes {:.3g} layers of the cell height {:g}, whose stress "
          "sums need about {} of memory, more than this machine's {}: raise flow.layer_thickness",
          scene.layer_thickness, layers, scene.cell_size[2], byte_text(layer_bytes), byte_text(memory)));
  }

  // The solid fraction the particle count reaches (the same draws as the insertion).
  if (inserts) {
    const InsertionCount count =
        count_insertion({scene.cell_size, scene.phi, scene.phi_insert, scene.diameter_range,
                         static_cast<std::uint64_t>(scene.seed)});
    if (!(std::abs(count.phi - scene.phi) <= 0.01 * scene.phi))
      throw err(fmt::format(
          "particles.phi = {:g} cannot be reached in cell.size {} with particles.diameter_range = "
          "[{:g}, {:g}]: the nearest particle count ({}) gives phi = {:.4g}, {:.2g}% off (allowed: "
          "within 1%); raise cell.size or lower the diameters",
          scene.phi, cell_text(scene), scene.diameter_range[0], d_max, count.particles, count.phi,
          100.0 * std::abs(count.phi - scene.phi) / scene.phi));
  }

  // Long runs are asked for, not stumbled into.
  const double particle_steps = total * (inserts ? n : std::max(n, 1.0));
  if (particle_steps > max_particle_steps && !allow_long)
    throw err(fmt::format(
        "the run takes {:.3g} timesteps of about {:.3g} particles ({:.3g} particle-steps, more than "
        "the {:.0e}, about 14 h on one core, allowed without --allow-long; dt = {:.3g} from "
        "run.dt_over_tc = {:g}): pass --allow-long to run it, or raise run.dt_over_tc or lower the "
        "strains",
        total, n, particle_steps, max_particle_steps, dt, scene.dt_over_tc));
}

void check_schedule(const Scene& scene, const Schedule& sched, double dt,
                    const std::filesystem::path& out_dir, std::int64_t frames_done) {
  const double strain_per_step = scene.shear_rate * dt;
  const std::int64_t steps = sample_steps(scene, dt);
  if (steps < min_sample_steps)
    throw SceneError(fmt::format(
        "{}: run.sample_every = {:g} is {} timestep(s) of this scene (dt = {:.4g}, shear rate {:g}); "
        "it must be at least {} timesteps: run.sample_every >= {:.3g}",
        scene.file, scene.sample_every, steps, dt, scene.shear_rate, min_sample_steps,
        static_cast<double>(min_sample_steps) * strain_per_step));
  const std::int64_t frames = sched.measure / sched.sample + 1;
  if (frames > max_frames)
    throw SceneError(fmt::format(
        "{}: run.strain_measure / run.sample_every = {:g} / {:g} gives {} frames, more than {}: "
        "run.sample_every >= {:.3g}",
        scene.file, scene.strain_measure, scene.sample_every, frames, max_frames,
        scene.strain_measure / static_cast<double>(max_frames)));
  // Particles from the solid fraction (mean d^3 of the diameters, uniform in the range); per
  // frame and particle 10 doubles (position, velocity, angular velocity, non-affine x), and the
  // layer stresses of the concave flow.
  const double particles = expected_particles(scene);
  const double layers = is_concave(scene) ? scene.cell_size[2] / scene.layer_thickness : 0.0;
  // A resumed run writes only the frames its trajectory does not hold yet.
  const std::int64_t frames_left = std::max<std::int64_t>(0, frames - frames_done);
  const double bytes = static_cast<double>(frames_left) * (particles * 10.0 + layers * 9.0) * 8.0;
  // The folder may not exist yet: its nearest existing parent holds the space.
  const std::uintmax_t available = available_bytes(out_dir);
  if (bytes > 0.95 * static_cast<double>(available))
    throw SceneError(fmt::format(
        "{}: the trajectory's {} {}frames of about {:.0f} particles need about {:.3g} GB, {} has "
        "{:.3g} GB free: free space, lower run.strain_measure or raise run.sample_every",
        scene.file, frames_left, frames_done > 0 ? "remaining " : "", particles, bytes / 1e9, out_dir.string(),
        static_cast<double>(available) / 1e9));
}

namespace {


// One run of a scene: the system, its schedule and files, and the monitors reported at the end
// (since the start or the resume of this process).
class SceneRun {
 public:
  SceneRun(const Scene& scene, const RunOptions& opt, bool staging)
      : scene_(scene), opt_(opt), files_(opt.out_dir, staging), concave_(is_concave(scene)),
        body_force_(concave_ ? body_force_of(scene) : BodyForce{}), target_(scene.cell_size), L_insert_(target_[0] * std::cbrt(scene.phi / scene.phi_insert)) {
    s_.contact = make_contact_params(scene.k_n, scene.kt_over_kn, scene.friction, scene.restitution, scene.damping);
    s_.dt = scene_timestep(scene);
    s_.cell.shear_rate = scene.shear_rate;
    s_.neighbours.skin = scene.skin;
    s_.threads = std::max(opt.threads, 1);  // auto: chosen once the first state exists
    sched_ = make_schedule(scene, s_.dt);
    check_schedule(scene, sched_, s_.dt, opt.out_dir,
                   opt.resume ? checkpoint_frames(files_.checkpoint) : 0);
    std::filesystem::create_directories(opt.out_dir);
  }

  // A write that fails (a full disk, the file-size limit) stops the run with the last complete
  // checkpoint and the trajectory up to its last flushed frame in place: the note says what the
  // rest of the run needs.
  void execute() {
    try {
      execute_phases();
    } catch (const UnstableRun& e) {
      // What the folder keeps: the frames written so far, or nothing of the window yet.
      throw UnstableRun(
          writer_ ? fmt::format("stopped, {} keeps its {} frames and is marked incomplete: {}",
                                files_.trajectory.string(), writer_->frames(), e.what())
                  : fmt::format("stopped before the measuring window (no trajectory written): {}", e.what()));
    } catch (const WriteError& e) {
      const std::int64_t frames_total = sched_.measure / sched_.sample + 1;
      const std::int64_t frames_written = writer_ ? writer_->frames() : 0;
      const double frame = writer_ ? static_cast<double>(writer_->frame_bytes())
                                   : 1.25 * 80.0 * static_cast<double>(s_.p.n);
      const double rest = static_cast<double>(std::max<std::int64_t>(0, frames_total - frames_written)) * frame +
                          2.0 * (200.0 * static_cast<double>(s_.p.n) + 64e3);
      if (!e.out_of_space()) throw e.with_note("fix the cause and continue the run with --resume");
      throw e.with_note(fmt::format("the rest of the run ({} of {} frames) needs about {} in {}; free it and "
                                    "continue with --resume",
                                    frames_total - frames_written, frames_total, byte_text(rest),
                                    opt_.out_dir.string()));
    }
  }

 private:
  void execute_phases() {
    if (opt_.resume) {
      resume();  // check_output_folder refused a folder without a checkpoint
    } else {
      start();
      if (opt_.threads == 0) choose_threads();
    }
    struct Phase {
      const char* name;
      std::int64_t begin, end;
    };
    const Phase phases[] = {{"compress", 0, sched_.compress},
                            {"homogeneous", sched_.compress, sched_.switch_step()},
                            {"prepare", sched_.switch_step(), sched_.measure_start()},
                            {"measure", sched_.measure_start(), sched_.total()}};
    for (const Phase& ph : phases) {
      if (ph.begin == sched_.measure_start() && s_.step == ph.begin && !writer_) open_window();
      if (s_.step < ph.end) run_phase(ph.name, ph.begin, ph.end);
    }
    finish();
  }

  // The gap-test kernel of a phase: measured among the candidates on the phase's first state
  // (auto; the candidates give the same trajectory, so a change between phases changes only
  // the speed) or the one asked for.
  void select_kernel(const char* phase) {
    const CpuInfo cpu = cpu_info();
    std::string how;
    if (opt_.kernel == "auto") {
      const std::vector<GapKernel> candidates = auto_candidates(cpu);
      const System::KernelChoice c = s_.choose_gap_kernel(candidates, 15);
      for (std::size_t k = 0; k < c.candidates.size(); ++k)
        if (std::isfinite(c.seconds[k]))
          how += fmt::format("{}{} {:.3g} ms", how.empty() ? "" : ", ", kernel_name(c.candidates[k]), 1e3 * c.seconds[k]);
      how = how.empty() ? "auto: not measured on this state, the previous choice kept" : "auto: " + how;
    } else {
      s_.gap_kernel = *parse_kernel(opt_.kernel);  // checked with the options
      how = "forced";
    }
    if (!opt_.quiet)
      fmt::print(stderr, "{}: kernel {} ({}; cpu {} family {} model {})\n", phase, kernel_name(s_.gap_kernel), how,
                 cpu.vendor, cpu.family, cpu.model);
  }

  // --threads auto: the count of 1, 2, 4, ... up to the cores available whose step, timed on
  // copies of the first state, is fastest by pick_threads' margin; printed and recorded with the
  // times. The first state of a fresh homogeneous run is the loose insertion, where a step costs
  // least, so the choice leans to fewer threads than the dense flow would pay for.
  void choose_threads() {
    const int cores = available_cores();
    std::vector<int> counts;
    for (int c = 1; c <= std::min(cores, 64); c *= 2) counts.push_back(c);
    const int n = static_cast<int>(std::max<std::size_t>(s_.p.n, 1));
    const int steps = std::clamp(200000 / n, 10, 100), rounds = 3;
    const std::vector<double> t = s_.time_threads(counts, steps, rounds);
    const std::size_t best = pick_threads(t);
    s_.threads = counts[best];
    std::string times;
    for (std::size_t c = 0; c < counts.size(); ++c)
      times += fmt::format("{}{:.3g} us on {}", c ? ", " : "", 1e6 * t[c], counts[c]);
    threads_choice_ =
        counts.size() == 1
            ? fmt::format("auto: 1 ({} core available to this process)", cores)
            : fmt::format("auto: {} (a step of N = {} timed {} x {} steps per count: {}; a larger count must be "
                          "{:g}x faster than the best smaller one; {} cores)",
                          s_.threads, s_.p.n, rounds, steps, times, auto_threads_gain, cores);
    fmt::print("threads {}\n", threads_choice_);
  }

  // The state of a killed run, from its checkpoint, and its trajectory reopened for appending.
  void resume() {
    CheckpointInfo info;
    try {
      info = read_checkpoint(files_.checkpoint, s_);
    } catch (const std::bad_alloc&) {
      throw SceneError(
          fmt::format("{}: cannot resume, the checkpoint is unreadable (its sizes are not those of a run)",
                      files_.checkpoint.string()));
    } catch (const std::runtime_error& e) {
      throw SceneError(fmt::format("{}: cannot resume, the checkpoint is unreadable (truncated or damaged): {}",
                                   files_.checkpoint.string(), e.what()));
    }
    energy_reference_ = info.energy_reference;
    if (info.scene_toml != scene_.resolved_toml)
      throw SceneError(scene_.file + ": the scene (after --set) differs from the one of the run in " +
                       opt_.out_dir.string() + "; resume needs the same scene and overrides");
    // The order of the force sums depends on the thread count: a resumed run keeps the run's.
    if (info.threads > 0 && opt_.threads == 0) {
      s_.threads = static_cast<int>(info.threads);
      threads_choice_ = fmt::format("auto: {} (the count of the run resumed from {})", s_.threads,
                                    files_.checkpoint.string());
    } else if (info.threads > 0 && info.threads != opt_.threads) {
      throw SceneError(fmt::format("--threads {}: the run in {} was made with --threads {}; resume needs the same "
                                   "count (or --threads auto) to continue it bit for bit",
                                   opt_.threads, opt_.out_dir.string(), info.threads));
    }
    if (concave_ && s_.step >= sched_.switch_step()) switch_to_concave(s_, scene_, false);
    if (info.frames > 0) {
      // The trajectory beside the checkpoint must be the one it continues, and read back whole,
      // before anything is written to it.
      if (!std::filesystem::exists(files_.trajectory))
        throw SceneError(
            fmt::format("{}: cannot resume: the checkpoint counts {} frames of a trajectory that is not "
                        "there; start the run again with --overwrite",
                        files_.trajectory.string(), info.frames));
      h5md::check_resumable(files_.trajectory, {info.scene_toml, s_.p.n, scene_.seed, info.threads,
                                                info.frames, info.last_frame_time});
      try {
        writer_ = std::make_unique<h5md::Writer>(files_.trajectory, info.frames);
      } catch (const std::runtime_error& e) {
        throw SceneError(fmt::format("{}: cannot resume, the trajectory is unreadable (truncated or damaged): {}",
                                     files_.trajectory.string(), e.what()));
      }
    }
    if (!opt_.quiet)
      fmt::print(stderr, "resuming {} at step {} ({} frames kept)\n", files_.trajectory.string(), s_.step, info.frames);
  }

  // A fresh run: random insertion, or the state of initial.from.
  void start() {
    std::filesystem::remove(files_.timing);  // a fresh run starts its cost from zero
    bool walls_from_file = false;
    if (concave_ && !scene_.initial_from.empty()) {
      walls_from_file = load_initial_state(s_, scene_);
    } else {
      insert_random(s_, {target_, scene_.phi, scene_.phi_insert, scene_.diameter_range,
                         static_cast<std::uint64_t>(scene_.seed)});
    }
    if (concave_ && sched_.switch_step() == 0) switch_to_concave(s_, scene_, !walls_from_file);
    s_.compute_forces();
    if (!opt_.quiet)
      fmt::print(stderr, "{}: N = {}, phi = {:.4f}, dt = {:.5g} (t_c/{:g}), {} steps ({} compress, {} homogeneous, "
                 "{} prepare, {} measure)\n", scene_.file, s_.p.n, solid_fraction(s_) * s_.cell.volume() /
                 (target_[0] * target_[1] * target_[2]), s_.dt, 1.0 / scene_.dt_over_tc, sched_.total(),
                 sched_.compress, sched_.homogeneous, sched_.prepare, sched_.measure);
  }

  // The run description of /parameters.
  h5md::RunInfo run_info() const {
    h5md::RunInfo info;
    info.scene_toml = scene_.resolved_toml;
    info.scene_file = scene_.file;
    info.version = GRANULAR_VERSION;
    info.flow = std::string(flow_name(scene_.flow));
    info.seed = scene_.seed;
    info.threads = s_.threads;
    info.threads_choice = threads_choice_;
    info.kernel = std::string(kernel_name(s_.gap_kernel));
    info.shear_rate = scene_.shear_rate;
    info.dt = s_.dt;
    info.phi = solid_fraction(s_);
    info.box = target_;
    if (concave_) {
      info.g = scene_.g;
      info.wall_velocity = scene_.wall_velocity();
      info.wall_thickness = scene_.wall_thickness;
      info.flow_height = scene_.flow_height();
      info.layer_thickness = scene_.layer_thickness;
      info.layers = static_cast<std::int64_t>(layer_count(scene_));
    }
    return info;
  }

  // The first frame opens the measuring window: the trajectory is created, the energy budget and
  // the non-affine displacements start from zero, and a staged run replaces the old one.
  void open_window() {
    std::vector<std::int64_t> ids(s_.p.n);
    std::iota(ids.begin(), ids.end(), 0);
    std::vector<double> diam, mass;
    std::vector<std::int64_t> species;
    s_.p.to_id_order(s_.p.radius, 1, diam);
    for (double& d : diam) d *= 2.0;
    s_.p.to_id_order(s_.p.mass, 1, mass);
    s_.p.to_id_order(s_.p.species, 1, species);
    writer_ = std::make_unique<h5md::Writer>(files_.trajectory, run_info(), ids, diam, mass, species);
    s_.budget = {};
    std::fill(s_.p.nonaffine_dx.begin(), s_.p.nonaffine_dx.end(), 0.0);
    const StateSummary sum = summarize(s_);
    energy_reference_ = budget_energy(s_, sum, body_force_);
    write_frame(sum);
    checkpoint(true);
    files_.commit();
    writer_->moved_to(files_.trajectory);
  }

  // A frame of the trajectory, flushed to disk.
  h5md::ObservableSample write_frame(const StateSummary& sum) {
    const h5md::ObservableSample o = append_frame(*writer_, s_, sum, scene_, frame_buffers_);
    writer_->flush();
    last_frame_time_ = s_.time;
    return o;
  }

  // After a sample point the stress sums restart with the next interval, and a checkpoint is
  // written when the last one is --checkpoint-every seconds old (or `now`): each costs two fsyncs, the
  // trajectory's first, so that the checkpoint never counts a frame the disk does not hold. A
  // resumed run repeats at most that much work and ends bit for bit as an uninterrupted one.
  void checkpoint(bool now = false) {
    s_.stress = {};
    const auto t = std::chrono::steady_clock::now();
    if (!now && std::chrono::duration<double>(t - last_checkpoint_).count() < opt_.checkpoint_seconds) return;
    if (writer_) writer_->sync();
    write_checkpoint(
        files_.checkpoint, s_,
        {scene_.resolved_toml, writer_ ? writer_->frames() : 0, energy_reference_, 0, last_frame_time_});
    last_checkpoint_ = t;
  }

  // One step of the protocol: the compression's rescaling, the step itself, and the switch to
  // walls and body force of the concave flow.
  void step() {
    if (s_.step < sched_.compress) {
      // Linear approach of the cell edge to its target, affine for the particles.
      auto edge = [&](std::int64_t k) {
        return L_insert_ + (target_[0] - L_insert_) * static_cast<double>(k) / static_cast<double>(sched_.compress);
      };
      s_.rescale(edge(s_.step + 1) / edge(s_.step));
      if (s_.step + 1 == sched_.compress) s_.cell.L = target_;  // no rounding residue in the final cell
    }
    // Stresses are needed from the interval that ends at the first frame on, the energy budget
    // from the first frame on.
    s_.accumulate_stress = s_.step >= sched_.measure_start() - sched_.sample;
    s_.track_energy = s_.step >= sched_.measure_start();
    s_.advance();
    if (s_.step == sched_.compress) remove_peculiar_momentum(s_);
    if (concave_ && s_.step == sched_.switch_step()) {
      switch_to_concave(s_, scene_, true);
      s_.neighbours.build(s_.p, s_.cell);  // pairs through the former z boundary are gone
      s_.compute_forces();
    }
  }

  // At a sample point: the stability monitors, and in the measuring window the energy budget
  // and a frame; then a checkpoint.
  void sample() {
    s_.settle_dissipation();  // the budget up to this step (the frame, the monitor, the checkpoint)
    const StateSummary sum = summarize(s_);
    try {
      check_stability(s_, sum, scene_);
    } catch (const UnstableRun& e) {
      if (s_.step > sched_.compress) throw;
      // In the compression the cause may be the rate of the compression as well as the timestep.
      throw UnstableRun(fmt::format(
          "{} or compress more slowly (raise run.strain_compress, now {:g}); the compression "
          "had reached phi = {:.4g} of the target particles.phi = {:g} at step {} of {}",
          e.what(), scene_.strain_compress, solid_fraction(s_), scene_.phi, s_.step, sched_.compress));
    }
    largest_overlap_ = std::max(largest_overlap_, s_.max_relative_overlap());
    if (s_.step == sched_.measure_start()) return;  // the first frame is written by the next phase
    if (s_.step > sched_.measure_start()) {
      budget_residual_ = budget_relative_residual(s_, sum, body_force_, energy_reference_);
      if (s_.step == sched_.total() || budget_settled(s_))
        check_energy_budget(budget_residual_,
                            scene_.shear_rate * s_.dt * static_cast<double>(s_.step - sched_.measure_start()), s_,
                            scene_);
      largest_budget_residual_ = std::max(largest_budget_residual_, std::abs(budget_residual_));
      regime_.add(write_frame(sum), s_, scene_.k_n);
    }
    checkpoint();
  }

  void run_phase(const char* name, std::int64_t begin, std::int64_t end) {
    select_kernel(name);
    Progress progress(name, end - begin, opt_.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t first = s_.step;
    while (s_.step < end) {
      step();
      progress.update(s_.step - begin);
      if (sched_.sample_point(s_.step)) sample();
    }
    progress.finish();
    print_timing(files_.timing, name, s_.step - first, s_.p.n,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), s_.threads,
                 s_.gap_kernel);
  }

  // The end-of-run lines, the two-block detection of the concave flow, and complete = 1.
  void finish() {
    fmt::print("stability max_overlap={:.4g} budget_residual={:.4g} max_budget_residual={:.4g} dt_over_tc={:g}\n",
               largest_overlap_, budget_residual_, largest_budget_residual_, scene_.dt_over_tc);
    print_regime(regime_, scene_);
    if (concave_) {
      const double centre = central_solid_fraction(s_, 0.5 * target_[2]);
      const bool split = centre < 0.05;
      writer_->set_attribute("split_into_blocks", split ? 1 : 0);
      writer_->mark_complete();
      if (split)
        throw FlowSplit(fmt::format("{}: the flow has split into two solid blocks (solid fraction {:.3g} within 1 d of "
                                    "the mid-plane at the end of the run, g = {:g}); the trajectory is kept but is not "
                                    "a flow to analyse", files_.trajectory.string(), centre, scene_.g));
      return;
    }
    writer_->mark_complete();
  }

  const Scene& scene_;
  const RunOptions& opt_;
  RunFiles files_;
  const bool concave_;
  const BodyForce body_force_;  // of the concave flow (g = 0: none), for the energy budget
  const std::array<double, 3> target_;
  const double L_insert_;
  System s_;
  Schedule sched_;
  std::unique_ptr<h5md::Writer> writer_;
  std::chrono::steady_clock::time_point last_checkpoint_{};
  std::string threads_choice_;  // --threads auto: what the count rests on
  double energy_reference_ = 0.0;  // budget energy at the first frame
  double last_frame_time_ = std::numeric_limits<double>::quiet_NaN();  // of the last frame written
  FrameBuffers frame_buffers_;
  double largest_overlap_ = 0.0, budget_residual_ = 0.0, largest_budget_residual_ = 0.0;
  RegimeSums regime_;
};

}  // namespace

void run_scene(const Scene& scene, const RunOptions& opt) {
  hdf5::quiet_error_stack();
  check_scene_feasible(scene, opt.allow_long);
  // One run per folder: held for the run's life, taken before anything there is read.
  const FolderLock lock(opt.out_dir);
  const ExistingRun existing = existing_run(opt.out_dir);
  check_output_folder(opt, existing);
  try {
    SceneRun run(scene, opt, opt.overwrite && existing.state != Existing::none);
    run.execute();
  } catch (const std::bad_alloc&) {
    throw SceneError(
        fmt::format("{}: out of memory (std::bad_alloc) for cell.size [{:g}, {:g}, {:g}] at particles.phi "
                    "= {:g} (about {:.3g} particles, particles.phi_insert = {:g}{}): lower cell.size or "
                    "raise particles.phi_insert",
                    scene.file, scene.cell_size[0], scene.cell_size[1], scene.cell_size[2], scene.phi,
                    expected_particles(scene), scene.phi_insert,
                    is_concave(scene) ? fmt::format(", flow.layer_thickness = {:g}", scene.layer_thickness)
                                      : std::string()));
  }
}

}  // namespace granular
