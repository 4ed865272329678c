#pragma once
// Fixed-size dense kernels for the Riccati recursion of riccati_ipm.hpp (issue 14 item 1).
// Every size is a template parameter, so the loops over a register block are unrolled and
// the whole product is straight-line SIMD code, with no packing, no blocking decisions and no
// dynamic-size dispatch (which is what Eigen's GEMM spends most of its time on at 6-25 rows:
// callgrind, docs/nmpc-measurements.md). The idea of register-blocked fixed-size kernels
// is BLASFEO's (Frison et al., "BLASFEO: basic linear algebra subroutines for embedded
// optimization", ACM TOMS 44(4), 2018); the code is omav's own, written on Eigen's packet
// primitives, so the SIMD level is the build's: SSE2 by default on x86-64, AVX2/FMA or
// AVX-512 with OMAV_NATIVE=ON (-march=native; 8-wide packets are halved to 4, the rows here are
// 6-25), NEON on aarch64, and plain scalar code where Eigen does not vectorise.
// All of it is noexcept, allocation-free and reads/writes only the memory it is given.
#include <Eigen/Core>
#include <cstddef>

// Eigen's packet types are compiler vector types; GCC warns that their attributes are dropped
// when they are template arguments (as inside Eigen itself, where the warning is silenced).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"

namespace omav::qp::kern {

namespace detail {
inline constexpr int kFullP = Eigen::internal::packet_traits<double>::size;
template <bool kHalf>
struct PacketOf {
  typedef Eigen::internal::packet_traits<double>::type type;
};
template <>
struct PacketOf<true> {
  typedef Eigen::internal::packet_traits<double>::half type;
};
using Packet = PacketOf<(kFullP > 4)>::type;
inline constexpr int kP = kFullP > 4 ? kFullP / 2 : kFullP;
// Register block of the matrix products: kRP packets × kNC columns, measured per SIMD level
// (docs/nmpc-measurements.md): 2-wide packets (SSE2, NEON) 3 × 3 (6 rows), 4-wide 2 × 4.
inline constexpr int kRP = kP == 2 ? 3 : 2;
inline constexpr int kNC = kP == 2 ? 3 : 4;
constexpr std::size_t uz(int n) noexcept { return static_cast<std::size_t>(n); }


// acc(RP packets × NC columns) = Σ_l a(:, l) b(l, :), then c ±= acc.
template <int RP, int NC, int K, bool kSub>
inline void micro(double* c, int ldc, const double* a, int lda, const double* b, int brs,
                  int bcs) noexcept {
  using Eigen::internal::padd;
  using Eigen::internal::pmadd;
  using Eigen::internal::ploadu;
  using Eigen::internal::pset1;
  using Eigen::internal::pstoreu;
  using Eigen::internal::psub;
  Packet acc[uz(RP)][uz(NC)];
  for (int r = 0; r < RP; ++r)
    for (int j = 0; j < NC; ++j) acc[r][j] = pset1<Packet>(0.0);
  for (int l = 0; l < K; ++l) {
    Packet av[uz(RP)];
    for (int r = 0; r < RP; ++r) av[r] = ploadu<Packet>(a + l * lda + r * kP);
    for (int j = 0; j < NC; ++j) {
      const Packet bv = pset1<Packet>(b[l * brs + j * bcs]);
      for (int r = 0; r < RP; ++r) acc[r][j] = pmadd(av[r], bv, acc[r][j]);
    }
  }
  for (int j = 0; j < NC; ++j)
    for (int r = 0; r < RP; ++r) {
      double* cp = c + j * ldc + r * kP;
      const Packet cv = ploadu<Packet>(cp);
      pstoreu(cp, kSub ? psub(cv, acc[r][j]) : padd(cv, acc[r][j]));
    }
}

// The same for MR < kP scalar rows.
template <int MR, int NC, int K, bool kSub>
inline void micro_scalar(double* c, int ldc, const double* a, int lda, const double* b, int brs,
                         int bcs) noexcept {
  double acc[uz(MR)][uz(NC)] = {};
  for (int l = 0; l < K; ++l)
    for (int j = 0; j < NC; ++j) {
      const double bv = b[l * brs + j * bcs];
      for (int r = 0; r < MR; ++r) acc[r][j] += a[l * lda + r] * bv;
    }
  for (int j = 0; j < NC; ++j)
    for (int r = 0; r < MR; ++r) c[j * ldc + r] += kSub ? -acc[r][j] : acc[r][j];
}

// Rows [i0, M) of the column block [j, j + NC).
template <int M, int NC, int K, bool kSub>
inline void column_block(int i0, double* c, int ldc, const double* a, int lda, const double* b,
                         int brs, int bcs) noexcept {
  constexpr int kRB = kRP * kP;  // rows of the main register block
  int i = i0;
  for (; i + kRB <= M; i += kRB) micro<kRP, NC, K, kSub>(c + i, ldc, a + i, lda, b, brs, bcs);
  if constexpr (kRP > 2)
    if (i + 2 * kP <= M) {
      micro<2, NC, K, kSub>(c + i, ldc, a + i, lda, b, brs, bcs);
      i += 2 * kP;
    }
  if (i + kP <= M) {
    micro<1, NC, K, kSub>(c + i, ldc, a + i, lda, b, brs, bcs);
    i += kP;
  }
  constexpr int kTail = M % kP;
  if constexpr (kTail > 0)
    if (i < M) micro_scalar<kTail, NC, K, kSub>(c + i, ldc, a + i, lda, b, brs, bcs);
}

// One column (matrix-vector products): c[r] ±= Σ_l a[r + l·lda]·b[l·brs] for the rows r in
// [R0, M), all of them held in registers over the whole sum (≤ 13 packets for the sizes
// here: ≤ 26 rows with SSE2/NEON, 52 with AVX), so that per term only b is broadcast once
// and every row packet costs one load and one multiply-add (an FMA with AVX2). M − R0 not a
// multiple of the packet: the last rows are summed as scalars. (For products with several
// columns the blocks above are faster in time, though not in instructions: with 4-6 packets
// per column the accumulation is latency-bound, measured.)
template <int R0, int M, int K, bool kSub>
inline void column(double* c, const double* a, int lda, const double* b, int brs) noexcept {
  using Eigen::internal::padd;
  using Eigen::internal::pmadd;
  using Eigen::internal::ploadu;
  using Eigen::internal::pset1;
  using Eigen::internal::pstoreu;
  using Eigen::internal::psub;
  constexpr int NP = (M - R0) / kP;
  constexpr int NT = (M - R0) - NP * kP;
  Packet acc[uz(NP > 0 ? NP : 1)];
  double tacc[uz(NT > 0 ? NT : 1)] = {};
  for (int p = 0; p < NP; ++p) acc[p] = pset1<Packet>(0.0);
  for (int l = 0; l < K; ++l) {
    const double bl = b[l * brs];
    const Packet bv = pset1<Packet>(bl);
    const double* al = a + l * lda + R0;
    for (int p = 0; p < NP; ++p) acc[p] = pmadd(ploadu<Packet>(al + p * kP), bv, acc[p]);
    for (int t = 0; t < NT; ++t) tacc[t] += al[NP * kP + t] * bl;
  }
  double* cr = c + R0;
  for (int p = 0; p < NP; ++p) {
    const Packet cv = ploadu<Packet>(cr + p * kP);
    pstoreu(cr + p * kP, kSub ? psub(cv, acc[p]) : padd(cv, acc[p]));
  }
  for (int t = 0; t < NT; ++t) cr[NP * kP + t] += kSub ? -tacc[t] : tacc[t];
}

}  // namespace detail

/// C ±= A·B for column-major C (M×N, leading dimension ldc) and A (M×K, lda); element (l, j)
/// of B is b[l·brs + j·bcs] (so B may be a transposed view: brs = ld, bcs = 1). kLower: only
/// rows i ≥ j of C are needed (entries above the diagonal of its diagonal blocks are touched
/// too, up to a register block; the rest of the upper triangle is not). kSub: C −= A·B.
/// Cost M·N·K multiply-adds (about half with kLower), no memory other than C written.
template <int M, int N, int K, bool kLower = false, bool kSub = false>
inline void gemm(double* c, int ldc, const double* a, int lda, const double* b, int brs,
                 int bcs) noexcept {
  static_assert(M > 0 && N > 0 && K > 0, "fixed sizes");
  constexpr int kNC = detail::kNC;  // columns of a register block
  constexpr int kRB = detail::kRP * detail::kP;
  int j = 0;
  for (; j + kNC <= N; j += kNC) {
    const int i0 = kLower ? (j / kRB) * kRB : 0;
    if (i0 < M)
      detail::column_block<M, kNC, K, kSub>(i0, c + j * ldc, ldc, a, lda, b + j * bcs, brs, bcs);
  }
  constexpr int kRest = N % kNC;
  if constexpr (kRest > 0) {
    const int i0 = kLower ? (j / kRB) * kRB : 0;
    if (i0 < M)
      detail::column_block<M, kRest, K, kSub>(i0, c + j * ldc, ldc, a, lda, b + j * bcs, brs,
                                              bcs);
  }
}

/// y ±= A·x (A column-major M×K, lda; x with stride incx).
template <int M, int K, bool kSub = false>
inline void gemv(double* y, const double* a, int lda, const double* x, int incx = 1) noexcept {
  detail::column<0, M, K, kSub>(y, a, lda, x, incx);
}

}  // namespace omav::qp::kern

#pragma GCC diagnostic pop
