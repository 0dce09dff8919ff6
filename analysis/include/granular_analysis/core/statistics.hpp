#pragma once
// Block statistics over the frames of a measuring window. Successive frames, and MSDs at
// neighbouring lags or from overlapping time origins, are correlated; contiguous
// non-overlapping blocks are nearly independent once they are longer than the correlation
// time, so the spread of per-block estimates gives an honest confidence interval.
#include <cstddef>
#include <span>
#include <vector>

namespace granular_analysis {

// Two-sided 95% quantile of Student's t distribution, t_{dof, 0.975}.
double student_t_975(std::size_t dof);

// B contiguous blocks of the frames 0..F-1. Block b spans the frames edges[b]..edges[b+1]:
// neighbouring blocks share their boundary frame, so the time intervals lying inside
// different blocks never overlap and each block covers (F-1)/B frame intervals.
struct FrameBlocks {
  std::vector<std::size_t> edges;  // B + 1 frame indices, edges.front() = 0, edges.back() = F-1

  std::size_t count() const { return edges.size() - 1; }
  // Frames attributed to block b for frame averages: [edges[b], edges[b+1]), the last block
  // also owns the final frame, so every frame counts once.
  std::size_t owned_begin(std::size_t b) const { return edges[b]; }
  std::size_t owned_end(std::size_t b) const {
    return b + 1 == count() ? edges[b + 1] + 1 : edges[b + 1];
  }
  // Per frame, the block in which an interval starting there lies (its pairs count for that
  // block when they end by edges[b + 1]); the last frame in the last block.
  std::vector<std::size_t> interval_blocks() const;
};

// Requires 2 <= blocks <= frames - 1.
FrameBlocks split_frames(std::size_t frames, std::size_t blocks);

double mean(std::span<const double> values);
// Sample standard deviation (n - 1 in the denominator).
double standard_deviation(std::span<const double> values);

// Half-width of the 95% interval of the mean of B independent block estimates:
// t_{B-1, 0.975} * sd / sqrt(B).
double ci95_of_blocks(std::span<const double> block_values);
// The same, NaN unless there are 2 blocks or more and every one has a finite value.
double ci95_of_finite_blocks(std::span<const double> block_values);

// Per-block means of a per-frame series.
std::vector<double> block_means(std::span<const double> per_frame, const FrameBlocks& blocks);

}  // namespace granular_analysis
