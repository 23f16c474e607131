#include "VectorWalk.h"

#include "RoundOff.h"

// The eight-lane kernel: VectorKernel.h's loop on 512-bit registers and mask registers,
// compiled for AVX-512 F and DQ through target attributes on its own functions only, as the
// four-lane one is for AVX2 (VectorWalkAVX2.cxx: why, and its one fused operation). Where both
// run, this one takes half the vector instructions a lane step.
#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define MERAY_VECTOR_KERNEL 1
// GCC 12's AVX-512 headers start some intrinsics from a self-initialised "undefined" register,
// which -Wmaybe-uninitialized reports at every use.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

namespace meray
{
namespace detail
{

#ifdef MERAY_VECTOR_KERNEL

namespace
{

#define MERAY_KERNEL_TARGET "avx512f,avx512dq,avx2,fma"
#define MERAY_KERNEL __attribute__((target(MERAY_KERNEL_TARGET)))
#define MERAY_KERNEL_INLINE inline __attribute__((target(MERAY_KERNEL_TARGET), always_inline))

constexpr int KernelLanes = WideLanes;
using Block = LaneBlock<KernelLanes>;
using D = __m512d;
using I = __m512i;
using M = __mmask8; // a bit a lane

MERAY_KERNEL_INLINE D LoadD(const double* p)
{
  return _mm512_loadu_pd(p);
}
MERAY_KERNEL_INLINE I LoadI(const std::int64_t* p)
{
  return _mm512_loadu_si512(p);
}
MERAY_KERNEL_INLINE void StoreD(double* p, D v)
{
  _mm512_storeu_pd(p, v);
}
MERAY_KERNEL_INLINE void StoreI(std::int64_t* p, I v)
{
  _mm512_storeu_si512(p, v);
}
MERAY_KERNEL_INLINE D AsD(I v)
{
  return _mm512_castsi512_pd(v);
}
MERAY_KERNEL_INLINE I AsI(D v)
{
  return _mm512_castpd_si512(v);
}
// mask ? a : b, per lane.
MERAY_KERNEL_INLINE D Select(M mask, D a, D b)
{
  return _mm512_mask_blend_pd(mask, b, a);
}
MERAY_KERNEL_INLINE I Select(M mask, I a, I b)
{
  return _mm512_mask_blend_epi64(mask, b, a);
}
MERAY_KERNEL_INLINE M Select(M mask, M a, M b)
{
  return static_cast<M>((mask & a) | (~mask & b));
}
// Stores v into the lanes of `mask`, leaving the others as they are.
MERAY_KERNEL_INLINE void Update(double* p, M mask, D v)
{
  _mm512_mask_storeu_pd(p, mask, v);
}
MERAY_KERNEL_INLINE void Update(std::int64_t* p, M mask, I v)
{
  _mm512_mask_storeu_epi64(p, mask, v);
}
MERAY_KERNEL_INLINE M And(M a, M b)
{
  return static_cast<M>(a & b);
}
MERAY_KERNEL_INLINE M Or(M a, M b)
{
  return static_cast<M>(a | b);
}
MERAY_KERNEL_INLINE M AndNot(M a, M b) // ~a & b
{
  return static_cast<M>(~a & b);
}
MERAY_KERNEL_INLINE I Xor(I a, I b)
{
  return _mm512_xor_si512(a, b);
}
MERAY_KERNEL_INLINE M Equal(I a, I b)
{
  return _mm512_cmpeq_epi64_mask(a, b);
}
MERAY_KERNEL_INLINE M Cmp(D a, D b, const int predicate)
{
  return _mm512_cmp_pd_mask(a, b, predicate);
}
MERAY_KERNEL_INLINE int Bits(M mask)
{
  return static_cast<int>(mask);
}
MERAY_KERNEL_INLINE D Abs(D x)
{
  return _mm512_andnot_pd(_mm512_set1_pd(-0.0), x);
}
MERAY_KERNEL_INLINE D Negate(D x)
{
  return _mm512_xor_pd(_mm512_set1_pd(-0.0), x);
}
// std::max(a, b) and std::min(a, b), with their NaN and signed-zero behaviour: max is
// (a < b) ? b : a, and _mm512_max_pd(x, y) is (x > y) ? x : y.
MERAY_KERNEL_INLINE D StdMax(D a, D b)
{
  return _mm512_max_pd(b, a);
}
MERAY_KERNEL_INLINE D StdMin(D a, D b)
{
  return _mm512_min_pd(b, a);
}
MERAY_KERNEL_INLINE D GatherD(const double* base, I index)
{
  return _mm512_i64gather_pd(index, base, 8);
}
MERAY_KERNEL_INLINE D GatherScalar(const LaneFrame& f, I index)
{
  if (f.ScalarsF)
  {
    return _mm512_cvtps_pd(_mm512_i64gather_ps(index, f.ScalarsF, 4));
  }
  return GatherD(f.ScalarsD, index);
}
MERAY_KERNEL_INLINE D Mul(D a, D b)
{
  return _mm512_mul_pd(a, b);
}
MERAY_KERNEL_INLINE D Add(D a, D b)
{
  return _mm512_add_pd(a, b);
}
MERAY_KERNEL_INLINE D Sub(D a, D b)
{
  return _mm512_sub_pd(a, b);
}
MERAY_KERNEL_INLINE D Div(D a, D b)
{
  return _mm512_div_pd(a, b);
}
// a * b - c rounded once, as std::fma(a, b, -c): the exact low part of a product.
MERAY_KERNEL_INLINE D MulSubFused(D a, D b, D c)
{
  return _mm512_fmsub_pd(a, b, c);
}
// The instruction's max and min: (a > b) ? a : b and (a < b) ? a : b, b where either is NaN.
MERAY_KERNEL_INLINE D Max(D a, D b)
{
  return _mm512_max_pd(a, b);
}
MERAY_KERNEL_INLINE D Min(D a, D b)
{
  return _mm512_min_pd(a, b);
}
MERAY_KERNEL_INLINE D Set(double v)
{
  return _mm512_set1_pd(v);
}
MERAY_KERNEL_INLINE D ZeroD()
{
  return _mm512_setzero_pd();
}
MERAY_KERNEL_INLINE I SetI(std::int64_t v)
{
  return _mm512_set1_epi64(v);
}
MERAY_KERNEL_INLINE I ZeroI()
{
  return _mm512_setzero_si512();
}
MERAY_KERNEL_INLINE I AddI(I a, I b)
{
  return _mm512_add_epi64(a, b);
}
MERAY_KERNEL_INLINE I SubI(I a, I b)
{
  return _mm512_sub_epi64(a, b);
}
MERAY_KERNEL_INLINE I ShiftLeft(I v, int bits)
{
  return _mm512_slli_epi64(v, static_cast<unsigned>(bits));
}
// The low 32 bits of a and b multiplied, unsigned, into 64.
MERAY_KERNEL_INLINE I MulLow32(I a, I b)
{
  return _mm512_mul_epu32(a, b);
}
MERAY_KERNEL_INLINE M Greater(I a, I b)
{
  return _mm512_cmpgt_epi64_mask(a, b);
}
// x where the mask is set, +0.0 elsewhere.
MERAY_KERNEL_INLINE D KeepD(M mask, D x)
{
  return _mm512_maskz_mov_pd(mask, x);
}
// Masks held in memory as a 64-bit integer a lane: -1 (set) or 0.
MERAY_KERNEL_INLINE M LoadMask(const std::int64_t* p)
{
  return _mm512_movepi64_mask(LoadI(p));
}
MERAY_KERNEL_INLINE void StoreMask(std::int64_t* p, M mask)
{
  StoreI(p, _mm512_movm_epi64(mask));
}
MERAY_KERNEL_INLINE M AllMask()
{
  return static_cast<M>(0xff);
}
MERAY_KERNEL_INLINE M NoMask()
{
  return static_cast<M>(0);
}
// v + 1 and v - 1 in the lanes of the mask.
MERAY_KERNEL_INLINE I CountIf(M mask, I v)
{
  return _mm512_mask_add_epi64(v, mask, v, _mm512_set1_epi64(1));
}
MERAY_KERNEL_INLINE I DecrementIf(M mask, I v)
{
  return _mm512_mask_sub_epi64(v, mask, v, _mm512_set1_epi64(1));
}
// The lanes of `lookup` whose cell `next` has its bit set in the visibility bit set.
MERAY_KERNEL_INLINE M VisibleBits(const std::uint64_t* visible, I next, M lookup)
{
  const I word = _mm512_mask_i64gather_epi64(
    ZeroI(), lookup, _mm512_srli_epi64(_mm512_maskz_mov_epi64(lookup, next), 6), visible, 8);
  const I bit = _mm512_srlv_epi64(word, _mm512_and_si512(next, SetI(63)));
  return _mm512_test_epi64_mask(bit, SetI(1));
}
// Eight rows of four 64-bit values (r_l: lane l's) as four columns of eight. The rows come in
// pairs (rows 0 and 2, 1 and 3, 4 and 6, 5 and 7 in a register's halves), so that the last
// step picks 128-bit blocks in lane order.
MERAY_KERNEL_INLINE void Transpose(I r02, I r13, I r46, I r57, I& c0, I& c1, I& c2, I& c3)
{
  const I t0 = _mm512_unpacklo_epi64(r02, r13), t1 = _mm512_unpackhi_epi64(r02, r13);
  const I t2 = _mm512_unpacklo_epi64(r46, r57), t3 = _mm512_unpackhi_epi64(r46, r57);
  c0 = _mm512_shuffle_i64x2(t0, t2, 0x88);
  c1 = _mm512_shuffle_i64x2(t1, t3, 0x88);
  c2 = _mm512_shuffle_i64x2(t0, t2, 0xdd);
  c3 = _mm512_shuffle_i64x2(t1, t3, 0xdd);
}
MERAY_KERNEL_INLINE I Rows(const std::int64_t* a, const std::int64_t* b)
{
  return _mm512_inserti64x4(
    _mm512_castsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a))),
    _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b)), 1);
}
// Two of ME's cell records' four point ids (VectorWalk.h, LaneFrame::CellRecords), widened.
MERAY_KERNEL_INLINE I RecordRows(const std::int32_t* records, std::int64_t a, std::int64_t b)
{
  const __m256i both = _mm256_inserti128_si256(
    _mm256_castsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(records + 8 * a))),
    _mm_load_si128(reinterpret_cast<const __m128i*>(records + 8 * b)), 1);
  return _mm512_cvtepi32_epi64(both);
}
// The cells' four point ids as four columns, from a row of four a cell: the connectivity of a
// tetrahedral mesh (four 64-bit ids a cell) or ME's cell records (four 32-bit ids, then the
// neighbours).
MERAY_KERNEL_INLINE void ConnectivityColumns(
  const std::int64_t* connectivity, I cell, I& c0, I& c1, I& c2, I& c3)
{
  alignas(64) std::int64_t n[KernelLanes];
  StoreI(n, ShiftLeft(cell, 2));
  const std::int64_t* c = connectivity;
  Transpose(Rows(c + n[0], c + n[2]), Rows(c + n[1], c + n[3]), Rows(c + n[4], c + n[6]),
    Rows(c + n[5], c + n[7]), c0, c1, c2, c3);
}
MERAY_KERNEL_INLINE void RecordPointColumns(
  const std::int32_t* records, I cell, I& c0, I& c1, I& c2, I& c3)
{
  alignas(64) std::int64_t n[KernelLanes];
  StoreI(n, cell);
  const std::int32_t* r = records;
  Transpose(RecordRows(r, n[0], n[2]), RecordRows(r, n[1], n[3]), RecordRows(r, n[4], n[6]),
    RecordRows(r, n[5], n[7]), c0, c1, c2, c3);
}
// ME's point records (x, y, z, scalar a point) of the lanes' points, as columns.
MERAY_KERNEL_INLINE void PointRecordColumns(const double* records, I point, D& x, D& y, D& z, D& s)
{
  alignas(64) std::int64_t n[KernelLanes];
  StoreI(n, ShiftLeft(point, 2));
  const std::int64_t* r = reinterpret_cast<const std::int64_t*>(records);
  I cx, cy, cz, cs;
  Transpose(Rows(r + n[0], r + n[2]), Rows(r + n[1], r + n[3]), Rows(r + n[4], r + n[6]),
    Rows(r + n[5], r + n[7]), cx, cy, cz, cs);
  x = AsD(cx);
  y = AsD(cy);
  z = AsD(cz);
  s = AsD(cs);
}
// 32-bit integers at base[index], sign-extended.
MERAY_KERNEL_INLINE I GatherInt32(const std::int32_t* base, I index)
{
  return _mm512_cvtepi32_epi64(_mm512_i64gather_epi32(index, base, 4));
}
// The packed neighbours' decoding: a 32-bit read at a byte offset, its low bits sign-extended.
struct NeighborCodec
{
  __m128i Shift;
  __m256i Escape;
};
MERAY_KERNEL_INLINE NeighborCodec MakeNeighborCodec(int shift, std::int32_t escape)
{
  return NeighborCodec{ _mm_cvtsi32_si128(shift), _mm256_set1_epi32(escape) };
}
// The neighbour deltas at the byte offsets; `escapes`: the lanes whose delta is the escape.
MERAY_KERNEL_INLINE I PackedDeltas(
  const NeighborCodec& codec, const std::uint8_t* packed, I offset, int& escapes)
{
  const __m256i raw = _mm512_i64gather_epi32(offset, packed, 1);
  const __m256i delta = _mm256_sra_epi32(_mm256_sll_epi32(raw, codec.Shift), codec.Shift);
  escapes = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(delta, codec.Escape)));
  return _mm512_cvtepi32_epi64(delta);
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

bool WideVectorWalkSupported()
{
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
    __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

void RunLanes(LaneBlock<WideLanes>& block)
{
  RunBlock(block);
}

#else

template <>
void RefineSideValues<WideLanes>(bool, int, const double*, const double*, const std::int64_t*,
  const std::int64_t*, const double*, const double*, double*)
{
}

bool WideVectorWalkSupported()
{
  return false;
}

void RunLanes(LaneBlock<WideLanes>&) {}

#endif

} // namespace detail
} // namespace meray
