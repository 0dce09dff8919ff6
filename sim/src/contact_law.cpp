#include "granular_sim/contact_law.hpp"

#include <cmath>

#include "granular_sim/units.hpp"

namespace granular {

double ContactParams::gamma_n(double m_eff) const {
  return damping == DampingConvention::exact ? gamma_n_for(restitution, k_n, m_eff)
                                             : gamma_n_reference;
}

ContactParams make_contact_params(double k_n, double kt_over_kn, double friction,
                                  double restitution, DampingConvention damping) {
  ContactParams p;
  p.k_n = k_n;
  p.k_t = kt_over_kn * k_n;
  p.friction = friction;
  p.restitution = restitution;
  p.damping = damping;
  p.gamma_n_reference = gamma_n_for(restitution, k_n, reference_m_eff);
  return p;
}

ContactResult contact_force(const ContactParams& p, const PairGeometry& g, const PairKinematics& k,
                            double dt, Eigen::Vector3d& xi) {
  const Eigen::Vector3d& n = g.n;
  const double gamma_n = p.gamma_n(k.m_eff);
  const double gamma_t = p.gamma_t_over_gamma_n * gamma_n;

  const double vn = k.v_rel.dot(n);
  // Normal force magnitude along n (may be slightly attractive near separation, as in LAMMPS).
  const double fn = p.k_n * g.delta - k.m_eff * gamma_n * vn;

  // Slip velocity at the contact point.
  const Eigen::Vector3d v_t = k.v_rel - vn * n - (k.R_i * k.w_i + k.R_j * k.w_j).cross(n);

  // Accumulate the spring, then keep it in the current tangent plane (rotation of the contact).
  xi += v_t * dt;
  xi -= xi.dot(n) * n;

  Eigen::Vector3d f_t = -(p.k_t * xi + k.m_eff * gamma_t * v_t);
  const double ft_norm = f_t.norm();
  const double ft_max = p.friction * std::abs(fn);
  bool sliding = false;
  if (ft_norm > ft_max) {
    sliding = true;
    const double scale = ft_max / ft_norm;
    // Spring consistent with the capped force: k_t xi + m_eff gamma_t v_t = -F_t.
    const Eigen::Vector3d damp = (k.m_eff * gamma_t / p.k_t) * v_t;
    xi = scale * (xi + damp) - damp;
    f_t *= scale;
  }

  ContactResult out;
  out.force = fn * n + f_t;
  out.force_t = f_t;
  const Eigen::Vector3d n_x_ft = n.cross(f_t);
  out.torque_i = -k.R_i * n_x_ft;
  out.torque_j = -k.R_j * n_x_ft;
  out.damping_force = k.m_eff * gamma_n * vn;
  out.sliding = sliding;
  return out;
}

}  // namespace granular
