#include "figure_tables.hpp"

#include "granular_analysis/core/trajectory.hpp"

#include "granular_analysis/core/output.hpp"

namespace granular_analysis::tier_cases {

// Last frame of a trajectory: x, y wrapped into the cell (z too under Lees-Edwards, where the
// stored z is unwrapped and the velocity is that of the wrapped image), v_x and species.
void write_snapshot(const fs::path& trajectory_path, const fs::path& target) {
  const Trajectory trajectory(trajectory_path);
  const std::size_t last = trajectory.frames() - 1;
  const ParticleVectors x = trajectory.frame_vectors("position", last);
  const ParticleVectors v = trajectory.frame_vectors("velocity", last);
  const std::vector<double> diameter = trajectory.particle_reals("diameter");
  std::vector<std::int64_t> species(trajectory.particles(), 0);
  const bool concave = trajectory.parameters().flow == "concave";
  if (concave) species = trajectory.particle_integers("species");
  const Eigen::Vector3d& box = trajectory.box();
  write_atomically(target, [&](std::ostream& out) {
    out << "# granular-analysis scaling: last frame (t = " << trajectory.time()[last] << ") of "
        << trajectory_path.string() << "\n# box " << box[0] << ' ' << box[1] << ' ' << box[2]
        << "\n# x y z diameter v_x species (0 flowing, 1 bottom wall, 2 top wall)\n";
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      out << fmt::format("{:.5g} {:.5g} {:.5g} {:.4g} {:.5g} {}\n", wrap(x(i, 0), box[0]),
                         wrap(x(i, 1), box[1]), concave ? x(i, 2) : wrap(x(i, 2), box[2]),
                         diameter[i], v(i, 0), species[i]);
  });
}

}  // namespace granular_analysis::tier_cases
