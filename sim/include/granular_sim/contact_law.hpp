#pragma once
// One pair's contact force: linear spring-dashpot with tangential history and Coulomb cap,
// the model of LAMMPS pair gran/hooke/history. A pure function of the pair's state, so it can
// be tested alone (sim/tests/test_contact_law.cpp) and composed by any scene.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace granular {

enum class DampingConvention {
  lammps,  // one gamma_n for all pairs, set by the d-d pair (e_n varies slightly with the pair)
  exact,   // gamma_n per pair so that every pair has the target e_n
};

struct ContactParams {
  double k_n = 1.0;
  double k_t = 2.0 / 7.0;
  double friction = 0.5;
  double restitution = 0.7;
  DampingConvention damping = DampingConvention::lammps;
  double gamma_n_reference = 0.0;  // gamma_n of the d-d pair (lammps convention)
  double gamma_t_over_gamma_n = 0.5;

  // Damping rate for a pair of effective mass m_eff.
  double gamma_n(double m_eff) const;
};

ContactParams make_contact_params(double k_n, double kt_over_kn, double friction,
                                  double restitution, DampingConvention damping);

struct PairGeometry {
  Eigen::Vector3d n;  // unit vector from j to i
  double r;           // centre distance
  double delta;       // overlap R_i + R_j - r > 0
};

struct PairKinematics {
  Eigen::Vector3d v_rel;  // v_i - v_j (image velocity of j)
  Eigen::Vector3d w_i, w_j;
  double R_i, R_j;
  double m_eff;
};

struct ContactResult {
  Eigen::Vector3d force;     // on i; -force on j
  Eigen::Vector3d force_t;   // tangential part of force
  Eigen::Vector3d torque_i;  // -R_i n x F_t
  Eigen::Vector3d torque_j;  // -R_j n x F_t
  double damping_force;  // m_eff gamma_n v_n, the dashpot part of the normal force (along -n)
  bool sliding;
};

// Updates the tangential spring `xi` (history) in place.
ContactResult contact_force(const ContactParams& p, const PairGeometry& g, const PairKinematics& k,
                            double dt, Eigen::Vector3d& xi);

}  // namespace granular
