#pragma once
// Kinetic-theory self-diffusivity of a sheared inelastic hard-sphere fluid, the comparison of
// Fig. 4 of Artoni, Larcher, Jenkins, Richard: D = d sqrt(pi T) / (8 (1 + e) phi g0(phi)).
#include <string_view>

namespace granular_analysis {

// Radial distribution functions at contact.
enum class ContactRdf {
  carnahan_starling,  // g0 = (1 - phi/2) / (1 - phi)^3; finite at every phi below 1
  diverging,          // Carnahan-Starling up to phi_f, then g0(phi_f) (phi_c - phi_f) / (phi_c - phi)
};

struct KineticTheory {
  double restitution = 0.7;  // e_n of the paper
  double phi_c = 0.587;      // where the diverging g0 is infinite (the densest homogeneous state)
  double phi_f = 0.49;       // freezing point: the diverging g0 leaves Carnahan-Starling here
};

std::string_view rdf_name(ContactRdf rdf);
std::string_view rdf_formula(ContactRdf rdf);

// NaN outside the range where the form is defined (phi <= 0, phi >= 1, or phi >= phi_c for
// the diverging form).
double contact_rdf(ContactRdf rdf, double phi, const KineticTheory& kt = {});

// D / (d sqrt(T)) = sqrt(pi) / (8 (1 + e) phi g0(phi)).
double kinetic_theory_D_over_d_sqrtT(ContactRdf rdf, double phi, const KineticTheory& kt = {});

}  // namespace granular_analysis
