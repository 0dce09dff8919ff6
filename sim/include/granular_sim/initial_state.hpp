#pragma once
// A run's starting state read from a trajectory (initial.from): shared by the run protocol and by
// export-lammps, so that both start from the same particles.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "granular_sim/scene.hpp"

namespace granular {

class System;

namespace h5md {
class Reader;
}

// The last frame of a trajectory as a starting state (initial.from), after the checks every such
// reader makes: the cell equals cell.size, the file holds a frame and a particle. Positions as
// stored (wrap_into_cell puts them into the cell). Throws std::runtime_error; the callers name
// the file and key.
// With initial.tile = [nx, ny] the frame holds nx ny copies of the file's particles, copy c
// shifted by (c mod nx, c div nx) cells: particle c N0 + i is the copy c of the file's particle i.
struct StoredFrame {
  std::vector<double> diameter, x, v, w;  // w: angular velocities; x, v, w 3 per particle
  int copies = 1;
};
StoredFrame read_last_frame(const h5md::Reader& file, const Scene& scene);
// The frame (positions wrapped into `box`) copied tile[0] x tile[1] times along x and y; the
// velocities of every copy after the first get independent normal perturbations of 1e-6 of the
// rms velocity (seeded), so that the copies part instead of moving in step.
void tile_laterally(StoredFrame& frame, const std::array<double, 3>& box, const std::array<int, 2>& tile,
                    std::int64_t seed);
// Opens the trajectory of initial.from, refuses an incomplete one and hands it to `read` with
// the error factory `bad` (a SceneError naming the scene file and key); any other
// std::runtime_error of `read` is reported through `bad` too.
using InitialFromError = std::function<SceneError(const std::string& what)>;
void read_initial_from(const Scene& scene,
                       const std::function<void(const h5md::Reader& file, const InitialFromError& bad)>& read);
// The flow of the trajectory initial.from names: refused unless homogeneous shear or a concave
// flow, and a concave one (a continuation) unless its walls are flow.wall_thickness thick.
Flow initial_flow(const h5md::Reader& file, const Scene& scene, const InitialFromError& bad);
// The species of a continuation's particles (/particles/all/species, the same for every copy of
// initial.tile): one value per particle of its last frame (`n` of them, `copies` copies), each
// flowing, bottom or top wall.
std::vector<std::int64_t> continued_species(const h5md::Reader& file, std::size_t n, int copies,
                                            const InitialFromError& bad);
// x <- x - L floor(x / L), component by component (3 values per particle).
void wrap_into_cell(std::vector<double>& x, const std::array<double, 3>& L);


// The last frame of a homogeneous-shear trajectory, or of a concave-flow one of the same cell (a
// continuation: the new g starts from the state of the previous one, with its walls), into `s`
// (particles, cell; species from the file for a continuation), after the checks of
// read_initial_from and read_last_frame, finite values and no overlap beyond max_overlap.
// Returns true when the walls come from the file.
bool load_initial_state(System& s, const Scene& scene);

}  // namespace granular
