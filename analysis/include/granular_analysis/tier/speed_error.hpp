#pragma once
// Speed against error: a series of homogeneous-shear runs that differ from a reference run in
// one numerical or protocol setting (timestep, stiffness relative to the shear time, cell size,
// strains, sampling), each compared with the reference on the quantities of the paper's Figs. 3
// and 4 (T, pressure, D_yy, D_xx in shear-rate units), against the cost of the run.
//
// Inputs are run folders holding diffusion.json (granular-analysis diffusion) and timing.txt
// (granular-sim run). Outputs: DIR/speed_vs_error.dat (one row per run, for gnuplot) and
// DIR/speed_vs_error.json (the same, plus the cheapest run within the tolerance).
#include <filesystem>
#include <string>
#include <vector>

namespace granular_analysis {

struct SpeedErrorOptions {
  std::filesystem::path reference;               // folder of the reference run
  std::vector<std::string> cases;                // NAME=FOLDER
  std::filesystem::path out_dir;
  double tolerance = 0.05;                       // relative deviation called "within"
};

void run_speed_error(const SpeedErrorOptions& options);

}  // namespace granular_analysis
