// granular-analysis: command line front end of the analysis library.
// Exit codes: 0 success, 2 bad input (file, option), 1 internal failure.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <system_error>

#include "granular_analysis/diffusion.hpp"
#include "granular_analysis/error.hpp"
#include "granular_analysis/trajectory.hpp"
#ifdef GRANULAR_HAVE_IMPORT_LAMMPS
#include "granular_analysis/import_lammps.hpp"
#endif

namespace fs = std::filesystem;
using namespace granular_analysis;

namespace {

// Readers treat an existing output as finished, so it appears only once fully written.
void write_atomically(const fs::path& target, const std::function<void(std::ostream&)>& write) {
  const fs::path partial = target.string() + ".tmp";
  {
    std::ofstream out(partial);
    if (!out) throw InputError(partial, "cannot be created");
    write(out);
    out.close();
    if (!out) {
      fs::remove(partial);
      throw InputError(partial, "write failed");
    }
  }
  std::error_code error;
  fs::rename(partial, target, error);
  if (error)
    throw InputError(target, "cannot rename from " + partial.string() + ": " + error.message());
}

void create_output_directory(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir))
    throw InputError(dir, "cannot create output directory" + (error ? ": " + error.message() : ""));
}

void run_diffusion(const fs::path& trajectory_path, const fs::path& out_dir,
                   const DiffusionOptions& options) {
  const Trajectory trajectory(trajectory_path);
  const HomogeneousDiffusion result = analyse_homogeneous_diffusion(trajectory, options);
  create_output_directory(out_dir);
  write_atomically(out_dir / "msd.dat", [&](std::ostream& out) {
    write_msd_table(out, result.msd, trajectory_path.string());
  });
  // Written last: its presence means the whole analysis succeeded.
  write_atomically(out_dir / "diffusion.json",
                   [&](std::ostream& out) { out << result.summary.dump(2) << '\n'; });
}

int fail(const std::string& message, int code) {
  std::cerr << "granular-analysis: " << message << '\n';
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Analysis of granular shear trajectories (trajectory.h5, see sim/TRAJECTORY.md)"};
  app.set_version_flag("--version", std::string(GRANULAR_VERSION));
  app.require_subcommand(1);

  fs::path trajectory_path;
  fs::path out_dir;
  DiffusionOptions diffusion_options;
  CLI::App* diffusion = app.add_subcommand("diffusion",
                                           "Homogeneous shear: MSD tensor, D, T, stresses -> "
                                           "DIR/diffusion.json, DIR/msd.dat");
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

#ifdef GRANULAR_HAVE_IMPORT_LAMMPS
  ImportLammpsOptions import_options;
  CLI::App* import =
      app.add_subcommand("import-lammps", "Convert LAMMPS dumps into DIR/trajectory.h5");
  import->add_option("dumps", import_options.dumps, "text dumps, in time order")->required();
  import->add_option("--stress", import_options.stress, "fix ave/time stress output")->required();
  import->add_option("--deck", import_options.deck, "LAMMPS input deck")->required();
  import->add_option("--out", import_options.out_dir, "output directory")->required();
#endif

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
      run_diffusion(trajectory_path, out_dir, diffusion_options);
    }
#ifdef GRANULAR_HAVE_IMPORT_LAMMPS
    if (import->parsed()) {
      // The importer reports malformed input as std::runtime_error naming the file.
      try {
        import_lammps(import_options);
      } catch (const std::runtime_error& e) {
        return fail(e.what(), 2);
      }
    }
#endif
  } catch (const InputError& e) {
    return fail(e.what(), 2);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(), 1);
  }
  return 0;
}
