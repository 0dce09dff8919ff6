// granular-analysis: command line front end of the analysis library.
// Exit codes: 0 success, 2 bad input (file, option), 1 internal failure, 4 concave flow split
// into two solid blocks (profiles and diffusion; the JSON is written with split_into_blocks).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string>

#include "granular_analysis/concave_diffusion.hpp"
#include "granular_analysis/diffusion.hpp"
#include "granular_analysis/error.hpp"
#include "granular_analysis/layer_control.hpp"
#include "granular_analysis/output.hpp"
#include "granular_analysis/profiles.hpp"
#include "granular_analysis/profiles_output.hpp"
#include "granular_analysis/scaling.hpp"
#include "granular_analysis/speed_error.hpp"
#include "granular_analysis/trajectory.hpp"
#include "granular_lammps/import.hpp"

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

int run_diffusion(const fs::path& trajectory_path, const fs::path& out_dir,
                  const DiffusionOptions& options, const ConcaveDiffusionOptions& concave_options,
                  bool from_strain_given) {
  const Trajectory trajectory(trajectory_path);
  if (trajectory.parameters().flow == "concave") {
    const ConcaveDiffusion result = analyse_concave_diffusion(trajectory, concave_options);
    create_output_directory(out_dir);
    if (!result.split_into_blocks)
      write_atomically(out_dir / "msd_layers.dat", [&](std::ostream& out) {
        write_layer_msd_table(out, result.msd, trajectory_path.string());
      });
    write_atomically(out_dir / "diffusion.json",
                     [&](std::ostream& out) { out << result.summary.dump(2) << '\n'; });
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
  write_atomically(out_dir / "msd.dat", [&](std::ostream& out) {
    write_msd_table(out, result.msd, trajectory_path.string());
  });
  // Written last: its presence means the whole analysis succeeded.
  write_atomically(out_dir / "diffusion.json",
                   [&](std::ostream& out) { out << result.summary.dump(2) << '\n'; });
  return 0;
}

int run_profiles(const fs::path& trajectory_path, const fs::path& out_dir, double from_strain,
                 const ProfilesOptions& options, std::optional<std::size_t> snapshot_every) {
  const Trajectory trajectory(trajectory_path);
  const LayerSamples samples = sample_layers(trajectory, from_strain);
  ProfilesResult result = analyse_profiles(trajectory, samples, options);
  const std::size_t every = snapshot_every.value_or(default_snapshot_every(samples.size()));
  // The snapshots read what nothing before them does (angular velocities, ids): read here so
  // that a refused input leaves no output behind.
  if (every > 0) {
    trajectory.particle_integers("id");
    for (std::size_t k = 0; k < samples.size(); k += every)
      trajectory.frame_vectors("angular_velocity", samples.first_frame + k);
  }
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
  // Written last: its presence means every other output is complete.
  write_atomically(out_dir / "profiles.json",
                   [&](std::ostream& out) { out << result.summary.dump(2) << '\n'; });
  if (result.split_into_blocks)
    return fail(split_message(trajectory_path, result.centre_phi), exit_split);
  if (!result.stationary) warn_not_stationary(trajectory_path, result.stationarity_summary);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Analysis of granular shear trajectories (trajectory.h5, see trajectory/TRAJECTORY.md)"};
  app.set_version_flag("--version", std::string(GRANULAR_VERSION));
  app.require_subcommand(1);

  fs::path trajectory_path;
  fs::path out_dir;
  DiffusionOptions diffusion_options;
  ConcaveDiffusionOptions concave_options;
  double from_strain = -std::numeric_limits<double>::infinity();
  CLI::App* diffusion = app.add_subcommand(
      "diffusion",
      "Homogeneous shear: MSD tensor, D, T, stresses -> DIR/diffusion.json, DIR/msd.dat; "
      "concave flow: per-layer D -> DIR/diffusion.json, DIR/msd_layers.dat");
  diffusion->add_option("trajectory", trajectory_path, "trajectory.h5")->required();
  diffusion->add_option("--out", out_dir, "output directory")->required();
  diffusion
      ->add_option("--fit-min", diffusion_options.tau_min,
                   "smallest rescaled lag tau = lag sqrt(T)/d in the fit")
      ->capture_default_str();
  diffusion->add_option("--fit-max", diffusion_options.tau_max, "largest rescaled lag in the fit")
      ->capture_default_str();
  diffusion
      ->add_option("--blocks", diffusion_options.max_blocks,
                   "number of blocks for the confidence intervals (at most; at least 4)")
      ->check(CLI::Range(4, 64))
      ->capture_default_str();
  diffusion
      ->add_option("--min-segments", concave_options.min_segments,
                   "concave flow: independent piece segments a lag needs to be fitted")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  diffusion->add_option("--from-strain", from_strain,
                        "concave flow: average over the frames with strain >= this");

  ProfilesOptions profiles_options;
  double profiles_from_strain = -std::numeric_limits<double>::infinity();
  std::optional<std::size_t> snapshot_every;
  CLI::App* profiles = app.add_subcommand(
      "profiles",
      "Concave flow: layer profiles (u, shear rate, T, phi, stress, I) -> DIR/profiles.json, "
      ".dat, .h5, .vtp, snapshots/ and snapshots.pvd");
  profiles->add_option("trajectory", trajectory_path, "trajectory.h5")->required();
  profiles->add_option("--out", out_dir, "output directory")->required();
  profiles->add_option("--from-strain", profiles_from_strain,
                       "average over the frames with strain >= this (default: all frames)");
  profiles
      ->add_option("--blocks", profiles_options.max_blocks,
                   "number of blocks for the confidence intervals (at most)")
      ->check(CLI::Range(4, 64))
      ->capture_default_str();
  profiles->add_option("--snapshot-every", snapshot_every,
                       "particle snapshot every K frames of the window (0: none; default: about "
                       "20 snapshots)");

  LayerControlOptions control_options;
  CLI::App* control = app.add_subcommand(
      "layer-control",
      "Homogeneous shear: the concave flow's layer-piece diffusivities against the whole-cell "
      "ones on the same lags -> DIR/layer_control.json");
  control->add_option("trajectory", trajectory_path, "trajectory.h5 of a homogeneous shear")
      ->required();
  control->add_option("--out", out_dir, "output directory")->required();
  control->add_option("--layer", control_options.layer_thickness, "layer thickness (d)")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  control
      ->add_option("--min-segments", control_options.min_segments,
                   "independent piece segments, pooled over the layers, a lag needs")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();

  ScalingOptions scaling_options;
  CLI::App* scaling = app.add_subcommand(
      "scaling",
      "Figures 1-4 and the supplementary analysis: collect diffusion.json of homogeneous and "
      "concave runs into tables and DIR/scaling.json (the paper's claims quantified)");
  scaling->add_option("--homogeneous", scaling_options.homogeneous,
                      "homogeneous-shear run folders (diffusion.json)")->required();
  scaling->add_option("--concave", scaling_options.concave,
                      "concave-flow run folders (diffusion.json, profiles.json)");
  scaling->add_option("--out", scaling_options.out_dir, "output directory")->required();
  scaling->add_option("--snapshot-homogeneous", scaling_options.snapshot_homogeneous,
                      "trajectory.h5 whose last frame is written as snapshot_homogeneous.dat");
  scaling->add_option("--snapshot-concave", scaling_options.snapshot_concave,
                      "trajectory.h5 whose last frame is written as snapshot_concave.dat");
  scaling->add_option("--layers", scaling_options.layers,
                      "concave layers in the scalings: analysis (used_for_scalings) or fitted")
      ->capture_default_str();
  scaling->add_option("--profiles-phi", scaling_options.profiles_phi,
                      "mean solid fraction of the concave runs drawn in Fig. 2")->capture_default_str();
  scaling->add_option("--restitution", scaling_options.kinetic_theory.restitution,
                      "e in the kinetic-theory diffusivity")->capture_default_str();
  scaling->add_option("--phi-c", scaling_options.kinetic_theory.phi_c,
                      "solid fraction where the diverging g0 is infinite")->capture_default_str();
  scaling->add_option("--tier", scaling_options.tier, "tier name written into claims.json")
      ->capture_default_str();
  scaling->add_flag("!--include-not-stationary", scaling_options.require_stationary,
                    "let runs that fail the stationarity rules into the scalings");

  SpeedErrorOptions speed_options;
  CLI::App* speed = app.add_subcommand(
      "speed-error",
      "Speed against error: homogeneous runs with cheaper settings compared with a reference run "
      "(T, p, D_yy, D_xx) against their cost -> DIR/speed_vs_error.dat, DIR/speed_vs_error.json");
  speed->add_option("--reference", speed_options.reference,
                    "reference run folder (diffusion.json, timing.txt)")->required();
  speed->add_option("--case", speed_options.cases, "NAME=FOLDER of a compared run (repeatable)")->required();
  speed->add_option("--tolerance", speed_options.tolerance, "relative deviation called within")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  speed->add_option("--out", speed_options.out_dir, "output directory")->required();

  ImportLammpsOptions import_options;
  CLI::App* import =
      app.add_subcommand("import-lammps", "Convert LAMMPS dumps into DIR/trajectory.h5");
  import->add_option("dumps", import_options.dumps, "text dumps, in time order")->required();
  import->add_option("--stress", import_options.stress, "fix ave/time stress output")->required();
  import->add_option("--deck", import_options.deck, "LAMMPS input deck")->required();
  import->add_option("--layer-stress", import_options.layer_stress,
                     "concave flow: fix ave/time per-layer stress output (layer_stress.txt)");
  import->add_option("--out", import_options.out_dir, "output directory")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see --help)", 2);
  }

  try {
    if (diffusion->parsed()) {
      if (!(diffusion_options.tau_min > 0.0 &&
            diffusion_options.tau_max > diffusion_options.tau_min))
        return fail(fmt::format("--fit-min {} and --fit-max {} must satisfy 0 < min < max",
                                diffusion_options.tau_min, diffusion_options.tau_max),
                    2);
      concave_options.tau_min = diffusion_options.tau_min;
      concave_options.tau_max = diffusion_options.tau_max;
      concave_options.max_blocks = diffusion_options.max_blocks;
      concave_options.profiles.max_blocks = diffusion_options.max_blocks;
      concave_options.from_strain = from_strain;
      return run_diffusion(trajectory_path, out_dir, diffusion_options, concave_options,
                           diffusion->count("--from-strain") > 0);
    }
    if (control->parsed()) {
      const Trajectory trajectory(trajectory_path);
      const nlohmann::json summary = analyse_layer_control(trajectory, control_options);
      create_output_directory(out_dir);
      write_atomically(out_dir / "layer_control.json",
                       [&](std::ostream& out) { out << summary.dump(2) << '\n'; });
      return 0;
    }
    if (scaling->parsed()) {
      run_scaling(scaling_options);
      return 0;
    }
    if (speed->parsed()) {
      try {
        run_speed_error(speed_options);
      } catch (const std::invalid_argument& e) {
        return fail(e.what(), 2);
      }
      return 0;
    }
    if (profiles->parsed())
      return run_profiles(trajectory_path, out_dir, profiles_from_strain, profiles_options,
                          snapshot_every);
    if (import->parsed()) {
      // The importer reports malformed input as std::runtime_error naming the file.
      try {
        import_lammps(import_options);
      } catch (const std::runtime_error& e) {
        return fail(e.what(), 2);
      }
    }
  } catch (const InputError& e) {
    return fail(e.what(), 2);
  } catch (const std::invalid_argument& e) {
    // The fits and block statistics refuse values they cannot use (e.g. an MSD that is zero);
    // on a trajectory those values come from the file, so the file is named.
    if (diffusion->parsed() || profiles->parsed() || control->parsed())
      return fail(InputError(trajectory_path,
                             std::string("the values cannot be analysed (") + e.what() + ")")
                      .what(),
                  2);
    return fail(std::string("internal error: ") + e.what(), 1);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(), 1);
  }
  return 0;
}
