#include "run_folder.hpp"

#include <fmt/format.h>

#include <optional>
#include <stdexcept>

#include "granular_trajectory/h5md.hpp"

namespace granular {

ExistingRun existing_run(const std::filesystem::path& dir) {
  ExistingRun r;
  const auto traj = dir / "trajectory.h5";
  if (std::filesystem::exists(traj)) {
    r.state = Existing::unfinished;
    std::optional<h5md::Reader> f;
    try {
      f.emplace(traj);
    } catch (const std::runtime_error&) {
      r.what = "trajectory.h5 unreadable";
      return r;
    }
    try {
      const std::int64_t seed = f->parameter_int("seed");
      if (f->parameter_int("complete") == 1) {
        r.state = Existing::finished;
        r.what = fmt::format("trajectory.h5 complete, seed {}", seed);
      } else {
        r.what = fmt::format("trajectory.h5 incomplete, seed {}", seed);
      }
    } catch (const std::runtime_error&) {
      r.what = "trajectory.h5 without a readable run description";
    }
    return r;
  }
  if (std::filesystem::exists(dir / "checkpoint.h5")) {
    r.state = Existing::unfinished;
    r.what = "checkpoint.h5 of a run killed before its first frame";
  }
  return r;
}

void check_output_folder(const RunOptions& opt, const ExistingRun& existing) {
  const std::string dir = opt.out_dir.string();
  if (opt.resume && opt.overwrite)
    throw SceneError("--resume and --overwrite exclude each other: continue the run in " + dir +
                     " or replace it, not both");
  // --resume continues a run; it never starts one in its place.
  if (opt.resume && !std::filesystem::exists(opt.out_dir / "checkpoint.h5"))
    throw SceneError(
        existing.state == Existing::none
            ? fmt::format("--resume: {} holds no run to continue (no checkpoint.h5); start the run without "
                          "--resume",
                          dir)
            : fmt::format("--resume: {} holds {} but no checkpoint.h5 to continue it from; replace the run "
                          "with --overwrite",
                          dir, existing.what));
  if (existing.state == Existing::finished && !opt.overwrite)
    throw SceneError(fmt::format("{} holds a finished run ({}); choose another --out or pass --overwrite",
                                 dir, existing.what));
  if (existing.state == Existing::unfinished && !opt.resume && !opt.overwrite)
    throw SceneError(fmt::format("{} holds an unfinished run ({}); continue it with --resume or replace "
                                 "it with --overwrite",
                                 dir, existing.what));
}

}  // namespace granular
