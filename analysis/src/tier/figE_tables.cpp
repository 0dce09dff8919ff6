#include "figure_tables.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>

#include "granular_analysis/core/output.hpp"

namespace granular_analysis::tier_cases {

// Fig. E (beyond the paper): the layer-mean fluctuation of every flowing layer of every unsplit
// case, the excess D_xx,ii - D_xx,i it predicts beside the measured one, and the layer's
// correlation lengths of the velocity fluctuations (the eddies).
void write_layer_fluctuation_tables(const fs::path& out, const std::vector<ConcaveCase>& cases) {
  std::vector<const ConcaveCase*> listed;
  for (const ConcaveCase& c : cases)
    if (!c.split) listed.push_back(&c);
  // Per case: rows, rows with both excesses, rows with xi, and those of the scalings; the plot
  // leaves a panel empty (with a label) when none of its runs has a row.
  struct Counts {
    std::size_t rows = 0, excess = 0, eddies = 0, eddies_used = 0;
  };
  std::vector<Counts> counts(listed.size());
  std::size_t rows = 0;
  write_atomically(out / "layer_fluctuation.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the fluctuation of each layer's mean streamwise velocity in time "
         "(diffusion.json layer_mean_fluctuation), one block per concave case\n"
         "# z rms_over_V correlation_strain D_xx_excess_measured ci95 D_xx_excess_predicted ci95 "
         "D_xx_instantaneous dgradT_over_T selected(0/1: in the scalings; 0 for a run that is not stationary) "
         "xi_xx_along_x ci95 xi_yy_along_y ci95 (diffusion.json eddies, d; NaN before the measurement existed) "
         "xi_xx_along_x_reaches_half_cell(0/1) half_cell\n";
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
        o << fmt::format(" {:.6g} {:.6g} {}", at_path(layer, std::string("D.") + concave_xx + ".value"),
                         number_or_nan(layer["dgradT_over_T"]), used ? 1 : 0);
        write_estimate(o, estimate_at(layer, "eddies.xi.xx_along_x"));
        write_estimate(o, estimate_at(layer, "eddies.xi.yy_along_y"));
        o << fmt::format(" {} {:.6g}\n", xi_reaches_half_cell(layer) ? 1 : 0, at_path(layer, "eddies.half_cell"));
        ++rows;
        Counts& n = counts[k];
        ++n.rows;
        const bool has_excess = std::isfinite(estimate_at(f, "D_xx_excess.measured").value) &&
                                std::isfinite(estimate_at(f, "D_xx_excess.predicted").value);
        const bool has_xi = std::isfinite(estimate_at(layer, "eddies.xi.xx_along_x").value);
        n.excess += has_excess ? 1 : 0;
        n.eddies += has_xi ? 1 : 0;
        n.eddies_used += has_xi && used ? 1 : 0;
      }
      // Every block holds a row (gnuplot would merge an empty block with the next).
      if (counts[k].rows == 0) o << "nan nan nan nan nan nan nan nan nan 0 nan nan nan nan 0 nan\n";
    }
  });
  // The correlation functions, averaged over the case's layers of the scalings with a strong
  // (|d grad T / T| > 0.5, as the claims' by_gradient) and a weak gradient.
  write_atomically(out / "eddy_correlation.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: c_cc(r) of the velocity fluctuations (diffusion.json eddies.correlation), "
         "mean over the layers of the scalings, one block per concave case (the cases of layer_fluctuation.dat)\n"
         "# r c_xx_along_x_strong c_xx_along_x_weak c_xx_along_y_strong c_xx_along_y_weak c_yy_along_y_strong "
         "c_yy_along_y_weak layers_strong layers_weak (strong: |d grad T / T| > 0.5)\n";
    const std::array<const char*, 3> curves = {"xx_along_x", "xx_along_y", "yy_along_y"};
    for (std::size_t k = 0; k < listed.size(); ++k) {
      if (k > 0) o << "\n\n";
      const ConcaveCase& c = *listed[k];
      o << fmt::format("# case {} phi_mean {} g {:g}\n", c.key, c.phi_mean, c.g);
      std::vector<double> r;
      std::array<std::array<std::vector<double>, 2>, 3> sum;  // [curve][strong, weak][bin]
      std::array<std::size_t, 2> layers{0, 0};
      for (const json& layer : c.diffusion["layers"]) {
        const json eddies = layer.value("eddies", json());
        if (!eddies.is_object()) continue;
        const json& correlation = eddies["correlation"];
        if (r.empty()) r = correlation["r"].get<std::vector<double>>();
        if (!c.uses(layer)) continue;
        const std::size_t group = std::abs(number_or_nan(layer["dgradT_over_T"])) > 0.5 ? 0 : 1;
        ++layers[group];
        for (std::size_t q = 0; q < curves.size(); ++q) {
          std::vector<double>& acc = sum[q][group];
          acc.resize(r.size(), 0.0);
          for (std::size_t b = 0; b < r.size(); ++b) acc[b] += number_or_nan(correlation[curves[q]][b]);
        }
      }
      // Every block holds rows (gnuplot would merge an empty block with the next).
      if (r.empty()) r.push_back(nan);
      for (std::size_t b = 0; b < r.size(); ++b) {
        o << fmt::format("{:.4g}", r[b]);
        for (std::size_t q = 0; q < curves.size(); ++q)
          for (std::size_t group = 0; group < 2; ++group)
            o << fmt::format(" {:.6g}", layers[group] > 0 ? sum[q][group][b] / static_cast<double>(layers[group]) : nan);
        o << fmt::format(" {} {}\n", layers[0], layers[1]);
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
    // The case whose correlation functions the figure shows: the most layers of the scalings with
    // eddies in the smaller of its two gradient groups, then in all (the first of equals; 0: none).
    std::size_t example = 0;
    std::pair<std::size_t, std::size_t> best{0, 0};
    for (std::size_t k = 0; k < listed.size(); ++k) {
      std::size_t strong = 0, weak = 0;
      for (const json& layer : listed[k]->diffusion["layers"])
        if (listed[k]->uses(layer) && layer.value("eddies", json()).is_object())
          ++(std::abs(number_or_nan(layer["dgradT_over_T"])) > 0.5 ? strong : weak);
      const std::pair<std::size_t, std::size_t> rank{std::min(strong, weak), strong + weak};
      if (rank > best) {
        best = rank;
        example = k + 1;
      }
    }
    o << "eddy_example = " << example << "\n";
    o << "array fluctuation_rows[" << n << "]\narray fluctuation_excess[" << n << "]\narray fluctuation_eddies[" << n
      << "]\narray fluctuation_eddies_used[" << n << "]\n";
    for (std::size_t k = 0; k < listed.size(); ++k)
      o << fmt::format("fluctuation_rows[{0}] = {1}; fluctuation_excess[{0}] = {2}; fluctuation_eddies[{0}] = {3}; "
                       "fluctuation_eddies_used[{0}] = {4}\n",
                       k + 1, counts[k].rows, counts[k].excess, counts[k].eddies, counts[k].eddies_used);
  });
}

}  // namespace granular_analysis::tier_cases
