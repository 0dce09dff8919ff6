#include "granular_sim/initial_state.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <random>

#include "granular_sim/concave.hpp"
#include "granular_sim/system.hpp"
#include "granular_trajectory/h5md.hpp"
#include "monitors.hpp"

namespace granular {

void read_initial_from(const Scene& scene,
                       const std::function<void(const h5md::Reader& file, const InitialFromError& bad)>& read) {
  const InitialFromError bad = [&](const std::string& what) {
    return SceneError(scene.file + ": initial.from = \"" + scene.initial_from + "\": " + what);
  };
  try {
    const h5md::Reader f(scene.initial_from);
    if (f.parameter_int("complete") != 1) throw bad("the run that wrote it is incomplete");
    read(f, bad);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const SceneError*>(&e)) throw;
    throw bad(e.what());
  }
}

StoredFrame read_last_frame(const h5md::Reader& f, const Scene& scene) {
  const auto edges = f.box();
  const std::array<double, 3> tile = {static_cast<double>(scene.initial_tile[0]),
                                      static_cast<double>(scene.initial_tile[1]), 1.0};
  for (int d = 0; d < 3; ++d)
    if (std::abs(edges[d] * tile[d] - scene.cell_size[d]) > 1e-9)
      throw std::runtime_error(
          tile[0] * tile[1] > 1.0
              ? fmt::format("its cell [{:g}, {:g}, {:g}] copied initial.tile = [{:g}, {:g}] times is not cell.size "
                            "[{:g}, {:g}, {:g}]",
                            edges[0], edges[1], edges[2], tile[0], tile[1], scene.cell_size[0], scene.cell_size[1],
                            scene.cell_size[2])
              : fmt::format("its cell [{:g}, {:g}, {:g}] differs from cell.size [{:g}, {:g}, {:g}]", edges[0],
                            edges[1], edges[2], scene.cell_size[0], scene.cell_size[1], scene.cell_size[2]));
  StoredFrame out;
  out.diameter = f.diameter();
  const std::size_t frames = f.frames();
  if (frames == 0 || out.diameter.empty()) throw std::runtime_error("holds no frame or no particle");
  out.x = f.particle_frame("position", frames - 1);
  out.v = f.particle_frame("velocity", frames - 1);
  out.w = f.particle_frame("angular_velocity", frames - 1);
  out.copies = scene.initial_tile[0] * scene.initial_tile[1];
  if (out.copies > 1) tile_laterally(out, {edges[0], edges[1], edges[2]}, scene.initial_tile, scene.seed);
  return out;
}

void tile_laterally(StoredFrame& frame, const std::array<double, 3>& box, const std::array<int, 2>& tile,
                    std::int64_t seed) {
  const std::size_t n = frame.diameter.size();
  wrap_into_cell(frame.x, box);
  double v2 = 0.0;
  for (const double c : frame.v) v2 += c * c;
  const double sigma = 1e-6 * std::sqrt(v2 / static_cast<double>(std::max<std::size_t>(frame.v.size(), 1)));
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed) ^ 0x7469'6c65'0000'0000ULL);  // "tile"
  std::normal_distribution<double> normal(0.0, 1.0);
  const StoredFrame source = frame;
  const std::size_t copies = static_cast<std::size_t>(tile[0]) * static_cast<std::size_t>(tile[1]);
  frame.diameter.resize(n * copies);
  frame.x.resize(3 * n * copies);
  frame.v.resize(3 * n * copies);
  frame.w.resize(3 * n * copies);
  for (std::size_t c = 1; c < copies; ++c) {
    const double shift[2] = {box[0] * static_cast<double>(c % static_cast<std::size_t>(tile[0])),
                             box[1] * static_cast<double>(c / static_cast<std::size_t>(tile[0]))};
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = c * n + i;
      frame.diameter[j] = source.diameter[i];
      for (int d = 0; d < 3; ++d) {
        frame.x[3 * j + d] = source.x[3 * i + d] + (d < 2 ? shift[d] : 0.0);
        frame.v[3 * j + d] = source.v[3 * i + d] + sigma * normal(rng);
        frame.w[3 * j + d] = source.w[3 * i + d];
      }
    }
  }
}

void wrap_into_cell(std::vector<double>& x, const std::array<double, 3>& L) {
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    for (int d = 0; d < 3; ++d) x[3 * i + d] -= L[d] * std::floor(x[3 * i + d] / L[d]);
}

Flow initial_flow(const h5md::Reader& f, const Scene& scene, const InitialFromError& bad) {
  const std::optional<Flow> flow = flow_from_name(f.parameter_string("flow"));
  if (!flow) throw bad("not a homogeneous-shear or concave-flow trajectory");
  if (*flow == Flow::concave) {
    const double wall = f.parameter_double("wall_thickness");
    if (std::abs(wall - scene.wall_thickness) > 1e-12)
      throw bad(fmt::format("its walls are {:g} d thick, flow.wall_thickness is {:g}", wall, scene.wall_thickness));
  }
  return *flow;
}

std::vector<std::int64_t> continued_species(const h5md::Reader& f, std::size_t n, int copies,
                                            const InitialFromError& bad) {
  const std::vector<std::int64_t> stored = f.int64s("/particles/all/species");
  if (stored.size() * static_cast<std::size_t>(copies) != n)
    throw bad("/particles/all/species does not hold one value per particle");
  std::vector<std::int64_t> species(n);
  for (std::size_t i = 0; i < n; ++i) {
    species[i] = stored[i % stored.size()];
    if (species[i] < species_flowing || species[i] > species_top_wall)
      throw bad(fmt::format("particle {} has species {}, not 0, 1 or 2", i, species[i]));
  }
  return species;
}

bool load_initial_state(System& s, const Scene& scene) {
  bool continuation = false;
  read_initial_from(scene, [&](const h5md::Reader& f, const InitialFromError& bad) {
    continuation = initial_flow(f, scene, bad) == Flow::concave;
    StoredFrame last = read_last_frame(f, scene);
    const std::size_t n = last.diameter.size();
    s.p.resize(n);
    for (std::size_t i = 0; i < n; ++i) s.p.set_radius(i, 0.5 * last.diameter[i]);
    s.p.x = std::move(last.x);
    s.p.v = std::move(last.v);
    s.p.w = std::move(last.w);
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d)
        if (!std::isfinite(s.p.x[3 * i + d]) || !std::isfinite(s.p.v[3 * i + d]) || !std::isfinite(s.p.w[3 * i + d]))
          throw bad(fmt::format("particle {} is not inside the cell: position ({:g}, {:g}, {:g}), velocity or "
                                "angular velocity not finite", i, s.p.x[3 * i], s.p.x[3 * i + 1], s.p.x[3 * i + 2]));
    wrap_into_cell(s.p.x, scene.cell_size);
    check_initial_overlaps(s.p, scene.cell_size, bad);
    if (continuation) s.p.species = continued_species(f, n, last.copies, bad);
    s.cell.L = scene.cell_size;
  });
  return continuation;
}

}  // namespace granular
