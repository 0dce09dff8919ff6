#pragma once
// Work split into a fixed number of chunks, run on OpenMP threads. Results depend only on the
// number of chunks (each chunk is one fixed piece of work with its own partial sums, combined in
// chunk order), not on how many threads the runtime actually grants.
#include <cstddef>
#include <span>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granular {

template <class F>
void for_chunks(int chunks, F&& fn) {
  if (chunks <= 1) {
    fn(0);
    return;
  }
#ifdef _OPENMP
#pragma omp parallel num_threads(chunks)
  {
    const int nt = omp_get_num_threads();
    for (int c = omp_get_thread_num(); c < chunks; c += nt) fn(c);
  }
#else
  for (int c = 0; c < chunks; ++c) fn(c);
#endif
}

// Bounds of chunk c of `chunks` equal pieces of [0, n).
inline std::size_t chunk_begin(std::size_t n, int c, int chunks) {
  return n * static_cast<std::size_t>(c) / static_cast<std::size_t>(chunks);
}

// fn(c, begin, end) for the `chunks` equal pieces [begin, end) of [0, n), as for_chunks.
template <class F>
void for_chunk_ranges(std::size_t n, int chunks, F&& fn) {
  for_chunks(chunks, [&](int c) { fn(c, chunk_begin(n, c, chunks), chunk_begin(n, c + 1, chunks)); });
}

// Processors this process may run on (the affinity mask; 1 without OpenMP).
inline int available_cores() {
#ifdef _OPENMP
  return omp_get_num_procs();
#else
  return 1;
#endif
}

// The rule of `--threads auto`, from the least time of a step per count (counts ascending):
// the first count, unless a larger one is at least `gain` times faster than the best before it,
// so that a count within the timing noise of a smaller one does not win.
inline constexpr double auto_threads_gain = 1.1;
inline std::size_t pick_threads(std::span<const double> seconds, double gain = auto_threads_gain) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < seconds.size(); ++c)
    if (seconds[c] * gain <= seconds[best]) best = c;
  return best;
}

}  // namespace granular
