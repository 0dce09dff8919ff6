#pragma once
// Kinetic-theory self-diffusivity of a sheared inelastic hard-sphere fluid, the comparison of
// Fig. 4 of Artoni, Larcher, Jenkins, Richard: D = d sqrt(pi T) / (8 (1 + e) phi g0(phi)).
#include <string_view>

namespace granular_analysis {

// Radial distribution functions at contact.
//   carnahan_starling: g0 = (1 - phi/2) / (1 - phi)^3, finite at every phi below 1 (the dense
//     gas of the kinetic theory of granular gases);
//   torquato: S. Torquato, Phys. Rev. E 51, 3170 (1995): Carnahan-Starling up to the freezing
//     point phi_f = 0.49, then g0_CS(phi_f) (phi_rcp - phi_f) / (phi_rcp - phi), diverging at
//     random close packing phi_rcp = 0.64 (both constants his);
//   diverging: the same form with phi_rcp replaced by phi_c, the solid fraction at which
//     collisional flow stops for sliding friction 0.5 (0.587, the value the paper quotes from
//     Berzi and Jenkins), as used in the kinetic theories of dense frictional flows.
enum class ContactRdf { carnahan_starling, torquato, diverging };

struct KineticTheory {
  double restitution = 0.7;  // e_n of the paper
  double phi_c = 0.587;      // where the `diverging` g0 is infinite (the paper's phi_c)
  double phi_f = 0.49;       // freezing point: Torquato's form leaves Carnahan-Starling here
  double phi_rcp = 0.64;     // random close packing, where Torquato's g0 is infinite
};

std::string_view rdf_name(ContactRdf rdf);
std::string_view rdf_formula(ContactRdf rdf);

// NaN outside the range where the form is defined (phi <= 0, phi >= 1, or phi >= phi_c for
// the diverging form).
double contact_rdf(ContactRdf rdf, double phi, const KineticTheory& kt = {});

// D / (d sqrt(T)) = sqrt(pi) / (8 (1 + e) phi g0(phi)).
double kinetic_theory_D_over_d_sqrtT(ContactRdf rdf, double phi, const KineticTheory& kt = {});

}  // namespace granular_analysis
