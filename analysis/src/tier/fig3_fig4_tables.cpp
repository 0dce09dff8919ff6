#include "figure_tables.hpp"

#include <algorithm>

#include "granular_analysis/core/output.hpp"

namespace granular_analysis::tier_cases {

namespace {

void write_point_columns(std::ostream& o, const ScaledPoint& p) {
  for (const ClaimEstimate& e : {p.yy_gdot, p.xx_gdot, p.yy_sqrtT, p.xx_sqrtT, p.alpha_yy,
                                 p.alpha_xx_instantaneous})
    write_estimate(o, e);
}

}  // namespace

void write_homogeneous_table(const fs::path& out, const std::vector<ScaledPoint>& hom,
                             const std::vector<json>& docs) {
  write_atomically(out / "homogeneous.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: homogeneous shear, one run a row (whole-cell D)\n"
         "# phi T shear_rate  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  Dyy/(d sqrtT) ci95  "
         "Dxx/(d sqrtT) ci95  alpha_yy ci95  alpha_xx ci95\n";
    for (std::size_t i = 0; i < hom.size(); ++i) {
      o << fmt::format("{:.6g} {:.6g} {:.6g}", hom[i].phi, number_or_nan(docs[i]["T"]),
                       number_or_nan(docs[i]["shear_rate"]));
      write_point_columns(o, hom[i]);
      o << '\n';
    }
  });
}

// One gnuplot `index` block per case with at least one used layer; concave_cases.gp says which
// case each block is, so plot.gp can pick the colour (mean phi) and symbol (g). The 20 d cells
// of the basis go to concave_L20.dat and concave_L20_cases.gp (variables n_cases_L20, ...).
void write_concave_tables(const fs::path& out, const std::vector<const ConcaveCase*>& plotted,
                          const std::string& name, const std::string& suffix) {
  write_atomically(out / (name + ".dat"), [&](std::ostream& o) {
    o << "# granular-analysis scaling: concave flow, layers selected for the scalings "
         "(layer_selection in scaling.json); one block per case (phi_mean, g), blocks separated "
         "by two blank lines\n"
         "# z phi T shear_rate dgradT_over_T  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  "
         "Dyy/(d sqrtT) ci95  Dxx/(d sqrtT) ci95  alpha_yy ci95  alpha_xx ci95 (xx: instantaneous "
         "mean-flow correction)\n";
    for (std::size_t k = 0; k < plotted.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << fmt::format("# case {} phi_mean {} g {:g}\n", plotted[k]->key, plotted[k]->phi_mean,
                       plotted[k]->g);
      for (const json& layer : plotted[k]->used_layers) {
        const ScaledPoint p = concave_point(layer, plotted[k]->key, nan);
        o << fmt::format("{:.4g} {:.6g} {:.6g} {:.6g} {:.6g}", number_or_nan(layer["z"]), p.phi,
                         number_or_nan(layer["T"]), number_or_nan(layer["shear_rate"]),
                         number_or_nan(layer["dgradT_over_T"]));
        write_point_columns(o, p);
        o << '\n';
      }
    }
  });
  write_atomically(out / (name + "_cases.gp"), [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of " << name << ".dat (gnuplot index k-1 = case k)\n";
    o << "n_cases" << suffix << " = " << plotted.size() << "\n";
    const std::size_t n = std::max<std::size_t>(plotted.size(), 1);
    o << "array case_phi" << suffix << "[" << n << "]\narray case_g" << suffix << "[" << n << "]\n";
    for (std::size_t k = 0; k < plotted.size(); ++k)
      o << fmt::format("case_phi{}[{}] = {}; case_g{}[{}] = {:g}\n", suffix, k + 1, plotted[k]->phi_mean, suffix,
                       k + 1, plotted[k]->g);
  });
}

void write_kinetic_theory_tables(const fs::path& out, const std::vector<ScaledPoint>& hom,
                                 const KineticTheory& kt) {
  const ContactRdf rdfs[] = {ContactRdf::carnahan_starling, ContactRdf::diverging,
                             ContactRdf::torquato};
  write_atomically(out / "kinetic_theory.dat", [&](std::ostream& o) {
    o << fmt::format(
        "# granular-analysis scaling: kinetic theory D/(d sqrt T) = sqrt(pi)/(8 (1+e) phi g0), "
        "e = {}\n# phi  carnahan_starling ({})  diverging ({}, phi_f = {}, phi_c = {})  torquato "
        "({})\n",
        kt.restitution, rdf_formula(ContactRdf::carnahan_starling),
        rdf_formula(ContactRdf::diverging), kt.phi_f, kt.phi_c, rdf_formula(ContactRdf::torquato));
    for (double phi = 0.30; phi < kt.phi_c - 1e-9; phi += 0.001) {
      o << fmt::format("{:.4f}", phi);
      for (const ContactRdf rdf : rdfs)
        o << fmt::format(" {:.6g}", kinetic_theory_D_over_d_sqrtT(rdf, phi, kt));
      o << '\n';
    }
  });
  write_atomically(out / "kt_ratio.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: homogeneous D_yy measured over kinetic theory\n"
         "# phi  ratio_carnahan_starling ci95  ratio_diverging ci95  ratio_torquato ci95\n";
    for (const ScaledPoint& p : hom) {
      o << fmt::format("{:.6g}", p.phi);
      for (const ContactRdf rdf : rdfs) {
        const double predicted = kinetic_theory_D_over_d_sqrtT(rdf, p.phi, kt);
        write_estimate(o, {p.yy_sqrtT.value / predicted, p.yy_sqrtT.ci95 / predicted});
      }
      o << '\n';
    }
  });
}

}  // namespace granular_analysis::tier_cases
