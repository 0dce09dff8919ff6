#include "figure_tables.hpp"

#include <algorithm>

#include "granular_analysis/core/output.hpp"

namespace granular_analysis::tier_cases {

// Fig. E (beyond the paper): the layer-mean fluctuation of every flowing layer of every unsplit
// case, and the excess D_xx,ii - D_xx,i it predicts beside the measured one.
void write_layer_fluctuation_tables(const fs::path& out, const std::vector<ConcaveCase>& cases) {
  std::vector<const ConcaveCase*> listed;
  for (const ConcaveCase& c : cases)
    if (!c.split) listed.push_back(&c);
  std::size_t rows = 0;
  write_atomically(out / "layer_fluctuation.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the fluctuation of each layer's mean streamwise velocity in time "
         "(diffusion.json layer_mean_fluctuation), one block per concave case\n"
         "# z rms_over_V correlation_strain D_xx_excess_measured ci95 D_xx_excess_predicted ci95 "
         "D_xx_instantaneous dgradT_over_T selected(0/1: in the scalings; 0 for a run that is not stationary)\n";
    for (std::size_t k = 0; k < listed.size(); ++k) {
      if (k > 0) o << "\n\n";
      const ConcaveCase& c = *listed[k];
      const double V = number_or_nan(c.diffusion.value("wall_velocity", json()));
      o << fmt::format("# case {} phi_mean {} g {:g}\n", c.key, c.phi_mean, c.g);
      for (const json& layer : c.diffusion["layers"]) {
        if (layer.value("wall", false) || !layer.contains("layer_mean_fluctuation") ||
            !layer["layer_mean_fluctuation"].is_object())
          continue;
        const json& f = layer["layer_mean_fluctuation"];
        const bool used = c.uses(layer);
        o << fmt::format("{:.4g} {:.6g} {:.6g}", number_or_nan(layer["z"]), number_or_nan(f["rms"]) / V,
                         number_or_nan(f["correlation_strain"]));
        write_estimate(o, estimate_at(f, "D_xx_excess.measured"));
        write_estimate(o, estimate_at(f, "D_xx_excess.predicted"));
        o << fmt::format(" {:.6g} {:.6g} {}\n", at_path(layer, std::string("D.") + concave_xx + ".value"),
                         number_or_nan(layer["dgradT_over_T"]), used ? 1 : 0);
        ++rows;
      }
    }
  });
  write_atomically(out / "layer_fluctuation.gp", [&](std::ostream& o) {
    const std::size_t n = std::max<std::size_t>(listed.size(), 1);
    o << "# granular-analysis scaling: the blocks of layer_fluctuation.dat\nn_fluctuation = " << listed.size()
      << "\nn_fluctuation_rows = " << rows << "\narray fluctuation_phi[" << n << "]\narray fluctuation_g[" << n << "]\n";
    for (std::size_t k = 0; k < listed.size(); ++k)
      o << fmt::format("fluctuation_phi[{}] = {}; fluctuation_g[{}] = {:g}\n", k + 1, listed[k]->phi_mean, k + 1,
                       listed[k]->g);
  });
}

}  // namespace granular_analysis::tier_cases
