#include "figure_tables.hpp"

#include <algorithm>

#include "granular_analysis/core/output.hpp"

namespace granular_analysis::tier_cases {

// Fig. 2: the profiles of the runs at profiles_phi, every flowing layer, `selected` marks the
// bold part.
void write_fig2_tables(const fs::path& out, const std::vector<const ConcaveCase*>& fig2,
                       double profiles_phi) {
  write_atomically(out / "profiles_fig2.dat", [&](std::ostream& o) {
    o << fmt::format("# granular-analysis scaling: concave flow profiles at phi_mean = {}, one block per g\n"
                     "# z u T phi selected(0/1: in the scalings; 0 for a run that is not stationary) dgradT_over_T\n",
                     profiles_phi);
    for (std::size_t k = 0; k < fig2.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << fmt::format("# case {} g {:g}\n", fig2[k]->key, fig2[k]->g);
      for (const json& layer : fig2[k]->diffusion["layers"]) {
        if (layer.value("wall", false)) continue;
        const bool used = fig2[k]->uses(layer);
        o << fmt::format("{:.4g} {:.6g} {:.6g} {:.6g} {} {:.6g}\n", number_or_nan(layer["z"]),
                         number_or_nan(layer["u"]), number_or_nan(layer["T"]), number_or_nan(layer["phi"]),
                         used ? 1 : 0, number_or_nan(layer["dgradT_over_T"]));
      }
    }
  });
  write_atomically(out / "profiles_fig2.gp", [&](std::ostream& o) {
    const std::size_t n = std::max<std::size_t>(fig2.size(), 1);
    o << "# granular-analysis scaling: the blocks of profiles_fig2.dat\nn_profiles = " << fig2.size()
      << "\narray profile_g[" << n << "]\narray profile_stationary[" << n << "]\n";
    for (std::size_t k = 0; k < fig2.size(); ++k)
      o << fmt::format("profile_g[{}] = {:g}; profile_stationary[{}] = {}\n", k + 1, fig2[k]->g,
                       k + 1, fig2[k]->stationary ? 1 : 0);
  });
}

}  // namespace granular_analysis::tier_cases
