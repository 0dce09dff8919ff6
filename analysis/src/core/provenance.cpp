#include "granular_analysis/core/provenance.hpp"

namespace granular_analysis {

nlohmann::json provenance(const Trajectory& trajectory) {
  const RunInfo& run = trajectory.parameters();
  nlohmann::json s;
  s["trajectory"] = trajectory.path().string();
  s["scene"] = run.scene_toml;
  s["version"] = run.version;
  s["analysis_version"] = GRANULAR_VERSION;
  s["analysis_commit"] = analysis_commit();
  s["seed"] = run.seed;
  s["engine"] = run.engine;
  s["flow"] = run.flow;
  s["phi"] = run.phi;
  s["N"] = trajectory.particles();
  s["shear_rate"] = run.shear_rate;
  if (run.flow == "concave") {
    s["g"] = run.g;
    s["wall_velocity"] = run.wall_velocity;
    s["wall_thickness"] = run.wall_thickness;
    s["flow_height"] = run.flow_height;
    s["layer_thickness"] = run.layer_thickness;
  }
  return s;
}

}  // namespace granular_analysis
