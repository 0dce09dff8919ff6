#pragma once
// Private to tier/: the design study of the slope claims (figures/figD/README.md).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"

namespace granular_analysis {

// The pilots' leverage in the bulk layers, the tier's variance model of the slope and the flows the
// rule chooses (design.json's content); writes design_candidates.dat, design_x.dat,
// design_power.dat and design_chosen.cmake into out_dir and adds design.md's text to markdown.
nlohmann::json design_study(const std::vector<std::filesystem::path>& pilots, const ClaimInputs& in,
                            double budget_core_hours,
                            const std::filesystem::path& out_dir, std::string& markdown);

}  // namespace granular_analysis
