#pragma once
// The gap test of the force loop (pass 1 of System::pair_forces) in variants for different
// CPUs, compiled into the one binary and chosen at run time.
//
//   generic  the loop the compiler vectorises for the build's -march (no intrinsics)
//   fma128   two entries at a time in 128-bit registers, FMA; flags through a table
//   avx2     four entries at a time in 256-bit registers from two 4x4 transposes, FMA; flags
//            with BMI2 pext/pdep
//   avx2lut  as avx2, the flags through the table of fma128 (pext/pdep are microcoded on AMD
//            family 23)
//   avx512   eight entries at a time in 512-bit registers (rows of four inserted in pairs and
//            permuted to columns), FMA; the touching entries listed with one compress
//
// fma128, avx2, avx2lut and avx512 do the same operations in the same order on every entry, so they
// give the same gaps, flags and contacts to the bit: the choice among them changes the speed,
// never the trajectory (sim/tests/test_force_kernel.cpp). generic is the compiler's own rounding
// of the same formula and may differ in the last bit of a gap.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace granular {

enum class GapKernel { generic, fma128, avx2, avx2lut, avx512 };
inline constexpr std::array<GapKernel, 5> all_gap_kernels = {GapKernel::generic, GapKernel::fma128, GapKernel::avx2,
                                                             GapKernel::avx2lut, GapKernel::avx512};

std::string_view kernel_name(GapKernel k);
// "generic", "fma128", "avx2", "avx2lut", "avx512"; nullopt for anything else ("auto" is the caller's).
std::optional<GapKernel> parse_kernel(std::string_view name);

// What the CPU can run (cpuid through the compiler's builtins).
struct CpuInfo {
  std::string vendor;  // "amd", "intel", or "other"
  int family = 0, model = 0;
  bool avx2 = false, fma = false, bmi2 = false;
  bool avx512 = false;  // AVX-512 F, VL and BW
};
CpuInfo cpu_info();
bool kernel_supported(GapKernel k, const CpuInfo& cpu);
// The kernels the automatic choice measures: the FMA ones the CPU supports (they agree to the
// bit), or generic alone on a CPU without FMA.
std::vector<GapKernel> auto_candidates(const CpuInfo& cpu);
// Without a measurement: avx2 where the CPU has it, else fma128, else generic.
GapKernel default_gap_kernel();
// The rule of the automatic choice: the candidate with the shortest time (the first on a tie).
GapKernel fastest(std::span<const GapKernel> candidates, std::span<const double> seconds);

// The data of the gap test: packed rows (x, y, z, R) per particle and the list's entries.
struct GapInput {
  const double* packed = nullptr;
  const std::uint32_t* owner = nullptr;
  const std::uint32_t* neighbour = nullptr;
  double Lx = 0, Ly = 0, Lz = 0, inv_Lx = 0, inv_Ly = 0, half_Lz = 0, offset = 0, z_images = 0;
};
// Minimum-image separation a - b of two positions (x, y, z) and the z image shift s of b, as
// Cell::separation in a branch-free form: the gap test's formula (generic kernel and leftover
// entries), which System::pair_forces writes out for its contact law in the same operations, so
// that the two agree on every pair to the bit.
inline double min_image_separation(const GapInput& c, const double* a, const double* b, double& dx, double& dy,
                                   double& dz) {
  dz = a[2] - b[2];
  const double s = c.z_images * (static_cast<double>(dz > c.half_Lz) - static_cast<double>(dz < -c.half_Lz));
  dz -= s * c.Lz;
  dx = a[0] - b[0] - s * c.offset;
  dx -= c.Lx * std::nearbyint(dx * c.inv_Lx);
  dy = a[1] - b[1];
  dy -= c.Ly * std::nearbyint(dy * c.inv_Ly);
  return s;
}
// What it changes: the touching flags, the springs of pairs that separated (cleared, their
// squared length summed in released_sq), and the list of touching entries.
struct GapState {
  std::uint8_t* touch = nullptr;
  double* springs = nullptr;
  std::uint32_t* contact_k = nullptr;
  std::size_t contacts = 0;
  double released_sq = 0.0;
};
// Tests entries [k_begin, k_end): the vector kernels in groups of four, generic in blocks of 256,
// the entries left over one by one (the same for every kernel).
void gap_pass(GapKernel kernel, const GapInput& in, std::size_t k_begin, std::size_t k_end, GapState& st);

}  // namespace granular
