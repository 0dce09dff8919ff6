#pragma once
// Work split into a fixed number of chunks, run on OpenMP threads. Results depend only on the
// number of chunks (each chunk is one fixed piece of work with its own partial sums, combined in
// chunk order), not on how many threads the runtime actually grants.
#include <cstddef>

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

}  // namespace granular
