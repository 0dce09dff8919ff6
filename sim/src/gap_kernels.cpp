#include "granular_sim/gap_kernels.hpp"

#include <cpuid.h>
#include <immintrin.h>

#include <cmath>
#include <cstring>

namespace granular {

std::string_view kernel_name(GapKernel k) {
  switch (k) {
    case GapKernel::generic: return "generic";
    case GapKernel::fma128: return "fma128";
    case GapKernel::avx2: return "avx2";
    case GapKernel::avx2lut: return "avx2lut";
    case GapKernel::avx512: return "avx512";
  }
  return "generic";
}

std::optional<GapKernel> parse_kernel(std::string_view name) {
  for (GapKernel k : all_gap_kernels)
    if (name == kernel_name(k)) return k;
  return std::nullopt;
}

CpuInfo cpu_info() {
  CpuInfo c;
  __builtin_cpu_init();
  c.avx2 = __builtin_cpu_supports("avx2");
  c.fma = __builtin_cpu_supports("fma");
  c.bmi2 = __builtin_cpu_supports("bmi2");
  c.avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512bw");
  unsigned a = 0, b = 0, cc = 0, d = 0;
  if (__get_cpuid(0, &a, &b, &cc, &d)) {
    char vendor[13] = {};
    std::memcpy(vendor, &b, 4);
    std::memcpy(vendor + 4, &d, 4);
    std::memcpy(vendor + 8, &cc, 4);
    const std::string v(vendor);
    c.vendor = v == "AuthenticAMD" ? "amd" : v == "GenuineIntel" ? "intel" : "other";
  }
  if (__get_cpuid(1, &a, &b, &cc, &d)) {
    const int base_family = static_cast<int>((a >> 8) & 0xF), base_model = static_cast<int>((a >> 4) & 0xF);
    c.family = base_family == 0xF ? base_family + static_cast<int>((a >> 20) & 0xFF) : base_family;
    c.model = (base_family == 0x6 || base_family == 0xF) ? base_model + (static_cast<int>((a >> 16) & 0xF) << 4)
                                                         : base_model;
  }
  return c;
}

bool kernel_supported(GapKernel k, const CpuInfo& cpu) {
  switch (k) {
    case GapKernel::generic: return true;
    case GapKernel::fma128: return cpu.fma;
    case GapKernel::avx2: return cpu.avx2 && cpu.fma && cpu.bmi2;
    case GapKernel::avx2lut: return cpu.avx2 && cpu.fma;
    case GapKernel::avx512: return cpu.avx512 && cpu.avx2 && cpu.fma && cpu.bmi2;
  }
  return false;
}

std::vector<GapKernel> auto_candidates(const CpuInfo& cpu) {
  std::vector<GapKernel> out;
  for (GapKernel k : {GapKernel::avx2, GapKernel::avx2lut, GapKernel::fma128, GapKernel::avx512})
    if (kernel_supported(k, cpu)) out.push_back(k);
  if (out.empty()) out.push_back(GapKernel::generic);
  return out;
}

GapKernel default_gap_kernel() {
  static const GapKernel k = auto_candidates(cpu_info()).front();
  return k;
}

GapKernel fastest(std::span<const GapKernel> candidates, std::span<const double> seconds) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < candidates.size() && c < seconds.size(); ++c)
    if (seconds[c] < seconds[best]) best = c;
  return candidates.empty() ? GapKernel::generic : candidates[best];
}

namespace {

// A pair that separated loses its history: its spring's squared length is summed and cleared.
inline void release(GapState& st, std::size_t k) {
  double* xi = st.springs + 3 * k;
  st.released_sq += xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
  xi[0] = xi[1] = xi[2] = 0.0;
}

// The four touching flags of a group as one word (byte l = bit l of `now`), and back.
constexpr std::uint32_t flag_word(unsigned now) {
  std::uint32_t w = 0;
  for (unsigned l = 0; l < 4; ++l) w |= ((now >> l) & 1u) << (8 * l);
  return w;
}
constexpr std::uint32_t flag_table[16] = {flag_word(0),  flag_word(1),  flag_word(2),  flag_word(3),
                                          flag_word(4),  flag_word(5),  flag_word(6),  flag_word(7),
                                          flag_word(8),  flag_word(9),  flag_word(10), flag_word(11),
                                          flag_word(12), flag_word(13), flag_word(14), flag_word(15)};
inline unsigned flag_bits(std::uint32_t w) { return (w & 1u) | ((w >> 7) & 2u) | ((w >> 14) & 4u) | ((w >> 21) & 8u); }

// The bookkeeping of a group of four entries from its four-bit mask `now`; `before` and `flags`
// as the kernel computes them (pext/pdep or the table).
inline void finish_group(GapState& st, std::size_t ke, unsigned now, unsigned separated, std::uint32_t flags) {
  if (separated) [[unlikely]] {
    for (unsigned bits = separated; bits; bits &= bits - 1) release(st, ke + static_cast<unsigned>(__builtin_ctz(bits)));
  }
  std::memcpy(st.touch + ke, &flags, 4);
  for (unsigned l = 0; l < 4; ++l) {
    st.contact_k[st.contacts] = static_cast<std::uint32_t>(ke + l);
    st.contacts += (now >> l) & 1u;
  }
}

// r^2 - (R_i + R_j)^2 of entry k with the minimum-image separation: the generic kernel's
// formula, and every kernel's for the entries left over.
inline double gap_of(const GapInput& in, std::size_t k) {
  const double* __restrict P = in.packed;
  const std::size_t i = in.owner[k], j = in.neighbour[k];
  double dx, dy, dz;
  min_image_separation(in, P + 4 * i, P + 4 * j, dx, dy, dz);
  const double R_sum = P[4 * i + 3] + P[4 * j + 3];
  return dx * dx + dy * dy + dz * dz - R_sum * R_sum;
}

// Entry k touches now (t = 1) or not: listed if it does, released if it touched before.
inline void set_touching(GapState& st, std::size_t k, std::uint8_t t) {
  st.contact_k[st.contacts] = static_cast<std::uint32_t>(k);
  st.contacts += t;
  if (st.touch[k] > t) release(st, k);  // one rarely taken branch
  st.touch[k] = t;
}

std::size_t pass_generic(const GapInput& in, std::size_t k_begin, std::size_t k_end, GapState& st) {
  constexpr std::size_t block = 256;
  double gap[block];
  std::size_t ke = k_begin;
  for (; ke + block <= k_end; ke += block) {
#pragma omp simd
    for (std::size_t q = 0; q < block; ++q) gap[q] = gap_of(in, ke + q);
    for (std::size_t q = 0; q < block; ++q) set_touching(st, ke + q, gap[q] < 0.0);
  }
  return ke;
}

// ---- 256-bit: rows of four particles transposed to columns ------------------------------------

__attribute__((target("avx2,fma"))) inline void transpose4(__m256d a, __m256d b, __m256d c, __m256d d, __m256d& X,
                                                           __m256d& Y, __m256d& Z, __m256d& W) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
  X = _mm256_permute2f128_pd(t0, t2, 0x20);
  Y = _mm256_permute2f128_pd(t1, t3, 0x20);
  Z = _mm256_permute2f128_pd(t0, t2, 0x31);
  W = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// The gaps of four entries, lane l = entry ke + l: the sign mask (bit l set where they touch).
__attribute__((target("avx2,fma"))) inline unsigned touching4(const GapInput& in, std::size_t ke) {
  const double* __restrict P = in.packed;
  const std::uint32_t* o = in.owner + ke;
  const std::uint32_t* n = in.neighbour + ke;
  const __m256d vLx = _mm256_set1_pd(in.Lx), vLy = _mm256_set1_pd(in.Ly), vLz = _mm256_set1_pd(in.Lz);
  const __m256d v_inv_Lx = _mm256_set1_pd(in.inv_Lx), v_inv_Ly = _mm256_set1_pd(in.inv_Ly);
  const __m256d v_half_Lz = _mm256_set1_pd(in.half_Lz), v_minus_half_Lz = _mm256_set1_pd(-in.half_Lz);
  const __m256d v_offset = _mm256_set1_pd(in.offset), v_z_images = _mm256_set1_pd(in.z_images);
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  constexpr int nearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  __m256d xi, yi, zi, Ri, xj, yj, zj, Rj;
  transpose4(_mm256_loadu_pd(P + 4 * o[0]), _mm256_loadu_pd(P + 4 * o[1]), _mm256_loadu_pd(P + 4 * o[2]),
             _mm256_loadu_pd(P + 4 * o[3]), xi, yi, zi, Ri);
  transpose4(_mm256_loadu_pd(P + 4 * n[0]), _mm256_loadu_pd(P + 4 * n[1]), _mm256_loadu_pd(P + 4 * n[2]),
             _mm256_loadu_pd(P + 4 * n[3]), xj, yj, zj, Rj);
  __m256d dz = _mm256_sub_pd(zi, zj);
  const __m256d above = _mm256_and_pd(_mm256_cmp_pd(dz, v_half_Lz, _CMP_GT_OQ), one);
  const __m256d below = _mm256_and_pd(_mm256_cmp_pd(dz, v_minus_half_Lz, _CMP_LT_OQ), one);
  const __m256d shift = _mm256_mul_pd(v_z_images, _mm256_sub_pd(above, below));
  dz = _mm256_fnmadd_pd(shift, vLz, dz);
  __m256d dx = _mm256_fnmadd_pd(shift, v_offset, _mm256_sub_pd(xi, xj));
  dx = _mm256_fnmadd_pd(vLx, _mm256_round_pd(_mm256_mul_pd(dx, v_inv_Lx), nearest), dx);
  __m256d dy = _mm256_sub_pd(yi, yj);
  dy = _mm256_fnmadd_pd(vLy, _mm256_round_pd(_mm256_mul_pd(dy, v_inv_Ly), nearest), dy);
  const __m256d R_sum = _mm256_add_pd(Ri, Rj);
  const __m256d gap =
      _mm256_fmadd_pd(dx, dx, _mm256_fmadd_pd(dy, dy, _mm256_fmsub_pd(dz, dz, _mm256_mul_pd(R_sum, R_sum))));
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(gap, zero, _CMP_LT_OQ)));
}

__attribute__((target("avx2,fma,bmi2"))) std::size_t pass_avx2(const GapInput& in, std::size_t k_begin,
                                                               std::size_t k_end, GapState& st) {
  std::size_t ke = k_begin;
  for (; ke + 4 <= k_end; ke += 4) {
    const unsigned now = touching4(in, ke);
    std::uint32_t before;
    std::memcpy(&before, st.touch + ke, 4);
    const unsigned separated = _pext_u32(before, 0x01010101u) & ~now;
    finish_group(st, ke, now, separated, _pdep_u32(now, 0x01010101u));
  }
  return ke;
}

__attribute__((target("avx2,fma"))) std::size_t pass_avx2lut(const GapInput& in, std::size_t k_begin,
                                                              std::size_t k_end, GapState& st) {
  std::size_t ke = k_begin;
  for (; ke + 4 <= k_end; ke += 4) {
    const unsigned now = touching4(in, ke);
    std::uint32_t before;
    std::memcpy(&before, st.touch + ke, 4);
    finish_group(st, ke, now, flag_bits(before) & ~now, flag_table[now]);
  }
  return ke;
}

// ---- 512-bit: eight entries, the same operations lane by lane ---------------------------------

#define GRANULAR_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx2,fma,bmi2")))

// Rows r_l = (x, y, z, R) of eight particles to the columns X, Y, Z, W (lane l = row l): the
// rows in pairs (l, l + 4) of one register, unpacked within 128-bit lanes, then permuted.
GRANULAR_AVX512 inline void transpose8(const double* P, const std::uint32_t* idx, __m512d& X, __m512d& Y, __m512d& Z,
                                       __m512d& W) {
  // The masked forms with all lanes set: GCC 12's unmasked ones pass an undefined vector and warn.
  const __m512d z = _mm512_setzero_pd();
  constexpr __mmask8 all = 0xff;
  __m512d a[4];
  for (int l = 0; l < 4; ++l)
    a[l] = _mm512_mask_insertf64x4(z, all, _mm512_mask_insertf64x4(z, all, z, _mm256_loadu_pd(P + 4 * idx[l]), 0),
                                   _mm256_loadu_pd(P + 4 * idx[l + 4]), 1);
  // t0 = (x0 x1 z0 z1 x4 x5 z4 z5), t1 = (y0 y1 R0 R1 ...), t2, t3 the same for rows 2, 3, 6, 7.
  const __m512d t0 = _mm512_mask_unpacklo_pd(z, all, a[0], a[1]), t1 = _mm512_mask_unpackhi_pd(z, all, a[0], a[1]);
  const __m512d t2 = _mm512_mask_unpacklo_pd(z, all, a[2], a[3]), t3 = _mm512_mask_unpackhi_pd(z, all, a[2], a[3]);
  // Index 8 + q picks element q of the second operand.
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  X = _mm512_permutex2var_pd(t0, lo, t2);
  Z = _mm512_permutex2var_pd(t0, hi, t2);
  Y = _mm512_permutex2var_pd(t1, lo, t3);
  W = _mm512_permutex2var_pd(t1, hi, t3);
}

// The gaps of eight entries, lane l = entry ke + l: bit l set where they touch. The lanes run
// in the order rows 0-3 then 4-7 of transpose8, which is entry order.
GRANULAR_AVX512 inline unsigned touching8(const GapInput& in, std::size_t ke) {
  const __m512d vLx = _mm512_set1_pd(in.Lx), vLy = _mm512_set1_pd(in.Ly), vLz = _mm512_set1_pd(in.Lz);
  const __m512d v_inv_Lx = _mm512_set1_pd(in.inv_Lx), v_inv_Ly = _mm512_set1_pd(in.inv_Ly);
  const __m512d v_half_Lz = _mm512_set1_pd(in.half_Lz), v_minus_half_Lz = _mm512_set1_pd(-in.half_Lz);
  const __m512d v_offset = _mm512_set1_pd(in.offset), v_z_images = _mm512_set1_pd(in.z_images);
  const __m512d one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  constexpr int nearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  constexpr __mmask8 all = 0xff;  // masked forms, as in transpose8
  __m512d xi, yi, zi, Ri, xj, yj, zj, Rj;
  transpose8(in.packed, in.owner + ke, xi, yi, zi, Ri);
  transpose8(in.packed, in.neighbour + ke, xj, yj, zj, Rj);
  __m512d dz = _mm512_sub_pd(zi, zj);
  const __m512d above = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(dz, v_half_Lz, _CMP_GT_OQ), one);
  const __m512d below = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(dz, v_minus_half_Lz, _CMP_LT_OQ), one);
  const __m512d shift = _mm512_mul_pd(v_z_images, _mm512_sub_pd(above, below));
  dz = _mm512_fnmadd_pd(shift, vLz, dz);
  __m512d dx = _mm512_fnmadd_pd(shift, v_offset, _mm512_sub_pd(xi, xj));
  dx = _mm512_fnmadd_pd(vLx, _mm512_mask_roundscale_pd(zero, all, _mm512_mul_pd(dx, v_inv_Lx), nearest), dx);
  __m512d dy = _mm512_sub_pd(yi, yj);
  dy = _mm512_fnmadd_pd(vLy, _mm512_mask_roundscale_pd(zero, all, _mm512_mul_pd(dy, v_inv_Ly), nearest), dy);
  const __m512d R_sum = _mm512_add_pd(Ri, Rj);
  const __m512d gap =
      _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_fmsub_pd(dz, dz, _mm512_mul_pd(R_sum, R_sum))));
  return static_cast<unsigned>(_mm512_cmp_pd_mask(gap, zero, _CMP_LT_OQ));
}

GRANULAR_AVX512 std::size_t pass_avx512(const GapInput& in, std::size_t k_begin, std::size_t k_end, GapState& st) {
  std::size_t ke = k_begin;
  const __m256i step = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (; ke + 8 <= k_end; ke += 8) {
    const unsigned now = touching8(in, ke);
    std::uint64_t before;
    std::memcpy(&before, st.touch + ke, 8);
    const unsigned separated = static_cast<unsigned>(_pext_u64(before, 0x0101010101010101ull)) & ~now;
    if (separated) [[unlikely]] {
      for (unsigned bits = separated; bits; bits &= bits - 1) release(st, ke + static_cast<unsigned>(__builtin_ctz(bits)));
    }
    const std::uint64_t flags = _pdep_u64(now, 0x0101010101010101ull);
    std::memcpy(st.touch + ke, &flags, 8);
    // The touching entries, in order, at the end of the list (eight lanes are written; the list
    // has room: at most ke - k_begin entries precede them and ke + 8 <= k_end).
    const __m256i entries = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(ke)), step);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(st.contact_k + st.contacts),
                        _mm256_maskz_compress_epi32(static_cast<__mmask8>(now), entries));
    st.contacts += static_cast<std::size_t>(__builtin_popcount(now));
  }
  return ke;
}

// ---- 128-bit: two entries per register, the same operations lane by lane --------------------

__attribute__((target("fma,sse4.1"))) inline unsigned touching2(const GapInput& in, std::size_t ka) {
  const double* __restrict P = in.packed;
  const std::size_t ia = in.owner[ka], ib = in.owner[ka + 1], ja = in.neighbour[ka], jb = in.neighbour[ka + 1];
  const __m128d vLx = _mm_set1_pd(in.Lx), vLy = _mm_set1_pd(in.Ly), vLz = _mm_set1_pd(in.Lz);
  const __m128d v_inv_Lx = _mm_set1_pd(in.inv_Lx), v_inv_Ly = _mm_set1_pd(in.inv_Ly);
  const __m128d v_half_Lz = _mm_set1_pd(in.half_Lz), v_minus_half_Lz = _mm_set1_pd(-in.half_Lz);
  const __m128d v_offset = _mm_set1_pd(in.offset), v_z_images = _mm_set1_pd(in.z_images);
  const __m128d one = _mm_set1_pd(1.0), zero = _mm_setzero_pd();
  constexpr int nearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const __m128d xy_ia = _mm_loadu_pd(P + 4 * ia), zR_ia = _mm_loadu_pd(P + 4 * ia + 2);
  const __m128d xy_ib = _mm_loadu_pd(P + 4 * ib), zR_ib = _mm_loadu_pd(P + 4 * ib + 2);
  const __m128d xy_ja = _mm_loadu_pd(P + 4 * ja), zR_ja = _mm_loadu_pd(P + 4 * ja + 2);
  const __m128d xy_jb = _mm_loadu_pd(P + 4 * jb), zR_jb = _mm_loadu_pd(P + 4 * jb + 2);
  const __m128d xi = _mm_unpacklo_pd(xy_ia, xy_ib), yi = _mm_unpackhi_pd(xy_ia, xy_ib);
  const __m128d zi = _mm_unpacklo_pd(zR_ia, zR_ib), Ri = _mm_unpackhi_pd(zR_ia, zR_ib);
  const __m128d xj = _mm_unpacklo_pd(xy_ja, xy_jb), yj = _mm_unpackhi_pd(xy_ja, xy_jb);
  const __m128d zj = _mm_unpacklo_pd(zR_ja, zR_jb), Rj = _mm_unpackhi_pd(zR_ja, zR_jb);
  __m128d dz = _mm_sub_pd(zi, zj);
  const __m128d above = _mm_and_pd(_mm_cmpgt_pd(dz, v_half_Lz), one);
  const __m128d below = _mm_and_pd(_mm_cmplt_pd(dz, v_minus_half_Lz), one);
  const __m128d shift = _mm_mul_pd(v_z_images, _mm_sub_pd(above, below));
  dz = _mm_fnmadd_pd(shift, vLz, dz);
  __m128d dx = _mm_fnmadd_pd(shift, v_offset, _mm_sub_pd(xi, xj));
  dx = _mm_fnmadd_pd(vLx, _mm_round_pd(_mm_mul_pd(dx, v_inv_Lx), nearest), dx);
  __m128d dy = _mm_sub_pd(yi, yj);
  dy = _mm_fnmadd_pd(vLy, _mm_round_pd(_mm_mul_pd(dy, v_inv_Ly), nearest), dy);
  const __m128d R_sum = _mm_add_pd(Ri, Rj);
  const __m128d gap = _mm_fmadd_pd(dx, dx, _mm_fmadd_pd(dy, dy, _mm_fmsub_pd(dz, dz, _mm_mul_pd(R_sum, R_sum))));
  return static_cast<unsigned>(_mm_movemask_pd(_mm_cmplt_pd(gap, zero)));
}

__attribute__((target("fma,sse4.1"))) std::size_t pass_fma128(const GapInput& in, std::size_t k_begin,
                                                               std::size_t k_end, GapState& st) {
  std::size_t ke = k_begin;
  for (; ke + 4 <= k_end; ke += 4) {
    const unsigned now = touching2(in, ke) | (touching2(in, ke + 2) << 2);
    std::uint32_t before;
    std::memcpy(&before, st.touch + ke, 4);
    finish_group(st, ke, now, flag_bits(before) & ~now, flag_table[now]);
  }
  return ke;
}

}  // namespace

void gap_pass(GapKernel kernel, const GapInput& in, std::size_t k_begin, std::size_t k_end, GapState& st) {
  std::size_t ke = k_begin;
  switch (kernel) {
    case GapKernel::generic: ke = pass_generic(in, k_begin, k_end, st); break;
    case GapKernel::fma128: ke = pass_fma128(in, k_begin, k_end, st); break;
    case GapKernel::avx2: ke = pass_avx2(in, k_begin, k_end, st); break;
    case GapKernel::avx2lut: ke = pass_avx2lut(in, k_begin, k_end, st); break;
    case GapKernel::avx512: ke = pass_avx512(in, k_begin, k_end, st); break;
  }
  for (; ke < k_end; ++ke) set_touching(st, ke, gap_of(in, ke) < 0.0);
}

}  // namespace granular
