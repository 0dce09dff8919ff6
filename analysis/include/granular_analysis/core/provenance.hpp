#pragma once
// What every analysis output records of its run: the keys shared by diffusion.json,
// profiles.json and layer_control.json (trajectory, scene, version, seed, engine, flow and the
// run's parameters), from the trajectory's /parameters.
#include <nlohmann/json.hpp>

#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

nlohmann::json provenance(const Trajectory& trajectory);

}  // namespace granular_analysis
