// granular-sim: runs a scene file and writes its trajectory (see sim/README.md).
#include <fmt/format.h>
#include <hdf5.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "granular_lammps/export.hpp"
#include "granular_sim/gap_kernels.hpp"
#include "granular_sim/run.hpp"
#include "granular_sim/scene.hpp"
#include "granular_trajectory/disk.hpp"
#include "granular_trajectory/folder_lock.hpp"
#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/input_error.hpp"
#include "granular_trajectory/output_set.hpp"

namespace {
// The values of --kernel: auto and every variant's name.
std::vector<std::string> kernel_choices() {
  std::vector<std::string> out{"auto"};
  for (granular::GapKernel k : granular::all_gap_kernels) out.emplace_back(granular::kernel_name(k));
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  // HDF5 does not close files at exit: a file whose close failed on a full disk would crash its
  // clean-up there. Every file is closed by its owner; a write past the file-size limit fails
  // with EFBIG instead of killing the process.
  H5dont_atexit();
  granular::hdf5::quiet_error_stack();  // every failure is reported in the package's one line
  granular::ignore_file_size_signal();
  CLI::App app{"granular-sim: DEM simulation of sheared granular flows (homogeneous shear, concave flow)"};
  // A bad option is one line, like a bad scene key (the usage is in --help).
  app.failure_message([](const CLI::App*, const CLI::Error& e) { return fmt::format("granular-sim: {}\n", e.what()); });
  app.require_subcommand(1);

  std::string scene_file;
  std::vector<std::string> overrides;
  granular::RunOptions opt;
  auto* run = app.add_subcommand("run", "run a scene and write OUT/trajectory.h5");
  run->add_option("scene", scene_file, "scene file (TOML), e.g. sim/scenes/homogeneous_shear.toml")->required();
  std::string out;
  run->add_option("--out", out, "output directory")->required();
  run->add_option("--set", overrides, "override a scene key: section.key=value (repeatable)");
  run->add_flag("--resume", opt.resume, "continue a killed run from OUT/checkpoint.h5");
  run->add_flag("--overwrite", opt.overwrite,
                "replace the run OUT holds (its files stay until the new run writes its first frame)");
  run->add_flag("--quiet", opt.quiet, "no progress output");
  run->add_flag("--allow-long", opt.allow_long,
                "run a scene of more than 1e12 particle-steps (about 14 h on one core), refused without it");
  run->add_option("--checkpoint-every", opt.checkpoint_seconds,
                  "wall-clock seconds between checkpoints, the most a resumed run repeats (0: at every frame)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  std::string threads = "1";
  run->add_option("--threads", threads,
                  "OpenMP threads of the step: 1 to 64, or auto (the count measured fastest on the run's first "
                  "state, printed with its reason); results are deterministic for a fixed count and agree to "
                  "rounding between counts")
      ->check(CLI::Validator(
          [](std::string& v) {
            int k = 0;
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), k);
            const bool count = ec == std::errc{} && end == v.data() + v.size() && k >= 1 && k <= 64;
            return v == "auto" || count ? std::string{} : v + " is neither auto nor a count from 1 to 64";
          },
          "auto or 1 to 64"))
      ->capture_default_str();
  run->add_option("--kernel", opt.kernel,
                  "gap test of the force loop: auto (the fastest on this CPU, measured at the start), generic, "
                  "fma128, avx2, avx2lut or avx512; all but generic give the same trajectory to the bit")
      ->check(CLI::IsMember(kernel_choices()))
      ->envname("GRANULAR_KERNEL")
      ->capture_default_str();

  auto* keys = app.add_subcommand("keys", "list the scene keys with their allowed ranges");

  auto* lammps = app.add_subcommand(
      "export-lammps", "write OUT/in.lammps and OUT/data.lammps, a LAMMPS deck that reproduces the scene");
  lammps->add_option("scene", scene_file, "scene file (TOML)")->required();
  lammps->add_option("--out", out, "output directory")->required();
  lammps->add_option("--set", overrides, "override a scene key: section.key=value (repeatable)");
  bool overwrite_deck = false;
  lammps->add_flag("--overwrite", overwrite_deck, "replace the deck OUT holds (in.lammps, data.lammps)");
  bool long_deck = false;
  lammps->add_flag("--allow-long", long_deck,
                   "export a scene of more than 1e12 particle-steps, refused without it (as run)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  if (*keys) {
    fmt::print("{}", granular::describe_scene_keys());
    return 0;
  }
  try {
    granular::require_open_files();
    const granular::Scene scene = granular::load_scene(scene_file, overrides);
    if (*lammps) {
      granular::check_scene_feasible(scene, long_deck);
      // One process per folder; an existing deck is replaced only when asked, as a whole.
      const granular::FolderLock lock(out);
      for (const char* name : {"in.lammps", "data.lammps"})
        if (!overwrite_deck && std::filesystem::exists(std::filesystem::path(out) / name))
          throw granular::SceneError(fmt::format(
              "{}: holds a LAMMPS deck ({}); choose another --out or pass --overwrite", out, name));
      const granular_lammps::LammpsDeck deck = granular_lammps::make_lammps_deck(scene);
      granular::OutputSet set(out, "export-lammps", {"in.lammps", "data.lammps"});
      granular_lammps::write_lammps_deck(deck, set.staging());
      set.commit();
      fmt::print("{}/in.lammps, {}/data.lammps: {} particles\n", out, out, deck.particles);
      return 0;
    }
    opt.out_dir = out;
    opt.threads = threads == "auto" ? 0 : std::stoi(threads);  // checked with the options
    if (opt.kernel != "auto") {
      const granular::CpuInfo cpu = granular::cpu_info();
      if (!granular::kernel_supported(*granular::parse_kernel(opt.kernel), cpu)) {
        std::string allowed = "auto";
        for (granular::GapKernel k : granular::all_gap_kernels)
          if (granular::kernel_supported(k, cpu)) allowed += fmt::format(", {}", granular::kernel_name(k));
        fmt::print(stderr, "granular-sim: --kernel {}: this CPU ({} family {} model {}) cannot run it; allowed here: {}\n",
                   opt.kernel, cpu.vendor, cpu.family, cpu.model, allowed);
        return 2;
      }
    }
    granular::run_scene(scene, opt);
  } catch (const granular::SceneError& e) {
    fmt::print(stderr, "granular-sim: {}\n", e.what());
    return 2;
  } catch (const granular::InputError& e) {
    // A folder in use by another process, a damaged file: one line, the folder untouched.
    fmt::print(stderr, "granular-sim: {}\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr,
               "granular-sim: {}: out of memory (std::bad_alloc): lower cell.size or raise "
               "particles.phi_insert\n",
               scene_file);
    return 2;
  } catch (const granular::FlowSplit& e) {
    fmt::print(stderr, "granular-sim: {}\n", e.what());
    return 4;
  } catch (const granular::WriteError& e) {
    // A full disk or the file-size limit: the folder keeps the last complete checkpoint and the
    // trajectory up to its last flushed frame (sim/README.md, "Exit status").
    fmt::print(stderr, "granular-sim: {}\n", e.what());
    return 5;
  } catch (const granular::UnstableRun& e) {
    // Frames written before the stop stay readable; the file is marked incomplete (or absent
    // when the measuring window had not started): the message says which.
    fmt::print(stderr, "granular-sim: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "granular-sim: {}\n", e.what());
    return 1;
  }
  return 0;
}
