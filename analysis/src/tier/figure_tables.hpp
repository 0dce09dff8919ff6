#pragma once
// The gnuplot tables of `granular-analysis scaling`, one file per figure that draws them
// (private to tier/): fig1_tables.cpp (the snapshots of Fig. 1), fig2_tables.cpp (the profiles
// of Fig. 2), fig3_fig4_tables.cpp (the points of Figs. 3 and 4, kinetic theory), figS_tables.cpp
// (the exponents of Fig. S), figE_tables.cpp (the layer-mean fluctuation of Fig. E, beyond the
// paper). Each figure's plot.gp reads them from figdata/scaling/.
#include <filesystem>
#include <string>
#include <vector>

#include "granular_analysis/claims/kinetic_theory.hpp"
#include "tier_cases.hpp"

namespace granular_analysis::tier_cases {

// Fig. 1: the last frame of a trajectory (snapshot_homogeneous.dat, snapshot_concave.dat).
void write_snapshot(const fs::path& trajectory_path, const fs::path& target);

// Fig. 2: profiles_fig2.dat and .gp.
void write_fig2_tables(const fs::path& out, const std::vector<const ConcaveCase*>& fig2, double profiles_phi);

// Figs. 3 and 4: homogeneous.dat (one row per run), concave.dat and concave_cases.gp (one block per
// case; name and suffix for the 20 d cells of the basis), kinetic_theory.dat and kt_ratio.dat.
void write_homogeneous_table(const fs::path& out, const std::vector<ScaledPoint>& hom, const std::vector<json>& docs);
void write_concave_tables(const fs::path& out, const std::vector<const ConcaveCase*>& plotted,
                          const std::string& name = "concave", const std::string& suffix = "");
void write_kinetic_theory_tables(const fs::path& out, const std::vector<ScaledPoint>& hom, const KineticTheory& kt);

// Fig. S: alpha_layers.dat and .gp.
void write_alpha_tables(const fs::path& out, const std::vector<ConcaveCase>& cases);

// Fig. E (beyond the paper): layer_fluctuation.dat and .gp.
void write_layer_fluctuation_tables(const fs::path& out, const std::vector<ConcaveCase>& cases);

}  // namespace granular_analysis::tier_cases
