#pragma once
// Collects the diffusivities of a series of runs into the tables of the paper's Figs. 1-4 and
// the supplementary MSD analysis, and decides its claims (claims.hpp; Artoni, Larcher, Jenkins,
// Richard, "Self-Diffusion in Inhomogeneous Granular Shearing Flows").
// Inputs are the run folders written by `granular-analysis diffusion` (and `profiles`).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/claims/kinetic_theory.hpp"

namespace granular_analysis {

struct ScalingOptions {
  // Folders holding a homogeneous-shear diffusion.json each.
  std::vector<std::filesystem::path> homogeneous;
  // Folders holding a concave-flow diffusion.json each (profiles.json is read when present, for
  // its stationarity verdict). A run split into two solid blocks is listed and left out of the
  // scalings.
  std::vector<std::filesystem::path> concave;
  // What the verdicts of Figs. 3 and 4 rest on (basis.hpp, scaling_claims.hpp): homogeneous runs
  // in the paper's 20 d cube (diffusion.json, layer_control.json, layer_control_msd.dat), the
  // runs of the size study (homogeneous cubes of several sizes at a few phi), the concave geometry
  // at g = 0 and the concave runs in the paper's 20 x 20 x 20 d cell. All optional.
  std::vector<std::filesystem::path> homogeneous_L20;
  std::vector<std::filesystem::path> size_study;
  std::vector<std::filesystem::path> g0;
  std::vector<std::filesystem::path> concave_L20;
  // A second seed of runs the inputs hold (folder name <twin>_s<seed>): compared with their twins
  // (basis.replicates), never part of the headline statistics; and the runs prepared as the paper
  // prepared its states (1e4 strain), whose stationarity the claim `stationarity` tests.
  std::vector<std::filesystem::path> replicates;
  std::vector<std::filesystem::path> paper_protocol;
  // The design study's pilots (profiles.json and timing.txt each; figures/figD/README.md) and
  // its budget in core-hours on this machine: design.json, design.md, the design tables.
  std::vector<std::filesystem::path> design_pilots;
  // The flows the design study chose (10 x 10 x (H + 4) d) and their 20 d replications: their
  // layers join the claims of Figs. 3, 4 and S (flows "design"), not the profile claims of Fig. 2.
  std::vector<std::filesystem::path> design_flows;
  std::vector<std::filesystem::path> design_flows_L20;
  double design_budget_core_hours = 4.0;
  // The package's answer (the archived resolved tier's claims.json) to lead verdicts.md with, and
  // the labels of both columns (cells and strains).
  std::filesystem::path answer;
  std::string answer_label, tier_label;
  std::filesystem::path out_dir;
  // Optional trajectory.h5 files whose last frame becomes the particle table of Fig. 1.
  std::filesystem::path snapshot_homogeneous;
  std::filesystem::path snapshot_concave;
  // Which concave layers enter the scalings: "analysis" takes the used_for_scalings flag of
  // diffusion.json (its rule includes ci95(D_yy)/D_yy < 0.3); "fitted" takes every fitted
  // flowing layer not adjacent to a wall, whatever its interval, for windows too short for that
  // precision (the small tier).
  std::string layers = "analysis";
  // Mean solid fraction whose concave runs make the profiles of Fig. 2.
  double profiles_phi = 0.55;
  // restitution NaN (the default): contact.restitution of the homogeneous runs' scenes, which
  // must agree; a number given here (--restitution) is used as it is.
  KineticTheory kinetic_theory{.restitution = std::numeric_limits<double>::quiet_NaN()};
  // Runs that fail the stationarity rules of their profiles stay out of the scalings.
  bool require_stationary = true;
  // Recorded in claims.json (small, resolved, paper).
  std::string tier = "unnamed";
};

// Writes into out_dir: homogeneous.dat, concave.dat + concave_cases.gp, kinetic_theory.dat,
// kt_ratio.dat, profiles_fig2.dat + .gp, alpha_layers.dat + .gp, snapshot_*.dat (when asked),
// claims.json (one verdict per claim) and claims.md (its table) and, last, scaling.json, which is
// also returned. Column layouts are in each table's header and in figures/README.md. Throws
// InputError for a missing or malformed input.
nlohmann::json run_scaling(const ScalingOptions& options);

// Linear interpolation of y(x) (x sorted ascending); NaN outside [x.front(), x.back()].
double interpolate_linear(const std::vector<double>& x, const std::vector<double>& y, double at);

}  // namespace granular_analysis
