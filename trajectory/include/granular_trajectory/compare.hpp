#pragma once
// Bit-for-bit comparison of two trajectory files (granular-trajectory-compare, ctest/): the
// tests that resume a killed run compare its trajectory with an uninterrupted one's. Unlike
// `h5diff`, whose exit code is 0 for objects it calls "not comparable" (other shapes, other
// frame counts), every difference counts: the same datasets and attributes under the compared
// groups, the same types, the same shapes and the same bytes.
#include <filesystem>
#include <string>
#include <vector>

namespace granular::h5md {

// The first difference between `a` and `b` under `groups` (e.g. "/particles", "/observables"),
// or "" when they are the same. Throws InputError when a file cannot be read.
std::string first_difference(const std::filesystem::path& a, const std::filesystem::path& b,
                             const std::vector<std::string>& groups);

// Drops the last frame of every dataset that grows with the frames (the mutation of the tests:
// a resumed trajectory that lost a frame must not compare equal).
void drop_last_frame(const std::filesystem::path& file);

}  // namespace granular::h5md
