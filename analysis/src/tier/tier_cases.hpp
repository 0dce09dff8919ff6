#pragma once
// What the tier's tables and the scaling share (private to tier/): values of an analysis's JSON
// by dotted path, a concave case of the tier and its layers as points of the scalings.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/core/common.hpp"

namespace granular_analysis::tier_cases {

using nlohmann::json;
namespace fs = std::filesystem;

// The number at `node`, NaN when it is not one.
double number_or_nan(const json& node);
// doc at a dotted path, NaN when absent or null.
double at_path(const json& doc, const std::string& path);
// Whether a layer's streamwise correlation length along the flow reached half the cell's side
// (diffusion.json eddies.reaches_half_cell.xx_along_x; false without the measurement).
bool xi_reaches_half_cell(const json& layer);
// {value, ci95} of the estimate at `path`.
ClaimEstimate estimate_at(const json& doc, const std::string& path);

// Streamwise diffusivity of the concave flow: the displacement corrected with the instantaneous
// mean-flow profile, the correction under which the paper fits D_xx.
inline constexpr const char* concave_xx = "xx_instantaneous";

// What a concave layer's point needs from its run: g, the mid-plane and d grad(T)/T of the
// window-mean temperature per layer.
struct RunContext {
  double g = nan, z0 = nan, flow_height = nan;
  std::string chain;
  std::map<int, double> dgradT_window;
};

// A concave layer of diffusion.json as a point of the scalings (D_xx with concave_xx).
ScaledPoint concave_point(const json& layer, const std::string& run, double student_t,
                          const RunContext& context = {});

struct ConcaveCase {
  fs::path dir;
  std::string key;
  // The homogeneous initial state's mean solid fraction (particles.phi of the scene); the
  // measured `phi` of /parameters counts the wall particles too.
  double phi_mean = nan;
  double g = nan;
  bool split = false;
  bool stationary = true;
  json diffusion;
  json profiles;  // profiles.json when present
  std::vector<json> used_layers;
  RunContext context;
  json prepared_longer = nullptr;  // run_case.json of a run whose windows were extended
  double cell_x = nan, cell_z = nan;
  // Whether a layer of diffusion.json is one of the case's layers of the scalings.
  bool uses(const json& layer) const {
    return std::ranges::any_of(used_layers, [&](const json& u) { return u["layer"] == layer["layer"]; });
  }
};

// " value ci95" of a table row.
inline void write_estimate(std::ostream& out, const ClaimEstimate& e) {
  out << fmt::format(" {:.6g} {:.6g}", e.value, e.ci95);
}

}  // namespace granular_analysis::tier_cases
