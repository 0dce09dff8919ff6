#include "granular_analysis/claims/kinetic_theory.hpp"
#include "granular_analysis/core/common.hpp"

#include <cmath>
#include <numbers>

namespace granular_analysis {

namespace {


double carnahan_starling(double phi) {
  const double one_minus = 1.0 - phi;
  return (1.0 - 0.5 * phi) / (one_minus * one_minus * one_minus);
}

}  // namespace

std::string_view rdf_name(ContactRdf rdf) {
  switch (rdf) {
    case ContactRdf::carnahan_starling: return "carnahan_starling";
    case ContactRdf::torquato: return "torquato";
    case ContactRdf::diverging: return "diverging";
  }
  return "";
}

std::string_view rdf_formula(ContactRdf rdf) {
  switch (rdf) {
    case ContactRdf::carnahan_starling: return "g0 = (1 - phi/2) / (1 - phi)^3";
    case ContactRdf::torquato:
      return "Torquato (1995): g0_CS for phi < 0.49, g0_CS(0.49) (0.64 - 0.49) / (0.64 - phi) "
             "for 0.49 <= phi < 0.64 (random close packing)";
    case ContactRdf::diverging:
      return "g0_CS for phi < phi_f, g0_CS(phi_f) (phi_c - phi_f) / (phi_c - phi) for "
             "phi_f <= phi < phi_c";
  }
  return "";
}

double contact_rdf(ContactRdf rdf, double phi, const KineticTheory& kt) {
  if (!(phi > 0.0 && phi < 1.0)) return nan;
  if (rdf == ContactRdf::carnahan_starling || phi < kt.phi_f) return carnahan_starling(phi);
  const double divergence = rdf == ContactRdf::torquato ? kt.phi_rcp : kt.phi_c;
  if (!(phi < divergence)) return nan;
  // Continuous with Carnahan-Starling at phi_f, so the curves differ only in the dense range.
  return carnahan_starling(kt.phi_f) * (divergence - kt.phi_f) / (divergence - phi);
}

double kinetic_theory_D_over_d_sqrtT(ContactRdf rdf, double phi, const KineticTheory& kt) {
  const double g0 = contact_rdf(rdf, phi, kt);
  if (!std::isfinite(g0)) return nan;
  return std::sqrt(std::numbers::pi) / (8.0 * (1.0 + kt.restitution) * phi * g0);
}

}  // namespace granular_analysis
