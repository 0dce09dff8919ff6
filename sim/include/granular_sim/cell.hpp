#pragma once
// Cell [0,Lx) x [0,Ly) x [0,Lz), periodic in x and y. In z either Lees-Edwards boundaries (the
// image above the top boundary is shifted by `offset` in x and moves at +shear_rate*Lz; with
// shear_rate = 0 a plain periodic cell) or no periodicity at all (`periodic_z = false`, the
// concave flow, bounded by particle walls). Streaming profile u(z) = shear_rate (z - Lz/2).
#include <array>
#include <cmath>

namespace granular {

struct Cell {
  std::array<double, 3> L{1.0, 1.0, 1.0};
  double shear_rate = 0.0;
  double offset = 0.0;  // in [0, Lx)
  bool periodic_z = true;

  double image_velocity() const { return shear_rate * L[2]; }
  double streaming_velocity(double z) const { return shear_rate * (z - 0.5 * L[2]); }
  double volume() const { return L[0] * L[1] * L[2]; }

  void advance(double dt) {
    offset = std::fmod(offset + image_velocity() * dt, L[0]);
    if (offset < 0.0) offset += L[0];
  }

  // Nearest image of a difference of two wrapped coordinates (|d| < 2 L, with the offset
  // shift): branches rather than a division, since most pairs need no wrap at all.
  static double nearest(double d, double length) {
    const double half = 0.5 * length;
    if (d > half) {
      d -= length;
      if (d > half) d -= length;
    } else if (d < -half) {
      d += length;
      if (d < -half) d += length;
    }
    return d;
  }

  // Minimum-image separation x_i - x_j; returns the z image shift s of j (-1, 0, +1): j is
  // taken at x_j + s (offset, 0, Lz), moving with v_j + s image_velocity() e_x.
  int separation(const double* xi, const double* xj, double& dx, double& dy, double& dz) const {
    dz = xi[2] - xj[2];
    dx = xi[0] - xj[0];
    int s = 0;
    if (periodic_z && dz > 0.5 * L[2]) {
      s = 1;
      dz -= L[2];
      dx -= offset;
    } else if (periodic_z && dz < -0.5 * L[2]) {
      s = -1;
      dz += L[2];
      dx += offset;
    }
    dx = nearest(dx, L[0]);
    dy = nearest(xi[1] - xj[1], L[1]);
    return s;
  }
};

}  // namespace granular
