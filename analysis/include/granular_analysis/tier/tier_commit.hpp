#pragma once
// The commit of the last change to any source of the analysis, the tier's included
// (analysis/analysis_commit.cmake); the documents of one run record analysis_commit()
// (core/provenance.hpp), which the tier's code leaves alone.
namespace granular_analysis {

const char* tier_analysis_commit();

}  // namespace granular_analysis
