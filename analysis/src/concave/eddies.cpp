#include "granular_analysis/concave/eddies.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "granular_analysis/core/common.hpp"

namespace granular_analysis {

EddyCorrelations::EddyCorrelations(std::size_t layers, double Lx, double Ly, const FrameBlocks& blocks,
                                   const EddyOptions& options)
    : layers_(layers), Lx_(Lx), Ly_(Ly), blocks_(blocks), options_(options) {
  if (!(options.bin_width > 0.0) || !(Lx > 0.0) || !(Ly > 0.0) || layers == 0)
    throw std::invalid_argument("EddyCorrelations: layers, sides and bin width must be positive");
  bins_ = static_cast<std::size_t>(std::floor(0.5 * std::min(Lx, Ly) / options.bin_width));
  block_of_.assign(blocks.edges.back() + 1, 0);
  for (std::size_t b = 0; b < blocks.count(); ++b)
    for (std::size_t f = blocks.owned_begin(b); f < blocks.owned_end(b); ++f) block_of_[f] = b;
  sums_.assign(slots() * layers, empty_sums());
}

EddyCorrelations::Sums EddyCorrelations::empty_sums() const {
  Sums s;
  for (auto& component : s.pair)
    for (auto& direction : component) direction.assign(bins_, 0.0);
  for (auto& direction : s.pair_count) direction.assign(bins_, 0.0);
  return s;
}

void EddyCorrelations::add(std::size_t frame, const EddyFrame& particles) {
  if (frame >= block_of_.size()) throw std::invalid_argument("EddyCorrelations::add: frame beyond the window");
  std::vector<std::vector<std::size_t>> members(layers_);
  for (std::size_t i = 0; i < particles.layer.size(); ++i)
    if (particles.layer[i] < layers_) members[particles.layer[i]].push_back(i);
  const std::size_t slot_b = 1 + block_of_[frame];
  const double w = options_.bin_width, band = options_.strip_half_width;
  const double inv_Lx = 1.0 / Lx_, inv_Ly = 1.0 / Ly_;
  // |separation| in the plane, nearest periodic image.
  const auto separation = [&](std::size_t a, std::size_t b, double& dx, double& dy) {
    dx = particles.x[a].x() - particles.x[b].x();
    dy = particles.x[a].y() - particles.x[b].y();
    dx = std::abs(dx - Lx_ * std::nearbyint(dx * inv_Lx));
    dy = std::abs(dy - Ly_ * std::nearbyint(dy * inv_Ly));
  };
  for (std::size_t l = 0; l < layers_; ++l) {
    Sums s = empty_sums();  // this frame's sums of layer l, added to both slots below
    const std::vector<std::size_t>& in = members[l];
    for (std::size_t p = 0; p < in.size(); ++p) {
      const Eigen::Vector3d& va = particles.v[in[p]];
      for (int c = 0; c < 3; ++c) s.self[c] += va[c] * va[c];
      s.self_count += 1.0;
      for (std::size_t q = p + 1; q < in.size(); ++q) {
        double dx, dy;
        separation(in[p], in[q], dx, dy);
        const Eigen::Vector3d& vb = particles.v[in[q]];
        const double along[2] = {dx, dy}, across[2] = {dy, dx};
        for (std::size_t dir = 0; dir < 2; ++dir) {
          if (!(across[dir] < band)) continue;
          const auto bin = static_cast<std::size_t>(along[dir] / w);
          if (bin >= bins_) continue;
          for (int c = 0; c < 3; ++c) s.pair[c][dir][bin] += va[c] * vb[c];
          s.pair_count[dir][bin] += 1.0;
        }
      }
      if (l + 1 < layers_)
        for (const std::size_t j : members[l + 1]) {
          double dx, dy;
          separation(in[p], j, dx, dy);
          if (!(dx * dx + dy * dy < band * band)) continue;
          for (int c = 0; c < 3; ++c) s.across[c] += va[c] * particles.v[j][c];
          s.across_count += 1.0;
        }
    }
    for (const std::size_t slot : {std::size_t{0}, slot_b}) {
      Sums& t = sums(slot, l);
      for (int c = 0; c < 3; ++c) {
        t.self[c] += s.self[c];
        t.across[c] += s.across[c];
        for (std::size_t dir = 0; dir < 2; ++dir)
          for (std::size_t b = 0; b < bins_; ++b) t.pair[c][dir][b] += s.pair[c][dir][b];
      }
      t.self_count += s.self_count;
      t.across_count += s.across_count;
      for (std::size_t dir = 0; dir < 2; ++dir)
        for (std::size_t b = 0; b < bins_; ++b) t.pair_count[dir][b] += s.pair_count[dir][b];
    }
  }
}

std::size_t EddyCorrelations::contact_bin() const {
  return static_cast<std::size_t>(std::ceil(options_.contact / options_.bin_width - 1e-9));
}

double EddyCorrelations::pairs(std::size_t l, std::size_t dir, std::size_t b) const {
  return sums(0, l).pair_count[dir][b];
}

LayerCorrelation EddyCorrelations::layer(std::size_t l, std::size_t slot) const {
  const Sums& s = sums(slot, l);
  LayerCorrelation out;
  if (!(s.self_count > 1.0)) return out;
  const double w = options_.bin_width;
  const std::size_t first = contact_bin();
  const Sums* above = l + 1 < layers_ ? &sums(slot, l + 1) : nullptr;
  for (int c = 0; c < 3; ++c) {
    const double C0 = s.self[c] / s.self_count;
    out.self[c] = C0;
    if (above && above->self_count > 1.0 && s.across_count > 0.0)
      out.across[c] = s.across[c] / s.across_count / std::sqrt(C0 * above->self[c] / above->self_count);
    for (std::size_t dir = 0; dir < 2; ++dir) {
      std::vector<double>& cc = out.c[c][dir];
      cc.assign(bins_, LayerCorrelation::nan);
      for (std::size_t b = 0; b < bins_; ++b)
        if (s.pair_count[dir][b] > 0.0 && C0 > 0.0) cc[b] = s.pair[c][dir][b] / s.pair_count[dir][b] / C0;
      double xi = 0.0;
      bool zero = false;
      for (std::size_t b = first; b < bins_ && !zero; ++b) {
        if (!std::isfinite(cc[b])) {
          xi = LayerCorrelation::nan;
          break;
        }
        if (cc[b] <= 0.0)
          zero = true;
        else
          xi += w * cc[b];
      }
      out.length[c][dir] = first < bins_ ? xi : LayerCorrelation::nan;
      out.reaches_half_cell[c][dir] = !zero && std::isfinite(xi);
    }
  }
  return out;
}

EddyCorrelations measure_eddies(const LayerSamples& samples, const FrameSeries& x, const FrameSeries& y,
                                const FrameSeries& z, const std::array<FrameSeries, 3>& v,
                                const std::vector<bool>& counted, const MeanFlow& flow, const FrameBlocks& blocks,
                                const EddyOptions& options) {
  const LayerGeometry& geometry = samples.geometry;
  EddyCorrelations eddies(geometry.count, geometry.Lx, geometry.Ly, blocks, options);
  const std::size_t N = static_cast<std::size_t>(x.cols());
  EddyFrame frame;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    // The frame's layer means of v_y and v_z (0 where the layer holds too few particles).
    std::vector<Eigen::Vector3d> layer_mean(geometry.count, Eigen::Vector3d::Zero());
    for (std::size_t l = 0; l < geometry.count; ++l) {
      const LayerMoments& m = samples.frames[k][l].flowing;
      const Eigen::Vector3d u = mean_velocity(m);
      if (has_instantaneous_mean(m.n, u.x())) layer_mean[l] = {0.0, u.y(), u.z()};
    }
    frame.layer.clear();
    frame.x.clear();
    frame.v.clear();
    const auto r = static_cast<Eigen::Index>(k);
    for (std::size_t i = 0; i < N; ++i) {
      if (!counted[i]) continue;
      const auto c = static_cast<Eigen::Index>(i);
      const std::size_t l = geometry.index(z(r, c));
      Eigen::Vector3d fluctuation = Eigen::Vector3d{v[0](r, c), v[1](r, c), v[2](r, c)} - layer_mean[l];
      fluctuation.x() -= flow.instantaneous[k](z(r, c));
      frame.layer.push_back(l);
      frame.x.push_back({x(r, c), y(r, c), z(r, c)});
      frame.v.push_back(fluctuation);
    }
    eddies.add(k, frame);
  }
  return eddies;
}

nlohmann::json layer_eddies_json(const EddyCorrelations& eddies, std::size_t l) {
  const LayerCorrelation whole = eddies.layer(l, 0);
  if (!std::isfinite(whole.self[0])) return nullptr;
  std::vector<LayerCorrelation> blocks;
  for (std::size_t slot = 1; slot < eddies.slots(); ++slot) blocks.push_back(eddies.layer(l, slot));
  const auto block_ci = [&](auto&& value) {
    std::vector<double> values;
    for (const LayerCorrelation& b : blocks) values.push_back(value(b));
    return ci95_of_finite_blocks(values);
  };
  nlohmann::json xi, flags, contact, across, curves;
  std::vector<double> r;
  for (std::size_t b = 0; b < eddies.bins(); ++b) r.push_back(eddies.bin_centre(b));
  curves["r"] = r;
  const std::size_t first = eddies.contact_bin();
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t dir = 0; dir < 2; ++dir) {
      const std::string key = std::string(eddy_components[c]) + "_along_" + eddy_directions[dir];
      xi[key] = estimate(whole.length[c][dir], block_ci([&](const LayerCorrelation& b) { return b.length[c][dir]; }));
      flags[key] = whole.reaches_half_cell[c][dir];
      contact[key] = first < whole.c[c][dir].size() ? finite_or_null(whole.c[c][dir][first]) : nullptr;
      nlohmann::json values = nlohmann::json::array();
      for (const double v : whole.c[c][dir]) values.push_back(finite_or_null(v));
      curves[key] = values;
    }
    if (c == 0)
      for (std::size_t dir = 0; dir < 2; ++dir) {
        std::vector<double> counts;
        for (std::size_t b = 0; b < eddies.bins(); ++b) counts.push_back(eddies.pairs(l, dir, b));
        curves[std::string("pairs_along_") + eddy_directions[dir]] = counts;
      }
    across[eddy_components[c]] =
        estimate(whole.across[c], block_ci([&](const LayerCorrelation& b) { return b.across[c]; }));
  }
  return {{"xi", xi},
          {"reaches_half_cell", flags},
          {"c_at_contact", contact},
          {"across_to_layer_above", across},
          {"fluctuation_variance",
           {{"xx", finite_or_null(whole.self[0])}, {"yy", finite_or_null(whole.self[1])},
            {"zz", finite_or_null(whole.self[2])}}},
          {"half_cell", eddies.half_side()},
          {"correlation", curves}};
}

}  // namespace granular_analysis
