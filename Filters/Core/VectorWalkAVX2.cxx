#include "VectorWalk.h"

#include "RoundOff.h"

// The four-lane kernel is compiled for AVX2 and FMA through target attributes on its own
// functions only, so this file (and the build) stays baseline x86-64: VectorWalkSupported()
// runs on any CPU. Every kernel function has internal linkage and none calls an inline
// function of a shared header (the linker could otherwise keep an AVX2 copy for the baseline
// callers). Every product and sum is rounded as in the scalar step (merayCore is built with
// -ffp-contract=off), which is what makes the lanes' values bit-identical to it; the one fused
// operation, a product's exact low part (MulSubFused), is std::fma's correctly rounded result.
#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define MERAY_VECTOR_KERNEL 1
#include <immintrin.h>
#endif

namespace meray
{
namespace detail
{

#ifdef MERAY_VECTOR_KERNEL

namespace
{

#define MERAY_KERNEL __attribute__((target("avx2,fma")))
#define MERAY_KERNEL_INLINE inline __attribute__((target("avx2,fma"), always_inline))

constexpr int KernelLanes = NarrowLanes;
using Block = LaneBlock<KernelLanes>;
using D = __m256d;
using I = __m256i;
using M = __m256i; // all ones or all zeros a lane

MERAY_KERNEL_INLINE D LoadD(const double* p)
{
  return _mm256_loadu_pd(p);
}
MERAY_KERNEL_INLINE I LoadI(const std::int64_t* p)
{
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
MERAY_KERNEL_INLINE void StoreD(double* p, D v)
{
  _mm256_storeu_pd(p, v);
}
MERAY_KERNEL_INLINE void StoreI(std::int64_t* p, I v)
{
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v);
}
MERAY_KERNEL_INLINE D AsD(I v)
{
  return _mm256_castsi256_pd(v);
}
MERAY_KERNEL_INLINE I AsI(D v)
{
  return _mm256_castpd_si256(v);
}
// mask ? a : b, per 64-bit lane (mask all ones or all zeros).
MERAY_KERNEL_INLINE D Select(I mask, D a, D b)
{
  return _mm256_blendv_pd(b, a, AsD(mask));
}
MERAY_KERNEL_INLINE I Select(I mask, I a, I b)
{
  return AsI(_mm256_blendv_pd(AsD(b), AsD(a), AsD(mask)));
}
// Stores v into the lanes of `mask`, leaving the others as they are.
MERAY_KERNEL_INLINE void Update(double* p, I mask, D v)
{
  StoreD(p, Select(mask, v, LoadD(p)));
}
MERAY_KERNEL_INLINE void Update(std::int64_t* p, I mask, I v)
{
  StoreI(p, Select(mask, v, LoadI(p)));
}
MERAY_KERNEL_INLINE I And(I a, I b)
{
  return _mm256_and_si256(a, b);
}
MERAY_KERNEL_INLINE I Or(I a, I b)
{
  return _mm256_or_si256(a, b);
}
MERAY_KERNEL_INLINE I AndNot(I a, I b) // ~a & b
{
  return _mm256_andnot_si256(a, b);
}
MERAY_KERNEL_INLINE I Xor(I a, I b)
{
  return _mm256_xor_si256(a, b);
}
MERAY_KERNEL_INLINE I Equal(I a, I b)
{
  return _mm256_cmpeq_epi64(a, b);
}
MERAY_KERNEL_INLINE I Cmp(D a, D b, const int predicate)
{
  return AsI(_mm256_cmp_pd(a, b, predicate));
}
MERAY_KERNEL_INLINE int Bits(I mask)
{
  return _mm256_movemask_pd(AsD(mask));
}
MERAY_KERNEL_INLINE D Abs(D x)
{
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
}
MERAY_KERNEL_INLINE D Negate(D x)
{
  return _mm256_xor_pd(_mm256_set1_pd(-0.0), x);
}
// std::max(a, b) and std::min(a, b), with their NaN and signed-zero behaviour: max is
// (a < b) ? b : a, and _mm256_max_pd(x, y) is (x > y) ? x : y.
MERAY_KERNEL_INLINE D StdMax(D a, D b)
{
  return _mm256_max_pd(b, a);
}
MERAY_KERNEL_INLINE D StdMin(D a, D b)
{
  return _mm256_min_pd(b, a);
}
MERAY_KERNEL_INLINE D GatherD(const double* base, I index)
{
  return _mm256_i64gather_pd(base, index, 8);
}
MERAY_KERNEL_INLINE D GatherScalar(const LaneFrame& f, I index)
{
  if (f.ScalarsF)
  {
    return _mm256_cvtps_pd(_mm256_i64gather_ps(f.ScalarsF, index, 4));
  }
  return GatherD(f.ScalarsD, index);
}
// The 4 x 4 transpose of rows r0..r3 into columns c0..c3.
MERAY_KERNEL_INLINE void Transpose(I r0, I r1, I r2, I r3, I& c0, I& c1, I& c2, I& c3)
{
  const I t0 = _mm256_unpacklo_epi64(r0, r1), t1 = _mm256_unpackhi_epi64(r0, r1);
  const I t2 = _mm256_unpacklo_epi64(r2, r3), t3 = _mm256_unpackhi_epi64(r2, r3);
  c0 = _mm256_permute2x128_si256(t0, t2, 0x20);
  c1 = _mm256_permute2x128_si256(t1, t3, 0x20);
  c2 = _mm256_permute2x128_si256(t0, t2, 0x31);
  c3 = _mm256_permute2x128_si256(t1, t3, 0x31);
}
// The point ids of ME's cell record `cell` (VectorWalk.h, LaneFrame::CellRecords), widened.
MERAY_KERNEL_INLINE I RecordPoints(const std::int32_t* records, std::int64_t cell)
{
  return _mm256_cvtepi32_epi64(
    _mm_load_si128(reinterpret_cast<const __m128i*>(records + 8 * cell)));
}

MERAY_KERNEL_INLINE D Mul(D a, D b)
{
  return _mm256_mul_pd(a, b);
}
MERAY_KERNEL_INLINE D Add(D a, D b)
{
  return _mm256_add_pd(a, b);
}
MERAY_KERNEL_INLINE D Sub(D a, D b)
{
  return _mm256_sub_pd(a, b);
}
MERAY_KERNEL_INLINE D Div(D a, D b)
{
  return _mm256_div_pd(a, b);
}
// a * b - c rounded once, as std::fma(a, b, -c): the exact low part of a product.
MERAY_KERNEL_INLINE D MulSubFused(D a, D b, D c)
{
  return _mm256_fmsub_pd(a, b, c);
}
// The instruction's max and min: (a > b) ? a : b and (a < b) ? a : b, b where either is NaN.
MERAY_KERNEL_INLINE D Max(D a, D b)
{
  return _mm256_max_pd(a, b);
}
MERAY_KERNEL_INLINE D Min(D a, D b)
{
  return _mm256_min_pd(a, b);
}
MERAY_KERNEL_INLINE D Set(double v)
{
  return _mm256_set1_pd(v);
}
MERAY_KERNEL_INLINE D ZeroD()
{
  return _mm256_setzero_pd();
}
MERAY_KERNEL_INLINE I SetI(std::int64_t v)
{
  return _mm256_set1_epi64x(v);
}
MERAY_KERNEL_INLINE I ZeroI()
{
  return _mm256_setzero_si256();
}
MERAY_KERNEL_INLINE I AddI(I a, I b)
{
  return _mm256_add_epi64(a, b);
}
MERAY_KERNEL_INLINE I SubI(I a, I b)
{
  return _mm256_sub_epi64(a, b);
}
MERAY_KERNEL_INLINE I ShiftLeft(I v, int bits)
{
  return _mm256_slli_epi64(v, bits);
}
// The low 32 bits of a and b multiplied, unsigned, into 64.
MERAY_KERNEL_INLINE I MulLow32(I a, I b)
{
  return _mm256_mul_epu32(a, b);
}
MERAY_KERNEL_INLINE M Greater(I a, I b)
{
  return _mm256_cmpgt_epi64(a, b);
}
// x where the mask is set, +0.0 elsewhere.
MERAY_KERNEL_INLINE D KeepD(M mask, D x)
{
  return _mm256_and_pd(x, AsD(mask));
}
// Masks held in memory as a 64-bit integer a lane: -1 (set) or 0.
MERAY_KERNEL_INLINE M LoadMask(const std::int64_t* p)
{
  return LoadI(p);
}
MERAY_KERNEL_INLINE void StoreMask(std::int64_t* p, M mask)
{
  StoreI(p, mask);
}
MERAY_KERNEL_INLINE M AllMask()
{
  return _mm256_set1_epi64x(-1);
}
MERAY_KERNEL_INLINE M NoMask()
{
  return _mm256_setzero_si256();
}
// v + 1 and v - 1 in the lanes of the mask (a set lane is -1).
MERAY_KERNEL_INLINE I CountIf(M mask, I v)
{
  return _mm256_sub_epi64(v, mask);
}
MERAY_KERNEL_INLINE I DecrementIf(M mask, I v)
{
  return _mm256_add_epi64(v, mask);
}
// The lanes of `lookup` whose cell `next` has its bit set in the visibility bit set.
MERAY_KERNEL_INLINE M VisibleBits(const std::uint64_t* visible, I next, M lookup)
{
  const I word = _mm256_mask_i64gather_epi64(ZeroI(), reinterpret_cast<const long long*>(visible),
    _mm256_srli_epi64(And(next, lookup), 6), lookup, 8);
  const I bit = And(_mm256_srlv_epi64(word, And(next, SetI(63))), SetI(1));
  return AndNot(Equal(bit, ZeroI()), AllMask());
}
// The cells' four point ids as four columns, from a row of four a cell: the connectivity of a
// tetrahedral mesh (four 64-bit ids a cell) or ME's cell records (four 32-bit ids, then the
// neighbours).
MERAY_KERNEL_INLINE void ConnectivityColumns(
  const std::int64_t* connectivity, I cell, I& c0, I& c1, I& c2, I& c3)
{
  alignas(32) std::int64_t cells[KernelLanes];
  StoreI(cells, cell);
  Transpose(LoadI(connectivity + 4 * cells[0]), LoadI(connectivity + 4 * cells[1]),
    LoadI(connectivity + 4 * cells[2]), LoadI(connectivity + 4 * cells[3]), c0, c1, c2, c3);
}
MERAY_KERNEL_INLINE void RecordPointColumns(
  const std::int32_t* records, I cell, I& c0, I& c1, I& c2, I& c3)
{
  alignas(32) std::int64_t cells[KernelLanes];
  StoreI(cells, cell);
  Transpose(RecordPoints(records, cells[0]), RecordPoints(records, cells[1]),
    RecordPoints(records, cells[2]), RecordPoints(records, cells[3]), c0, c1, c2, c3);
}
// ME's point records (x, y, z, scalar a point) of the lanes' points, as columns.
MERAY_KERNEL_INLINE void PointRecordColumns(const double* records, I point, D& x, D& y, D& z, D& s)
{
  alignas(32) std::int64_t points[KernelLanes];
  StoreI(points, point);
  I cx, cy, cz, cs;
  Transpose(AsI(LoadD(records + 4 * points[0])), AsI(LoadD(records + 4 * points[1])),
    AsI(LoadD(records + 4 * points[2])), AsI(LoadD(records + 4 * points[3])), cx, cy, cz, cs);
  x = AsD(cx);
  y = AsD(cy);
  z = AsD(cz);
  s = AsD(cs);
}
// 32-bit integers at base[index], sign-extended.
MERAY_KERNEL_INLINE I GatherInt32(const std::int32_t* base, I index)
{
  return _mm256_cvtepi32_epi64(_mm256_i64gather_epi32(base, index, 4));
}
// The packed neighbours' decoding: a 32-bit read at a byte offset, its low bits sign-extended.
struct NeighborCodec
{
  __m128i Shift, Escape;
};
MERAY_KERNEL_INLINE NeighborCodec MakeNeighborCodec(int shift, std::int32_t escape)
{
  return NeighborCodec{ _mm_cvtsi32_si128(shift), _mm_set1_epi32(escape) };
}
// The neighbour deltas at the byte offsets; `escapes`: the lanes whose delta is the escape.
MERAY_KERNEL_INLINE I PackedDeltas(
  const NeighborCodec& codec, const std::uint8_t* packed, I offset, int& escapes)
{
  const __m128i raw = _mm256_i64gather_epi32(reinterpret_cast<const int*>(packed), offset, 1);
  const __m128i delta = _mm_sra_epi32(_mm_sll_epi32(raw, codec.Shift), codec.Shift);
  escapes = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(delta, codec.Escape)));
  return _mm256_cvtepi32_epi64(delta);
}

#include "VectorKernel.h"

} // namespace

template <>
void RefineSideValues<KernelLanes>(bool perspective, int count, const double* a, const double* b,
  const std::int64_t* aIds, const std::int64_t* bIds, const double* p, const double* q,
  double* values)
{
  RefineSideValuesIn(perspective, count, a, b, aIds, bIds, p, q, values);
}

bool VectorWalkSupported()
{
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

void RunLanes(LaneBlock<NarrowLanes>& block)
{
  RunBlock(block);
}

#else

template <>
void RefineSideValues<NarrowLanes>(bool, int, const double*, const double*, const std::int64_t*,
  const std::int64_t*, const double*, const double*, double*)
{
}

bool VectorWalkSupported()
{
  return false;
}

void RunLanes(LaneBlock<NarrowLanes>&) {}

#endif

} // namespace detail
} // namespace meray
