#include "granular_sim/neighbours.hpp"

#include "granular_sim/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace granular {

namespace {
std::size_t wrap_index(long i, long n) { return static_cast<std::size_t>(((i % n) + n) % n); }
}  // namespace

bool NeighbourList::needs_rebuild() const {
  if (start_.empty()) return true;
  return 2.0 * std::sqrt(max_disp_sq_) + affine_strain_ * max_cutoff_ > skin;
}

void NeighbourList::build(const Particles& p, const Cell& cell) {
  const std::size_t n = p.n;
  const double r_max = n ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  max_cutoff_ = 2.0 * r_max + skin;

  // Cell grid: cells at least one cutoff wide; the Lees-Edwards rows need 4 distinct x cells and
  // every other direction 3, otherwise fall back to all pairs.
  std::array<long, 3> nc{};
  for (int d = 0; d < 3; ++d) nc[d] = static_cast<long>(std::floor(cell.L[d] / max_cutoff_));
  const bool use_cells = nc[0] >= 4 && nc[1] >= 3 && nc[2] >= 3;

  const auto chunks = static_cast<std::size_t>(std::max(threads, 1));
  chunk_j_.resize(chunks);
  chunk_candidates_.resize(chunks);
  new_start_.assign(n + 1, 0);

  auto consider = [&](std::vector<std::uint32_t>& out, std::size_t i, std::size_t j) {
    double dx, dy, dz;
    cell.separation(&p.x[3 * i], &p.x[3 * j], dx, dy, dz);
    const double rc = p.radius[i] + p.radius[j] + skin;
    if (dx * dx + dy * dy + dz * dz < rc * rc) out.push_back(static_cast<std::uint32_t>(j));
  };

  std::array<double, 3> cs{};
  long k_shift = 0;
  if (use_cells) {
    const std::size_t ncell = static_cast<std::size_t>(nc[0] * nc[1] * nc[2]);
    for (int d = 0; d < 3; ++d) cs[d] = cell.L[d] / static_cast<double>(nc[d]);
    cell_index_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::array<long, 3> c{};
      for (int d = 0; d < 3; ++d) c[d] = std::clamp(static_cast<long>(p.x[3 * i + d] / cs[d]), 0L, nc[d] - 1);
      cell_index_[i] = static_cast<std::uint32_t>((c[2] * nc[1] + c[1]) * nc[0] + c[0]);
    }
    cell_start_.assign(ncell + 1, 0);
    cell_members_.resize(n);
    for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_index_[i] + 1];
    for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_members_[cell_fill_[cell_index_[i]]++] = static_cast<std::uint32_t>(i);
    k_shift = static_cast<long>(std::floor(cell.offset / cs[0]));
  }

  // Candidates of each i, in chunks of consecutive i; each chunk fills its own list.
  for_chunk_ranges(n, static_cast<int>(chunks), [&](int chunk, std::size_t i_begin, std::size_t i_end) {
    std::vector<std::uint32_t>& out = chunk_j_[static_cast<std::size_t>(chunk)];
    std::vector<std::uint32_t>& candidates = chunk_candidates_[static_cast<std::size_t>(chunk)];
    out.clear();
    for (std::size_t i = i_begin; i < i_end; ++i) {
      candidates.clear();
      if (use_cells) {
        const std::size_t ci = cell_index_[i];
        const long ix = static_cast<long>(ci % static_cast<std::size_t>(nc[0]));
        const long iy = static_cast<long>((ci / static_cast<std::size_t>(nc[0])) % static_cast<std::size_t>(nc[1]));
        const long iz = static_cast<long>(ci / static_cast<std::size_t>(nc[0] * nc[1]));
        for (long dz = -1; dz <= 1; ++dz) {
          const long jz_raw = iz + dz;
          if (!cell.periodic_z && (jz_raw < 0 || jz_raw >= nc[2])) continue;
          // x cells of the neighbouring row, shifted where the row is a Lees-Edwards image.
          long x_first = ix - 1, x_last = ix + 1;
          if (jz_raw >= nc[2]) {
            x_first = ix - k_shift - 2;
            x_last = ix - k_shift + 1;
          } else if (jz_raw < 0) {
            x_first = ix + k_shift - 1;
            x_last = ix + k_shift + 2;
          }
          const std::size_t jz = wrap_index(jz_raw, nc[2]);
          for (long dy = -1; dy <= 1; ++dy) {
            const std::size_t jy = wrap_index(iy + dy, nc[1]);
            for (long jx_raw = x_first; jx_raw <= x_last; ++jx_raw) {
              const std::size_t jx = wrap_index(jx_raw, nc[0]);
              const std::size_t cj =
                  (jz * static_cast<std::size_t>(nc[1]) + jy) * static_cast<std::size_t>(nc[0]) + jx;
              for (std::size_t m = cell_start_[cj]; m < cell_start_[cj + 1]; ++m) {
                const std::size_t j = cell_members_[m];
                if (j > i) consider(candidates, i, j);
              }
            }
          }
        }
        std::sort(candidates.begin(), candidates.end());
      } else {
        for (std::size_t j = i + 1; j < n; ++j) consider(candidates, i, j);
      }
      out.insert(out.end(), candidates.begin(), candidates.end());
      new_start_[i + 1] = static_cast<std::uint32_t>(candidates.size());
    }
  });
  for (std::size_t i = 0; i < n; ++i) new_start_[i + 1] += new_start_[i];
  new_j_.resize(new_start_[n]);
  new_xi_.resize(3 * new_j_.size());

  // Concatenate the chunks and carry the springs over: both lists are sorted by j within each i,
  // so a merge finds them.
  const bool carry = !start_.empty();
  for_chunk_ranges(n, static_cast<int>(chunks), [&](int chunk, std::size_t i0, std::size_t i1) {
    const std::vector<std::uint32_t>& in = chunk_j_[static_cast<std::size_t>(chunk)];
    std::copy(in.begin(), in.end(), new_j_.begin() + static_cast<std::ptrdiff_t>(new_start_[i0]));
    std::fill(new_xi_.begin() + 3 * static_cast<std::ptrdiff_t>(new_start_[i0]),
              new_xi_.begin() + 3 * static_cast<std::ptrdiff_t>(new_start_[i1]), 0.0);
    if (!carry) return;
    for (std::size_t i = i0; i < i1; ++i) {
      std::size_t a = start_[i];
      const std::size_t a_end = start_[i + 1];
      for (std::size_t b = new_start_[i]; b < new_start_[i + 1] && a < a_end; ++b) {
        while (a < a_end && j_[a] < new_j_[b]) ++a;
        if (a < a_end && j_[a] == new_j_[b]) {
          for (int c = 0; c < 3; ++c) new_xi_[3 * b + c] = xi_[3 * a + c];
        }
      }
    }
  });
  std::swap(start_, new_start_);
  std::swap(j_, new_j_);
  std::swap(xi_, new_xi_);
  disp_.assign(3 * n, 0.0);
  max_disp_sq_ = 0.0;
  affine_strain_ = 0.0;
  ++builds_;
  derive_entry_data();
}

void NeighbourList::permute(const std::vector<std::uint32_t>& new_of_old) {
  const std::size_t n = new_of_old.size();
  if (!disp_.empty()) {
    new_xi_.resize(disp_.size());
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) new_xi_[3 * new_of_old[i] + d] = disp_[3 * i + d];
    std::swap(disp_, new_xi_);
  }
  if (start_.empty()) return;
  // Counting sort of the entries by their new first index, then by the second within it.
  new_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = start_[i]; k < start_[i + 1]; ++k)
      ++new_start_[std::min(new_of_old[i], new_of_old[j_[k]]) + 1];
  for (std::size_t i = 0; i < n; ++i) new_start_[i + 1] += new_start_[i];
  cell_fill_.assign(new_start_.begin(), new_start_.end() - 1);
  new_j_.resize(j_.size());
  new_xi_.resize(xi_.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = start_[i]; k < start_[i + 1]; ++k) {
      const std::uint32_t a = new_of_old[i], b = new_of_old[j_[k]];
      const double sign = a < b ? 1.0 : -1.0;  // the spring of (j, i) is minus that of (i, j)
      const std::size_t slot = cell_fill_[std::min(a, b)]++;
      new_j_[slot] = std::max(a, b);
      for (int c = 0; c < 3; ++c) new_xi_[3 * slot + c] = sign * xi_[3 * k + c];
    }
  // Each particle has a handful of entries: insertion sort by j, springs alongside.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = new_start_[i] + 1; k < new_start_[i + 1]; ++k)
      for (std::size_t m = k; m > new_start_[i] && new_j_[m - 1] > new_j_[m]; --m) {
        std::swap(new_j_[m - 1], new_j_[m]);
        for (int c = 0; c < 3; ++c) std::swap(new_xi_[3 * (m - 1) + c], new_xi_[3 * m + c]);
      }
  std::swap(start_, new_start_);
  std::swap(j_, new_j_);
  std::swap(xi_, new_xi_);
  derive_entry_data();
}

void NeighbourList::derive_entry_data() {
  const std::size_t n = start_.empty() ? 0 : start_.size() - 1;
  owner_.resize(j_.size());
  touch_.resize(j_.size());
  for (std::size_t i = 0; i < n; ++i)
    std::fill(owner_.begin() + start_[i], owner_.begin() + start_[i + 1], static_cast<std::uint32_t>(i));
  for (std::size_t k = 0; k < j_.size(); ++k)
    touch_[k] = xi_[3 * k] != 0.0 || xi_[3 * k + 1] != 0.0 || xi_[3 * k + 2] != 0.0;
}

NeighbourList::State NeighbourList::state() const {
  return State{start_, j_, xi_, disp_, affine_strain_, max_cutoff_, builds_};
}

void NeighbourList::restore(State s) {
  start_ = std::move(s.start);
  j_ = std::move(s.j);
  xi_ = std::move(s.xi);
  disp_ = std::move(s.disp);
  affine_strain_ = s.affine_strain;
  max_cutoff_ = s.max_cutoff;
  builds_ = s.builds;
  derive_entry_data();
  max_disp_sq_ = 0.0;
  for (std::size_t i = 0; 3 * i + 2 < disp_.size(); ++i)
    max_disp_sq_ = std::max(max_disp_sq_, disp_[3 * i] * disp_[3 * i] + disp_[3 * i + 1] * disp_[3 * i + 1] +
                                              disp_[3 * i + 2] * disp_[3 * i + 2]);
}

}  // namespace granular
