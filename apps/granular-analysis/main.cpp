// granular-analysis: command line front end of the analysis library.
// Exit codes: 0 success, 2 bad input (file, option), 1 internal failure, 4 concave flow split
// into two solid blocks (profiles and diffusion; the JSON is written with split_into_blocks).
#include <fmt/format.h>
#include <hdf5.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/concave/profiles_output.hpp"
#include "granular_analysis/core/provenance.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/output.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "granular_analysis/homogeneous/diffusion.hpp"
#include "granular_analysis/homogeneous/layer_control.hpp"
#include "granular_analysis/tier/scaling.hpp"
#include "granular_analysis/tier/speed_error.hpp"
#include "granular_lammps/import.hpp"
#include "granular_trajectory/disk.hpp"
#include "granular_trajectory/folder_lock.hpp"
#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/output_set.hpp"

namespace fs = std::filesystem;
using namespace granular_analysis;

namespace {

constexpr int exit_split = 4;

int fail(const std::string& message, int code) {
  std::cerr << "granular-analysis: " << message << '\n';
  return code;
}

std::string split_message(const fs::path& trajectory_path, double centre_phi) {
  return fmt::format(
      "{}: the flow has split into two solid blocks (emptiest centre layer at solid fraction {:.3g}); not analysed "
      "as a flow",
      trajectory_path.string(), centre_phi);
}

void warn_not_stationary(const fs::path& trajectory_path, const std::string& worst) {
  std::cerr << "granular-analysis: " << trajectory_path.string()
            << ": warning: not stationary (" << worst << "); see stationarity in the JSON\n";
}

// The folder of a subcommand's outputs: its lock, held before anything there is read, and the
// set of files it writes, put in place together at the commit (analysis/README.md, "Output sets").
struct OutputFolder {
  OutputFolder(const fs::path& dir, const std::string& name, std::vector<std::string> members)
      : lock(dir), set(dir, name, std::move(members)) {}
  granular::FolderLock lock;
  granular::OutputSet set;
};

int run_diffusion(const fs::path& trajectory_path, const fs::path& out_dir,
                  const DiffusionOptions& options, const ConcaveDiffusionOptions& concave_options,
                  bool from_strain_given) {
  OutputFolder folder(out_dir, "diffusion", {"diffusion.json", "msd.dat", "msd_layers.dat"});
  const Trajectory trajectory(trajectory_path);
  if (trajectory.parameters().flow == "concave") {
    ConcaveDiffusionOptions with_frames = concave_options;
    with_frames.velocity_frames = options.velocity_frames;
    const ConcaveDiffusion result = analyse_concave_diffusion(trajectory, with_frames);
    create_output_directory(out_dir);
    if (!result.split_into_blocks)
      write_atomically(out_dir / "msd_layers.dat", [&](std::ostream& out) {
        write_layer_msd_table(out, result.msd, trajectory_path.string());
      });
    write_json(out_dir / "diffusion.json", result.summary);
    folder.set.commit();
    if (result.split_into_blocks)
      return fail(split_message(trajectory_path, result.centre_phi), exit_split);
    if (!result.stationary) warn_not_stationary(trajectory_path, result.stationarity_summary);
    if (result.fitted_layers == 0)
      std::cerr << "granular-analysis: " << trajectory_path.string() << ": warning: "
                << result.no_fit_reason << "\n";
    return 0;
  }
  if (from_strain_given)
    throw InputError(trajectory_path, "--from-strain applies to the concave flow only");
  const HomogeneousDiffusion result = analyse_homogeneous_diffusion(trajectory, options);
  create_output_directory(out_dir);
  write_atomically(out_dir / "msd.dat",
                   [&](std::ostream& out) { write_msd_table(out, result.msd, trajectory_path.string()); });
  write_json(out_dir / "diffusion.json", result.summary);
  folder.set.commit();
  return 0;
}

int run_profiles(const fs::path& trajectory_path, const fs::path& out_dir, double from_strain,
                 const ProfilesOptions& options, std::optional<std::size_t> snapshot_every) {
  OutputFolder folder(
      out_dir, "profiles",
      {"profiles.json", "profiles.dat", "profiles.h5", "profiles.vtp", "snapshots.pvd", "snapshots"});
  const Trajectory trajectory(trajectory_path);
  const LayerSamples samples = sample_layers(trajectory, from_strain);
  ProfilesResult result = analyse_profiles(trajectory, samples, options);
  const std::size_t every = snapshot_every.value_or(default_snapshot_every(samples.size()));
  // (The opening has read and checked every frame the snapshots use, and a refusal while they
  // are written leaves the earlier set in place.)
  create_output_directory(out_dir);
  if (every > 0) {
    const std::vector<SnapshotEntry> snapshots =
        write_particle_snapshots(trajectory, samples, result.profile, out_dir, every);
    result.summary["snapshots"] = {{"every", every},
                                   {"count", snapshots.size()},
                                   {"collection", "snapshots.pvd"}};
  } else {
    result.summary["snapshots"] = nullptr;
  }
  write_atomically(out_dir / "profiles.dat", [&](std::ostream& out) {
    write_profiles_table(out, result.columns, trajectory_path.string());
  });
  write_profiles_h5(out_dir / "profiles.h5", result.columns, result.summary);
  write_profiles_vtp(out_dir / "profiles.vtp", result.columns, samples.geometry);
  write_json(out_dir / "profiles.json", result.summary);
  folder.set.commit();
  if (result.split_into_blocks)
    return fail(split_message(trajectory_path, result.centre_phi), exit_split);
  if (!result.stationary) warn_not_stationary(trajectory_path, result.stationarity_summary);
  return 0;
}

// The options of every subcommand and the subcommands themselves; one subcommand is parsed.
struct Cli {
  fs::path trajectory_path;
  fs::path out_dir;
  DiffusionOptions diffusion_options;
  ConcaveDiffusionOptions concave_options;
  double from_strain = -std::numeric_limits<double>::infinity();
  ProfilesOptions profiles_options;
  double profiles_from_strain = -std::numeric_limits<double>::infinity();
  std::optional<std::size_t> snapshot_every;
  LayerControlOptions control_options;
  ScalingOptions scaling_options;
  SpeedErrorOptions speed_options;
  granular_lammps::ImportLammpsOptions import_options;
  CLI::App* diffusion = nullptr;
  CLI::App* profiles = nullptr;
  CLI::App* control = nullptr;
  CLI::App* scaling = nullptr;
  CLI::App* speed = nullptr;
  CLI::App* import = nullptr;
};

void add_diffusion(CLI::App& app, Cli& c) {
  c.diffusion = app.add_subcommand(
      "diffusion",
      "Homogeneous shear: MSD tensor, D, T, stresses -> DIR/diffusion.json, DIR/msd.dat; "
      "concave flow: per-layer D -> DIR/diffusion.json, DIR/msd_layers.dat");
  c.diffusion->add_option("trajectory", c.trajectory_path, "trajectory.h5")->required();
  c.diffusion->add_option("--out", c.out_dir, "output directory")->required();
  c.diffusion
      ->add_option("--fit-min", c.diffusion_options.tau_min,
                   "smallest rescaled lag tau = lag sqrt(T)/d in the fit")
      ->capture_default_str();
  c.diffusion->add_option("--fit-max", c.diffusion_options.tau_max, "largest rescaled lag in the fit")
      ->capture_default_str();
  c.diffusion
      ->add_option("--blocks", c.diffusion_options.max_blocks,
                   "number of blocks for the confidence intervals (at most; at least 4)")
      ->check(CLI::Range(4, 64))
      ->capture_default_str();
  c.diffusion
      ->add_option("--min-segments", c.concave_options.min_segments,
                   "concave flow: independent piece segments a lag needs to be fitted")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  c.diffusion->add_option("--from-strain", c.from_strain,
                        "concave flow: average over the frames with strain >= this");
  c.diffusion
      ->add_option("--velocity-frames", c.diffusion_options.velocity_frames,
                   "trajectory.h5 of a short run of the same flow with frames a few timesteps apart: the short "
                   "lags of the Green-Kubo diffusivities")
      ->check(CLI::ExistingFile);
}

void add_profiles(CLI::App& app, Cli& c) {
  c.profiles = app.add_subcommand(
      "profiles",
      "Concave flow: layer profiles (u, shear rate, T, phi, stress, I) -> DIR/profiles.json, "
      ".dat, .h5, .vtp, snapshots/ and snapshots.pvd");
  c.profiles->add_option("trajectory", c.trajectory_path, "trajectory.h5")->required();
  c.profiles->add_option("--out", c.out_dir, "output directory")->required();
  c.profiles->add_option("--from-strain", c.profiles_from_strain,
                       "average over the frames with strain >= this (default: all frames)");
  c.profiles
      ->add_option("--blocks", c.profiles_options.max_blocks,
                   "number of blocks for the confidence intervals (at most)")
      ->check(CLI::Range(4, 64))
      ->capture_default_str();
  c.profiles->add_option("--snapshot-every", c.snapshot_every,
                       "particle snapshot every K frames of the window (0: none; default: about "
                       "20 snapshots)");
}

void add_layer_control(CLI::App& app, Cli& c) {
  c.control = app.add_subcommand(
      "layer-control",
      "Homogeneous shear: the concave flow's layer-piece diffusivities against the whole-cell "
      "ones on the same lags -> DIR/layer_control.json, DIR/layer_control_msd.dat (per-lag MSD)");
  c.control->add_option("trajectory", c.trajectory_path, "trajectory.h5 of a homogeneous shear")
      ->required();
  c.control->add_option("--out", c.out_dir, "output directory")->required();
  c.control->add_option("--layer", c.control_options.layer_thickness, "layer thickness (d)")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  c.control
      ->add_option("--min-segments", c.control_options.min_segments,
                   "independent piece segments, pooled over the layers, a lag needs")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
}

void add_scaling(CLI::App& app, Cli& c) {
  c.scaling = app.add_subcommand(
      "scaling",
      "Figures 1-4 and the supplementary analysis: collect diffusion.json of homogeneous and "
      "concave runs into tables and DIR/scaling.json (the paper's claims quantified)");
  c.scaling->add_option("--homogeneous", c.scaling_options.homogeneous,
                      "homogeneous-shear run folders (diffusion.json)")->required();
  c.scaling->add_option("--concave", c.scaling_options.concave,
                      "concave-flow run folders (diffusion.json, profiles.json)");
  c.scaling->add_option("--homogeneous-L20", c.scaling_options.homogeneous_L20,
                      "homogeneous-shear runs in the paper's 20 d cube (the 20 d and like-for-like references)");
  c.scaling->add_option("--size-study", c.scaling_options.size_study,
                      "homogeneous-shear runs of several cube sizes at a few phi (the size study)");
  c.scaling->add_option("--g0", c.scaling_options.g0,
                      "concave-geometry runs at g = 0 (where the concave flow meets homogeneous shear)");
  c.scaling->add_option("--concave-L20", c.scaling_options.concave_L20,
                      "concave-flow runs in the paper's 20 x 20 x 20 d cell");
  c.scaling->add_option("--replicates", c.scaling_options.replicates,
                      "second seeds of runs given above (folder <twin>_s<seed>), compared with their twins");
  c.scaling->add_option("--paper-protocol", c.scaling_options.paper_protocol,
                      "concave runs prepared over the paper's 1e4 strain (the claim stationarity)");
  c.scaling->add_option("--answer", c.scaling_options.answer,
                      "claims.json of the package's answer (the archived resolved tier), to lead verdicts.md with");
  c.scaling->add_option("--answer-label", c.scaling_options.answer_label, "what the answer's column rests on");
  c.scaling->add_option("--tier-label", c.scaling_options.tier_label, "what this tier's column rests on");
  c.scaling->add_option("--design-pilots", c.scaling_options.design_pilots,
                      "pilot runs of the design study (profiles.json, timing.txt; figures/figD/README.md)");
  c.scaling->add_option("--design-flows", c.scaling_options.design_flows,
                      "the flows the design study chose (their layers join the claims of Figs. 3, 4 and S)");
  c.scaling->add_option("--design-flows-L20", c.scaling_options.design_flows_L20,
                      "the 20 d replications of design flows (folder names as their 10 d twins')");
  c.scaling->add_option("--design-budget", c.scaling_options.design_budget_core_hours,
                      "core-hours of this machine the design study may spend on its flows")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  c.scaling->add_option("--out", c.scaling_options.out_dir, "output directory")->required();
  c.scaling->add_option("--snapshot-homogeneous", c.scaling_options.snapshot_homogeneous,
                      "trajectory.h5 whose last frame is written as snapshot_homogeneous.dat");
  c.scaling->add_option("--snapshot-concave", c.scaling_options.snapshot_concave,
                      "trajectory.h5 whose last frame is written as snapshot_concave.dat");
  c.scaling->add_option("--layers", c.scaling_options.layers,
                      "concave layers in the scalings: analysis (used_for_scalings) or fitted")
      ->capture_default_str();
  c.scaling->add_option("--profiles-phi", c.scaling_options.profiles_phi,
                      "mean solid fraction of the concave runs drawn in Fig. 2")->capture_default_str();
  c.scaling->add_option("--restitution", c.scaling_options.kinetic_theory.restitution,
                      "e in the kinetic-theory diffusivity (default: contact.restitution of the "
                      "homogeneous runs' scenes)");
  c.scaling->add_option("--phi-c", c.scaling_options.kinetic_theory.phi_c,
                      "solid fraction where the diverging g0 is infinite")->capture_default_str();
  c.scaling->add_option("--tier", c.scaling_options.tier, "tier name written into claims.json")
      ->capture_default_str();
  c.scaling->add_flag("!--include-not-stationary", c.scaling_options.require_stationary,
                    "let runs that fail the stationarity rules into the scalings");
}

void add_speed_error(CLI::App& app, Cli& c) {
  c.speed = app.add_subcommand(
      "speed-error",
      "Speed against error: homogeneous runs with cheaper settings compared with a reference run "
      "(T, p, D_yy, D_xx) against their cost -> DIR/speed_vs_error.dat, DIR/speed_vs_error.json");
  c.speed->add_option("--reference", c.speed_options.reference,
                    "reference run folder (diffusion.json, timing.txt)")->required();
  c.speed->add_option("--case", c.speed_options.cases, "NAME=FOLDER of a compared run (repeatable)")->required();
  c.speed->add_option("--tolerance", c.speed_options.tolerance, "relative deviation called within")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  c.speed->add_option("--out", c.speed_options.out_dir, "output directory")->required();
}

void add_import_lammps(CLI::App& app, Cli& c) {
  c.import = app.add_subcommand("import-lammps", "Convert LAMMPS dumps into DIR/trajectory.h5");
  c.import->add_option("dumps", c.import_options.dumps,
                       "text dumps, in time order; or the folder of an exported deck that has run "
                       "(dump.meas.lammpstrj, stress.txt, in.lammps, layer_stress.txt there)")
      ->required();
  c.import->add_option("--stress", c.import_options.stress, "fix ave/time stress output (with dump files)");
  c.import->add_option("--deck", c.import_options.deck, "LAMMPS input deck (with dump files)");
  c.import->add_option("--layer-stress", c.import_options.layer_stress,
                     "concave flow: fix ave/time per-layer stress output (layer_stress.txt)");
  c.import->add_option("--out", c.import_options.out_dir, "output directory")->required();
}

// Runs the parsed subcommand; InputError and the exceptions below are mapped by main.
int run_parsed(Cli& c) {
  if (c.diffusion->parsed()) {
    if (!(c.diffusion_options.tau_min > 0.0 &&
          c.diffusion_options.tau_max > c.diffusion_options.tau_min))
      return fail(fmt::format("--fit-min {} and --fit-max {} must satisfy 0 < min < max",
                              c.diffusion_options.tau_min, c.diffusion_options.tau_max),
                  2);
    c.concave_options.tau_min = c.diffusion_options.tau_min;
    c.concave_options.tau_max = c.diffusion_options.tau_max;
    c.concave_options.max_blocks = c.diffusion_options.max_blocks;
    c.concave_options.profiles.max_blocks = c.diffusion_options.max_blocks;
    c.concave_options.from_strain = c.from_strain;
    return run_diffusion(c.trajectory_path, c.out_dir, c.diffusion_options, c.concave_options,
                         c.diffusion->count("--from-strain") > 0);
  }
  if (c.control->parsed()) {
    OutputFolder folder(c.out_dir, "layer-control", {"layer_control.json", "layer_control_msd.dat"});
    const Trajectory trajectory(c.trajectory_path);
    create_output_directory(c.out_dir);
    c.control_options.lag_table = c.out_dir / "layer_control_msd.dat";
    const nlohmann::json summary = analyse_layer_control(trajectory, c.control_options);
    write_json(c.out_dir / "layer_control.json", summary);
    folder.set.commit();
    return 0;
  }
  if (c.scaling->parsed()) {
    // Its files are the tables of the figures: the set is what it wrote last time (its manifest).
    OutputFolder folder(c.scaling_options.out_dir, "scaling", {});
    run_scaling(c.scaling_options);
    folder.set.commit();
    return 0;
  }
  if (c.speed->parsed()) {
    OutputFolder folder(c.speed_options.out_dir, "speed-error",
                        {"speed_vs_error.dat", "speed_vs_error.json"});
    try {
      run_speed_error(c.speed_options);
    } catch (const std::invalid_argument& e) {
      return fail(e.what(), 2);
    }
    folder.set.commit();
    return 0;
  }
  if (c.profiles->parsed())
    return run_profiles(c.trajectory_path, c.out_dir, c.profiles_from_strain, c.profiles_options,
                        c.snapshot_every);
  if (c.import->parsed()) {
    // One file, written under a temporary name and renamed; the folder held meanwhile.
    const granular::FolderLock lock(c.import_options.out_dir);
    // The importer reports malformed input as std::runtime_error naming the file.
    try {
      granular_lammps::import_lammps(c.import_options);
    } catch (const std::runtime_error& e) {
      return fail(e.what(), 2);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // As granular-sim: no HDF5 clean-up at exit (a file whose close failed on a full disk would
  // crash it), and writes past the file-size limit fail with EFBIG instead of killing the process.
  H5dont_atexit();
  granular::hdf5::quiet_error_stack();  // every failure is reported in the package's one line
  granular::ignore_file_size_signal();
  CLI::App app{"Analysis of granular shear trajectories (trajectory.h5, see trajectory/TRAJECTORY.md)"};
  app.set_version_flag("--version", std::string(GRANULAR_VERSION) + " (analysis commit " +
                                         granular_analysis::analysis_commit() + ")");
  app.require_subcommand(1);
  Cli c;
  add_diffusion(app, c);
  add_profiles(app, c);
  add_layer_control(app, c);
  add_scaling(app, c);
  add_speed_error(app, c);
  add_import_lammps(app, c);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see --help)", 2);
  }

  try {
    granular::require_open_files();
    return run_parsed(c);
  } catch (const InputError& e) {
    return fail(e.what(), 2);
  } catch (const granular::WriteError& e) {
    // A full disk or the file-size limit while the set was put in place.
    return fail(e.what(), 2);
  } catch (const std::bad_alloc&) {
    return fail(c.trajectory_path.empty() ? std::string("out of memory (std::bad_alloc)")
                                          : InputError(c.trajectory_path,
                                                       "reading it needs more memory than this "
                                                       "machine has (std::bad_alloc)")
                                                .what(),
                2);
  } catch (const std::invalid_argument& e) {
    // The fits and block statistics refuse values they cannot use (e.g. an MSD that is zero);
    // on a trajectory those values come from the file, so the file is named.
    if (c.diffusion->parsed() || c.profiles->parsed() || c.control->parsed())
      return fail(InputError(c.trajectory_path,
                             std::string("the values cannot be analysed (") + e.what() + ")")
                      .what(),
                  2);
    return fail(std::string("internal error: ") + e.what(), 1);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(), 1);
  }
  return 0;
}
