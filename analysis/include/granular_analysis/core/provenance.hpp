#pragma once
// What every analysis output records of its run: the keys shared by diffusion.json,
// profiles.json and layer_control.json (trajectory, scene, version, seed, engine, flow and the
// run's parameters), from the trajectory's /parameters, and the analysis that wrote it
// (analysis_version, analysis_commit).
#include <nlohmann/json.hpp>

#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

nlohmann::json provenance(const Trajectory& trajectory);

// The commit of the last change to the analysis sources this program was built from
// (analysis/analysis_commit.cmake): " (with uncommitted changes)" appended when they differ from
// it, "unknown (not a git checkout)" outside git.
const char* analysis_commit();

}  // namespace granular_analysis
