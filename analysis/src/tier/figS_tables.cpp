#include "figure_tables.hpp"

#include <algorithm>

#include "granular_analysis/core/output.hpp"

namespace granular_analysis::tier_cases {

// Supplementary analysis: alpha(z) for both mean-flow corrections, every fitted flowing layer.
void write_alpha_tables(const fs::path& out, const std::vector<ConcaveCase>& cases) {
  std::vector<const ConcaveCase*> listed;
  for (const ConcaveCase& c : cases)
    if (!c.split) listed.push_back(&c);
  write_atomically(out / "alpha_layers.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: MSD exponents per layer, one block per concave case\n"
         "# z alpha_xx_instantaneous ci95 alpha_xx_time_averaged ci95 alpha_yy ci95 dgradT_over_T "
         "selected(0/1: in the scalings; 0 for a run that is not stationary) alpha_xx_plug ci95 "
         "tau_fit_min tau_fit_max (the layer's fitted lags, rescaled: fit_window.lag_min, lag_max)\n";
    for (std::size_t k = 0; k < listed.size(); ++k) {
      if (k > 0) o << "\n\n";
      const ConcaveCase& c = *listed[k];
      o << fmt::format("# case {} phi_mean {} g {:g}\n", c.key, c.phi_mean, c.g);
      for (const json& layer : c.diffusion["layers"]) {
        if (layer.value("wall", false) || !layer.contains("D") || !layer["D"].is_object()) continue;
        o << fmt::format("{:.4g}", number_or_nan(layer["z"]));
        for (const char* comp : {"xx_instantaneous", "xx_time_averaged", "yy"})
          write_estimate(o, {at_path(layer, std::string("D.") + comp + ".alpha"),
                             at_path(layer, std::string("D.") + comp + ".alpha_ci95")});
        const bool used = c.uses(layer);
        o << fmt::format(" {:.6g} {}", number_or_nan(layer["dgradT_over_T"]), used ? 1 : 0);
        write_estimate(o, {at_path(layer, "D.xx_plug.alpha"), at_path(layer, "D.xx_plug.alpha_ci95")});
        o << fmt::format(" {:.4g} {:.4g}\n", at_path(layer, "fit_window.lag_min.rescaled"),
                         at_path(layer, "fit_window.lag_max.rescaled"));
      }
    }
  });
  write_atomically(out / "alpha_layers.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of alpha_layers.dat\nn_alpha = " << listed.size()
      << "\narray alpha_phi[" << std::max<std::size_t>(listed.size(), 1) << "]\narray alpha_g["
      << std::max<std::size_t>(listed.size(), 1) << "]\n";
    for (std::size_t k = 0; k < listed.size(); ++k)
      o << fmt::format("alpha_phi[{}] = {}; alpha_g[{}] = {:g}\n", k + 1, listed[k]->phi_mean, k + 1,
                       listed[k]->g);
  });
}

}  // namespace granular_analysis::tier_cases
