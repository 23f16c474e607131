/**
 * @file VectorKernel.h
 * @brief The lane kernel's loop, written once for both instruction sets (internal to
 * VectorWalkAVX2.cxx and VectorWalkAVX512.cxx, which include it).
 *
 * The including file defines, in an anonymous namespace: KernelLanes and Block (its
 * LaneBlock), the vector types D (doubles), I (64-bit integers) and M (a lane mask: I under
 * AVX2, a mask register under AVX-512), MERAY_KERNEL and MERAY_KERNEL_INLINE (its target
 * attributes), and the operations on them the kernel calls. Every value is computed with the
 * scalar step's operations in its order, so that both widths give the scalar path's bits.
 */
#ifndef MERAY_KERNEL_INLINE
#error "VectorKernel.h is included by a vector walk's translation unit, after its operations"
#endif

constexpr int AllLanes = (1 << KernelLanes) - 1; // Bits() of a mask of every lane

// Update, or a plain store where every lane takes v (`All`: the common case, no blend or mask).
template <bool All>
MERAY_KERNEL_INLINE void Put(double* p, M mask, D v)
{
  if (All)
  {
    StoreD(p, v);
  }
  else
  {
    Update(p, mask, v);
  }
}
template <bool All>
MERAY_KERNEL_INLINE void Put(std::int64_t* p, M mask, I v)
{
  if (All)
  {
    StoreI(p, v);
  }
  else
  {
    Update(p, mask, v);
  }
}

// v_k of three values v0, v1, v2 for the exit k the masks m0 (k = 0) and m1 (k = 1) select.
MERAY_KERNEL_INLINE D OfK(M m0, M m1, D v0, D v1, D v2)
{
  return Select(m0, v0, Select(m1, v1, v2));
}
MERAY_KERNEL_INLINE I OfK(M m0, M m1, I v0, I v1, I v2)
{
  return Select(m0, v0, Select(m1, v1, v2));
}
// The entry's values per corner (v[j]: X_j's) for the next entry (X_k, X_k+1, apex).
MERAY_KERNEL_INLINE void RotateToExit(double (&v)[3][KernelLanes], M m0, M m1, D apex)
{
  const D v0 = LoadD(v[0]), v1 = LoadD(v[1]), v2 = LoadD(v[2]);
  StoreD(v[0], OfK(m0, m1, v0, v1, v2));
  StoreD(v[1], OfK(m0, m1, v1, v2, v0));
  StoreD(v[2], apex);
}
MERAY_KERNEL_INLINE I Times3(I v)
{
  return AddI(AddI(v, v), v);
}

// A lane's RayPoint, every lane at once (OrthoRayPoint / PerspectiveRayPoint).
struct Point4
{
  D X, Y, MX, MY;
};

template <bool Perspective>
MERAY_KERNEL_INLINE Point4 Project(D ax, D ay, D az, D p, D q)
{
  Point4 r;
  if (Perspective)
  {
    const D ux = Mul(p, az), vy = Mul(q, az);
    r.X = Sub(ax, ux);
    r.Y = Sub(ay, vy);
    r.MX = Add(Abs(ax), Abs(ux));
    r.MY = Add(Abs(ay), Abs(vy));
  }
  else
  {
    r.X = Sub(ax, p);
    r.Y = Sub(ay, q);
    r.MX = Abs(r.X);
    r.MY = Abs(r.Y);
  }
  return r;
}

// FilteredRaySide's double path for a -> b: the value; whether its sign is certain at the
// filter's bound (`positive`, `negative`, as the exact path's FilteredSign decides it); and
// `refine`, the lanes whose sign is certain but whose value is within SideRefineFactor bounds
// of zero, which FilteredRaySide hands to the exact path for its double-double value.
template <bool Perspective>
MERAY_KERNEL_INLINE D Side(const Point4& a, const Point4& b, M& positive, M& negative, M& refine)
{
  const D magnitude = Add(Mul(a.MX, b.MY), Mul(a.MY, b.MX));
  const D value = Sub(Mul(a.X, b.Y), Mul(a.Y, b.X));
#ifdef MERAY_FILTERED_ONLY
  const D bound = ZeroD();
  const D threshold = ZeroD();
  (void)magnitude;
#else
  const D bound = Mul(Set(Perspective ? PerspectiveSideBound : OrthoSideBound), magnitude);
  const D threshold = Mul(Set(SideRefineFactor), bound);
#endif
  positive = Cmp(value, bound, _CMP_GT_OQ);
  negative = Cmp(Negate(value), bound, _CMP_GT_OQ);
  refine = AndNot(Cmp(Abs(value), threshold, _CMP_GT_OQ), Or(positive, negative));
  return value;
}

// ExactPredicates.cxx's double-double values, operation for operation (TwoProduct's low part
// by MulSubFused, std::fma's result), so that a refined side has the exact path's bits.
struct DoubleDoubleLanes
{
  D Hi, Lo;
};
MERAY_KERNEL_INLINE void TwoSumLanes(D a, D b, D& x, D& y)
{
  x = Add(a, b);
  const D bVirtual = Sub(x, a);
  const D aVirtual = Sub(x, bVirtual);
  y = Add(Sub(a, aVirtual), Sub(b, bVirtual));
}
MERAY_KERNEL_INLINE DoubleDoubleLanes RenormalizedLanes(D hi, D lo)
{
  const D sum = Add(hi, lo);
  return DoubleDoubleLanes{ sum, Sub(lo, Sub(sum, hi)) };
}
MERAY_KERNEL_INLINE DoubleDoubleLanes ProductLanes(D a, D b)
{
  const D hi = Mul(a, b);
  return DoubleDoubleLanes{ hi, MulSubFused(a, b, hi) };
}
MERAY_KERNEL_INLINE DoubleDoubleLanes ProductLanes(const DoubleDoubleLanes& a, D b)
{
  const D hi = Mul(a.Hi, b);
  return RenormalizedLanes(hi, Add(MulSubFused(a.Hi, b, hi), Mul(a.Lo, b)));
}
MERAY_KERNEL_INLINE DoubleDoubleLanes ProductLanes(
  const DoubleDoubleLanes& a, const DoubleDoubleLanes& b)
{
  const D hi = Mul(a.Hi, b.Hi);
  return RenormalizedLanes(
    hi, Add(MulSubFused(a.Hi, b.Hi, hi), Add(Mul(a.Hi, b.Lo), Mul(a.Lo, b.Hi))));
}
MERAY_KERNEL_INLINE DoubleDoubleLanes SumLanes(
  const DoubleDoubleLanes& a, const DoubleDoubleLanes& b)
{
  D hi, lo;
  TwoSumLanes(a.Hi, b.Hi, hi, lo);
  return RenormalizedLanes(hi, Add(lo, Add(a.Lo, b.Lo)));
}
MERAY_KERNEL_INLINE DoubleDoubleLanes DifferenceLanes(D a, D b)
{
  DoubleDoubleLanes d;
  TwoSumLanes(a, Negate(b), d.Hi, d.Lo);
  return d;
}
MERAY_KERNEL_INLINE DoubleDoubleLanes NegatedLanes(const DoubleDoubleLanes& a)
{
  return DoubleDoubleLanes{ Negate(a.Hi), Negate(a.Lo) };
}

// The refined value of OrthoSideExact / PerspectiveSideExact for a -> b (view points as
// columns), evaluated from the lower id as FilteredRaySide does: `swapped` lanes evaluate
// b -> a and negate.
template <bool Perspective>
MERAY_KERNEL_INLINE D RefinedSide(const D (&a)[3], const D (&b)[3], M swapped, D p, D q)
{
  D u[3], w[3];
  for (int i = 0; i < 3; ++i)
  {
    u[i] = Select(swapped, b[i], a[i]);
    w[i] = Select(swapped, a[i], b[i]);
  }
  DoubleDoubleLanes refined;
  if (Perspective)
  {
    const DoubleDoubleLanes cx =
      SumLanes(ProductLanes(u[1], w[2]), NegatedLanes(ProductLanes(u[2], w[1])));
    const DoubleDoubleLanes cy =
      SumLanes(ProductLanes(u[2], w[0]), NegatedLanes(ProductLanes(u[0], w[2])));
    const DoubleDoubleLanes cz =
      SumLanes(ProductLanes(u[0], w[1]), NegatedLanes(ProductLanes(u[1], w[0])));
    refined = SumLanes(SumLanes(ProductLanes(cx, p), ProductLanes(cy, q)), cz);
  }
  else
  {
    const DoubleDoubleLanes ux = DifferenceLanes(u[0], p), uy = DifferenceLanes(u[1], q);
    const DoubleDoubleLanes wx = DifferenceLanes(w[0], p), wy = DifferenceLanes(w[1], q);
    refined = SumLanes(ProductLanes(ux, wy), NegatedLanes(ProductLanes(uy, wx)));
  }
  const D value = Add(refined.Hi, refined.Lo);
  return Select(swapped, Negate(value), value);
}

// A point's view coordinates, in the lanes of `lanes` (point `fallback`'s elsewhere: every
// address valid), from ME's point records or the plain array.
template <bool PointRecords>
MERAY_KERNEL_INLINE void ViewPointColumns(
  const LaneFrame& f, I point, M lanes, I fallback, D (&out)[3])
{
  const I safe = Select(lanes, point, fallback);
  if (PointRecords)
  {
    const I index = ShiftLeft(safe, 2);
    for (int i = 0; i < 3; ++i)
    {
      out[i] = GatherD(f.PointRecords + i, index);
    }
  }
  else
  {
    const I index = Times3(safe);
    for (int i = 0; i < 3; ++i)
    {
      out[i] = GatherD(f.ViewPoints + i, index);
    }
  }
}

// Polynomials in Horner form, rounded step by step as the scalar code writes them.
MERAY_KERNEL_INLINE D MulAdd(D a, D x, D b) // a + x * b
{
  return Add(a, Mul(x, b));
}
MERAY_KERNEL_INLINE D MulSub(D a, D x, D b) // a - x * b
{
  return Sub(a, Mul(x, b));
}

// ExpNegative(x) for x < 0.05: its Taylor polynomial, operation for operation.
MERAY_KERNEL_INLINE D ThinExpNegative(D x)
{
  D r = MulSub(Set(1.0 / 720.0), x, Set(1.0 / 5040.0));
  r = MulSub(Set(1.0 / 120.0), x, r);
  r = MulSub(Set(1.0 / 24.0), x, r);
  r = MulSub(Set(1.0 / 6.0), x, r);
  r = MulSub(Set(0.5), x, r);
  r = MulSub(Set(1.0), x, r);
  return MulSub(Set(1.0), x, r);
}

// ThinTransmittanceIntegral(x0, x1), operation for operation.
MERAY_KERNEL_INLINE D ThinFactor(D x0, D x1)
{
  D p0 = MulAdd(Set(-1.0 / 336.0), x1, Set(1.0 / 3456.0));
  p0 = MulAdd(Set(1.0 / 40.0), x1, p0);
  p0 = MulAdd(Set(-1.0 / 6.0), x1, p0);
  p0 = MulAdd(Set(1.0), x1, p0);
  D p1 = MulAdd(Set(-1.0 / 84.0), x1, Set(5.0 / 3456.0));
  p1 = MulAdd(Set(3.0 / 40.0), x1, p1);
  p1 = MulAdd(Set(-1.0 / 3.0), x1, p1);
  D p2 = MulAdd(Set(-29.0 / 1680.0), x1, Set(23.0 / 8064.0));
  p2 = MulAdd(Set(1.0 / 15.0), x1, p2);
  const D p3 = MulAdd(Set(-1.0 / 105.0), x1, Set(65.0 / 24192.0));
  D r = MulAdd(p3, x0, Set(1.0 / 945.0));
  r = MulAdd(p2, x0, r);
  r = MulAdd(p1, x0, r);
  return MulAdd(p0, x0, r);
}

// IntegrateRegrouped's update of the open piece by a thin part (depth < ThinDepth) from w
// `fromW` to `toW`: its sum, last w and the alpha.
MERAY_KERNEL_INLINE void ThinPart(
  D depth, D x0, D x1, D fromW, D toW, D& pieceW, D& pieceSum, D& alpha)
{
  const M positive = Cmp(depth, ZeroD(), _CMP_GT_OQ);
  const D transmittance = Select(positive, ThinExpNegative(depth), Set(1.0));
  const D factor = Select(positive, ThinFactor(x0, x1), Set(1.0));
  const D transparency = Sub(Set(1.0), alpha);
  const D term = MulAdd(Sub(fromW, pieceW), Sub(toW, fromW), factor);
  pieceSum = MulAdd(pieceSum, transparency, term);
  pieceW = toW;
  alpha = MulAdd(alpha, transparency, Sub(Set(1.0), transmittance));
}

// The lanes' sample moved on by a step of `length` to scalar s (tau and w on its piece).
template <bool All = false>
MERAY_KERNEL_INLINE void MoveSample(Block& b, M lanes, D s, D tau, D w, D length)
{
  Put<All>(b.SampleS, lanes, s);
  Put<All>(b.SampleTau, lanes, tau);
  Put<All>(b.SampleW, lanes, w);
  Put<All>(b.SampleHasRgb, lanes, ZeroI());
  Put<All>(b.Length, lanes, Add(LoadD(b.Length), length));
}

// AttenuationOn on a piece from lo with reciprocal width `inverse` and attenuations tau0, tau1
// at its ends: the attenuation at s, and w.
MERAY_KERNEL_INLINE D PieceAttenuation(D s, D lo, D inverse, D tau0, D tau1, D& w)
{
  w = Mul(Sub(s, lo), inverse);
  const D t = MulAdd(tau0, Sub(tau1, tau0), w);
  return KeepD(Cmp(t, ZeroD(), _CMP_GT_OQ), t);
}

MERAY_KERNEL_INLINE D Thin(D tau0, D tau1, D length, D& x0, D& x1, M& thin)
{
  x0 = Mul(tau0, length);
  x1 = Mul(tau1, length);
  const D depth = Mul(Set(0.5), Add(x0, x1));
  thin = And(thin, Cmp(depth, Set(ThinDepth), _CMP_LT_OQ));
  return depth;
}

// The lanes of `lanes` whose segment crosses one breakpoint from the sample's piece p into its
// neighbour q, both parts thin: IntegrateCrossingRegrouped (IntegrateSegment's split, each part
// regrouped: p's part, ClosePiece, q opened, q's part), operation for operation. Returns the
// lanes integrated; the others are left as they were.
MERAY_KERNEL_INLINE M CrossLanes(Block& b, M lanes, D s1, D segment, M opening)
{
  const LaneFrame& f = b.Frame;
  const D zero = ZeroD();
  const I one = SetI(1);
  const D s0 = LoadD(b.SampleS), lo = LoadD(b.PieceLo), hi = LoadD(b.PieceHi);
  const I piece = LoadI(b.SampleInterval);
  const M up = Cmp(s1, hi, _CMP_GT_OQ);
  const D cross = Select(up, hi, lo);
  const I q = Select(up, AddI(piece, one), SubI(piece, one));
  lanes = And(lanes,
    And(And(Cmp(lo, s0, _CMP_LT_OQ), Cmp(s0, hi, _CMP_LT_OQ)), Or(up, Cmp(s1, lo, _CMP_LT_OQ))));
  lanes = And(lanes, And(Greater(q, ZeroI()), Greater(SetI(f.Breaks), q)));
  if (!Bits(lanes))
  {
    return lanes;
  }
  const I qIndex = Select(lanes, SubI(q, one), ZeroI());
  const I qEnds = ShiftLeft(qIndex, 3);
  const D qLo = GatherD(f.Breakpoints, qIndex), qHi = GatherD(f.Breakpoints + 1, qIndex);
  const D qInverse = GatherD(f.InverseWidths, qIndex);
  const D qTau0 = GatherD(f.PieceValues + 3, qEnds), qTau1 = GatherD(f.PieceValues + 7, qEnds);
  lanes = And(lanes, And(Cmp(qLo, s1, _CMP_LT_OQ), Cmp(s1, qHi, _CMP_LT_OQ)));
  // IntegrateSegment's split: the parts' pieces from their midpoints, their lengths.
  const D mid0 = Mul(Set(0.5), Add(s0, cross));
  const D mid1 = Mul(Set(0.5), Add(cross, s1));
  lanes = And(lanes, And(Cmp(lo, mid0, _CMP_LT_OQ), Cmp(mid0, hi, _CMP_LT_OQ)));
  lanes = And(lanes, And(Cmp(qLo, mid1, _CMP_LT_OQ), Cmp(mid1, qHi, _CMP_LT_OQ)));
  const D toF = Div(Sub(cross, s0), Sub(s1, s0));
  const D length0 = Mul(segment, toF);
  const D length1 = Mul(segment, Sub(Set(1.0), toF));
  lanes = And(lanes, And(Cmp(length0, zero, _CMP_GT_OQ), Cmp(length1, zero, _CMP_GT_OQ)));
  D w0, wq0, wq1, x0, x1, y0, y1;
  const D tauCross = PieceAttenuation(
    cross, lo, LoadD(b.PieceInverseWidth), LoadD(b.PieceTau0), LoadD(b.PieceTau1), w0);
  const D depth0 = Thin(LoadD(b.SampleTau), tauCross, length0, x0, x1, lanes);
  const D qTauFrom = PieceAttenuation(cross, qLo, qInverse, qTau0, qTau1, wq0);
  const D qTauTo = PieceAttenuation(s1, qLo, qInverse, qTau0, qTau1, wq1);
  const D depth1 = Thin(qTauFrom, qTauTo, length1, y0, y1, lanes);
  if (!Bits(lanes))
  {
    return lanes;
  }
  // p's part, the piece opened first where none is.
  D alpha = LoadD(b.Alpha);
  const D fromW = LoadD(b.SampleW);
  const D w0Open = Select(opening, fromW, LoadD(b.PieceW0));
  const D t0Open = Select(opening, Sub(Set(1.0), alpha), LoadD(b.PieceT0));
  D pieceW = Select(opening, fromW, LoadD(b.PieceW));
  D pieceSum = Select(opening, zero, LoadD(b.PieceSum));
  ThinPart(depth0, x0, x1, fromW, w0, pieceW, pieceSum, alpha);
  // ClosePiece(p).
  const D tk = Sub(Set(1.0), alpha);
  const I pEnds = Select(lanes, ShiftLeft(SubI(piece, one), 3), ZeroI());
  for (int k = 0; k < 3; ++k)
  {
    const D ca = GatherD(f.PieceValues + k, pEnds), cb = GatherD(f.PieceValues + 4 + k, pEnds);
    const D slope = Sub(cb, ca);
    const D c = Add(Sub(Mul(t0Open, MulAdd(ca, slope, w0Open)), Mul(tk, MulAdd(ca, slope, pieceW))),
      Mul(slope, pieceSum));
    const D positive = KeepD(Cmp(c, zero, _CMP_GT_OQ), c);
    Update(b.Color[k], lanes, Add(LoadD(b.Color[k]), positive));
  }
  // q opened, its part.
  pieceW = wq0;
  pieceSum = zero;
  ThinPart(depth1, y0, y1, wq0, wq1, pieceW, pieceSum, alpha);
  Update(b.Alpha, lanes, alpha);
  Update(b.Piece, lanes, q);
  Update(b.PieceW0, lanes, wq0);
  Update(b.PieceW, lanes, pieceW);
  Update(b.PieceT0, lanes, tk);
  Update(b.PieceSum, lanes, pieceSum);
  MoveSample(b, lanes, s1, qTauTo, wq1, segment);
  Update(b.SampleInterval, lanes, q);
  Update(b.PieceLo, lanes, qLo);
  Update(b.PieceHi, lanes, qHi);
  Update(b.PieceInverseWidth, lanes, qInverse);
  Update(b.PieceTau0, lanes, qTau0);
  Update(b.PieceTau1, lanes, qTau1);
  return lanes;
}

// Integration: IntegrateTetraCell for the active lanes. The lanes integrate the common steps
// of PreIntegrated themselves -- a segment of positive length, optically thin (ThinDepth:
// ExpNegative's polynomial and F's series, no exp and no table), whose end scalar stays
// strictly inside the piece of its start (FindInterval's first case; the piece the accumulator
// holds open, or none) or crosses one breakpoint into the next piece (CrossLanes) -- with
// IntegrateRegrouped's arithmetic in its order, so bit for bit; every other step (the scalar
// jumps, a piece other than the open one, a thick segment, several breakpoints) goes to the
// scalar code.
MERAY_KERNEL_INLINE void IntegrateLanes(Block& b, M active)
{
  const LaneFrame& f = b.Frame;
  M done = NoMask();
  if (!f.LaneIntegration)
  {
    b.Integrations[IntegratedOther] += static_cast<std::uint64_t>(__builtin_popcount(Bits(active)));
  }
  else
  {
    const D zero = ZeroD();
    const D t0 = LoadD(b.T0), t1 = LoadD(b.T1), s1 = LoadD(b.S1);
    const D segment = Mul(Sub(t1, t0), LoadD(b.Scale));
    const M lengthy = And(active, And(Cmp(t1, t0, _CMP_GT_OQ), Cmp(segment, zero, _CMP_GT_OQ)));
    const D lo = LoadD(b.PieceLo), hi = LoadD(b.PieceHi);
    const I piece = LoadI(b.SampleInterval), open = LoadI(b.Piece);
    const M opening = Equal(open, SetI(-1));
    const M openable = And(lengthy, Or(Equal(piece, open), opening));
    const M inside = And(Cmp(lo, s1, _CMP_LT_OQ), Cmp(s1, hi, _CMP_LT_OQ));
    const M lanes = And(openable, inside);
    D w;
    const D tau = PieceAttenuation(
      s1, lo, LoadD(b.PieceInverseWidth), LoadD(b.PieceTau0), LoadD(b.PieceTau1), w);
    D x0, x1;
    M thin = lanes;
    const D depth = Thin(LoadD(b.SampleTau), tau, segment, x0, x1, thin);
    if (Bits(thin))
    {
      D alpha = LoadD(b.Alpha);
      const D fromW = LoadD(b.SampleW);
      const M opens = And(thin, opening);
      if (Bits(opens))
      {
        Update(b.Piece, opens, piece);
        Update(b.PieceW0, opens, fromW);
        Update(b.PieceW, opens, fromW);
        Update(b.PieceT0, opens, Sub(Set(1.0), alpha));
        Update(b.PieceSum, opens, zero);
      }
      D pieceW = LoadD(b.PieceW), pieceSum = LoadD(b.PieceSum);
      ThinPart(depth, x0, x1, fromW, w, pieceW, pieceSum, alpha);
      if (Bits(thin) == AllLanes)
      {
        StoreD(b.PieceSum, pieceSum);
        StoreD(b.PieceW, pieceW);
        StoreD(b.Alpha, alpha);
        MoveSample<true>(b, thin, s1, tau, w, segment);
      }
      else
      {
        Update(b.PieceSum, thin, pieceSum);
        Update(b.PieceW, thin, pieceW);
        Update(b.Alpha, thin, alpha);
        MoveSample(b, thin, s1, tau, w, segment);
      }
    }
    const M crossing = AndNot(inside, openable);
    const M crossed = Bits(crossing) ? CrossLanes(b, crossing, s1, segment, opening) : crossing;
    done = Or(thin, crossed);
    if (Bits(AndNot(done, active)))
    {
      // Why (the lanes' own steps are counted by the caller: all the others).
      const int activeBits = Bits(active), longBits = Bits(lengthy);
      const int lanesBits = Bits(lanes), thinBits = Bits(thin), doneBits = Bits(done);
      b.Integrations[IntegratedThick] +=
        static_cast<std::uint64_t>(__builtin_popcount(lanesBits & ~thinBits));
      b.Integrations[IntegratedNewPiece] +=
        static_cast<std::uint64_t>(__builtin_popcount(longBits & ~lanesBits & ~doneBits));
      b.Integrations[IntegratedZeroLength] +=
        static_cast<std::uint64_t>(__builtin_popcount(activeBits & ~longBits));
    }
  }
  const int scalarBits = Bits(AndNot(done, active));
  if (!scalarBits)
  {
    return;
  }
  for (int l = 0; l < KernelLanes; ++l)
  {
    if (scalarBits & (1 << l))
    {
      b.Calls.Integrate(b.User, b, l);
    }
  }
}

// What RunLanes kept in registers, into the block as it returns.
MERAY_KERNEL_INLINE void FinishRun(Block& b, std::uint64_t iterations, std::uint64_t decidedSteps,
  std::uint64_t refinedValues, I steps, I budget)
{
  b.Iterations += iterations;
  b.VectorSteps += decidedSteps;
  b.Evaluations += 3 * decidedSteps;
  b.RefinedValues += refinedValues;
  StoreI(reinterpret_cast<std::int64_t*>(b.Steps), steps);
  StoreI(b.Budget, budget);
}

// Where the kernel reads a cell's points and neighbours and a point's view position and
// scalar: fixed for a frame, so a template parameter (no test of the frame's pointers a step).
enum LaneLayout
{
  LayoutPlain,       // EME: connectivity, packed neighbours, view points and scalars gathered
  LayoutFaceCache,   // ME, mixed cells: as plain, the exit depths from the face cache
  LayoutCellRecords, // ME, tetrahedral, no point records: cell records, view points gathered
  LayoutRecords      // ME, tetrahedral: cell records and point records
};

template <bool Perspective, LaneLayout Layout>
MERAY_KERNEL void RunLanesOf(Block& b)
{
  constexpr bool cellRecords = Layout == LayoutCellRecords || Layout == LayoutRecords;
  constexpr bool pointRecords = Layout == LayoutRecords;
  constexpr bool faceCache = Layout == LayoutFaceCache;
  const LaneFrame& f = b.Frame;
  // The kernel's own counters, and the lanes' steps and budgets, which no callback reads: in
  // registers, written to the block when it returns.
  std::uint64_t iterations = 0, decidedSteps = 0, refinedValues = 0;
  I steps = LoadI(reinterpret_cast<const std::int64_t*>(b.Steps)), budget = LoadI(b.Budget);
  const I zeroI = ZeroI();
  const I onesI = SetI(-1);
  const D zero = ZeroD();
  const D one = Set(1.0);
  const D infinity = Set(__builtin_inf());
  const NeighborCodec codec = MakeNeighborCodec(f.NeighborShift, f.NeighborEscape);
  const I neighborWidth = SetI(f.NeighborWidth);
  const D p = LoadD(b.RayP), q = LoadD(b.RayQ);
  for (;;)
  {
    M active = LoadMask(b.Active);
    ++iterations;
    // Integrate(w, w.T1, ...), as RunTetra does it.
    const int activeBits = Bits(active);
    IntegrateLanes(b, active);
    // Step(w, ok): leaving the mesh or its visible cells ends the lane's run.
    steps = CountIf(active, steps);
    const I next = LoadI(b.Next);
    M walkable = Greater(next, SetI(-1));
    if (f.Visible)
    {
      walkable = And(walkable, VisibleBits(f.Visible, next, And(active, walkable)));
    }
    const M leaving = AndNot(walkable, active);
    if (Bits(leaving))
    {
      Update(b.Outcome, leaving, SetI(LaneLeftCells));
    }
    active = And(active, walkable);
    if (!Bits(active))
    {
      StoreMask(b.Active, active);
      FinishRun(b, iterations, decidedSteps, refinedValues, steps, budget);
      return;
    }
    // The next cell: its four points, the apex off the entry triangle, the apex projected.
    // Every lane stepping is the common case: plain loads and stores, no blends, for it.
    const bool all = Bits(active) == AllLanes;
    I cell = next;
    D t0 = LoadD(b.T1), s0 = LoadD(b.S1);
    if (!all)
    {
      cell = Select(active, next, LoadI(b.Cell));
      t0 = Select(active, t0, LoadD(b.T0));
      s0 = Select(active, s0, LoadD(b.S0));
    }
    // The cells' point ids: a row per lane, transposed (a load a lane, not four gathers).
    I c0, c1, c2, c3;
    if (cellRecords)
    {
      RecordPointColumns(f.CellRecords, cell, c0, c1, c2, c3);
    }
    else
    {
      ConnectivityColumns(f.Connectivity, cell, c0, c1, c2, c3);
    }
    const I ids0 = LoadI(b.Ids[0]), ids1 = LoadI(b.Ids[1]), ids2 = LoadI(b.Ids[2]);
    const I apex = Xor(Xor(Xor(c0, c1), Xor(c2, c3)), Xor(Xor(ids0, ids1), ids2));
    const M apexValid =
      Or(Or(Equal(apex, c0), Equal(apex, c1)), Or(Equal(apex, c2), Equal(apex, c3)));
    const I apexSafe = Select(apexValid, apex, c0);
    D ax, ay, az, sp;
    if (pointRecords)
    {
      // ME: the apex's view point and scalar in one 32-byte record, a row per lane.
      PointRecordColumns(f.PointRecords, apexSafe, ax, ay, az, sp);
    }
    else
    {
      const I apex3 = Times3(apexSafe);
      const double* vp = f.ViewPoints;
      ax = GatherD(vp, apex3);
      ay = GatherD(vp + 1, apex3);
      az = GatherD(vp + 2, apex3);
      sp = GatherScalar(f, apexSafe);
    }
    const Point4 rp = Project<Perspective>(ax, ay, az, p, q);
    // The three sides X_k -> P and the exit face they choose (ChooseTetraExit).
    const D sigma = LoadD(b.Sigma);
    const M sigmaPositive = Cmp(sigma, zero, _CMP_GT_OQ);
    D ve[3];
    M certain = AllMask(), towards[3], refine[3];
    for (int k = 0; k < 3; ++k)
    {
      const Point4 pk{ LoadD(b.PX[k]), LoadD(b.PY[k]), LoadD(b.PMX[k]), LoadD(b.PMY[k]) };
      M positive, negative;
      ve[k] = Side<Perspective>(pk, rp, positive, negative, refine[k]);
      certain = And(certain, Or(positive, negative));
      towards[k] = Select(sigmaPositive, positive, negative); // e[k] == sigma
    }
    // Sides near zero (needles and thin layers seen edge-on, about 1 % of the steps) are
    // refined here: handing their whole step to the scalar code cost about 5 % of a frame.
    const I ids[3] = { ids0, ids1, ids2 };
    for (int k = 0; k < 3; ++k)
    {
      refine[k] = And(refine[k], And(active, apexValid));
      if (Bits(refine[k]))
      {
        const D apexPoint[3] = { ax, ay, az };
        D corner[3];
        ViewPointColumns<pointRecords>(f, ids[k], refine[k], apexSafe, corner);
        const M swapped = Greater(ids[k], apex);
        ve[k] =
          Select(refine[k], RefinedSide<Perspective>(corner, apexPoint, swapped, p, q), ve[k]);
      }
    }
    // Exit k where e[k+1] == sigma and e[k] != sigma (ExitOfPattern).
    const M m0 = AndNot(towards[0], towards[1]);
    const M m1 = AndNot(towards[1], towards[2]);
    const M m2 = AndNot(towards[2], towards[0]);
    const M exitValid = Or(Or(m0, m1), m2);
    const I k = OfK(m0, m1, zeroI, SetI(1), SetI(2));
    const I x = OfK(m0, m1, ids2, ids0, ids1); // ids[k + 2]
    const I face = Select(Equal(x, c0), zeroI,
      Select(Equal(x, c1), SetI(1),
        Select(Equal(x, c2), SetI(2), Select(Equal(x, c3), SetI(3), onesI))));
    const M faceValid = AndNot(Equal(face, onesI), AllMask());
    const M decided = And(And(active, apexValid), And(And(certain, exitValid), faceValid));
    const M exact = AndNot(decided, active);
    // The lanes' refined values (those of the exact steps are counted there).
    refinedValues += static_cast<std::uint64_t>(__builtin_popcount(Bits(And(decided, refine[0]))) +
      __builtin_popcount(Bits(And(decided, refine[1]))) +
      __builtin_popcount(Bits(And(decided, refine[2]))));
    // TetraExitPoint: barycentric weights from the sides, depth and scalar at the exit.
    const D sideK1 = OfK(m0, m1, ve[1], ve[2], ve[0]);
    const D sideK = OfK(m0, m1, ve[0], ve[1], ve[2]);
    const D valueK = OfK(m0, m1, LoadD(b.Values[0]), LoadD(b.Values[1]), LoadD(b.Values[2]));
    const I a = OfK(m0, m1, ids0, ids1, ids2);
    const I bb = OfK(m0, m1, ids1, ids2, ids0);
    const D la = Max(Mul(sigma, sideK1), zero);
    const D lb = Max(Mul(Negate(sigma), sideK), zero);
    const D lc = Max(Mul(sigma, valueK), zero);
    const D z0 = LoadD(b.PZ[0]), z1 = LoadD(b.PZ[1]), z2 = LoadD(b.PZ[2]);
    const D za = OfK(m0, m1, z0, z1, z2);
    const D zb = OfK(m0, m1, z1, z2, z0);
    const D zx = OfK(m0, m1, z2, z0, z1);
    const D tMax = StdMax(StdMax(za, zb), StdMax(az, zx));
    const D sum = Add(Add(la, lb), lc);
    const M weighted = And(Cmp(sum, zero, _CMP_GT_OQ), Cmp(Abs(sum), infinity, _CMP_LT_OQ));
    const D inverse = KeepD(weighted, Div(one, sum));
    const D scalar0 = LoadD(b.PS[0]), scalar1 = LoadD(b.PS[1]), scalar2 = LoadD(b.PS[2]);
    const D sa = OfK(m0, m1, scalar0, scalar1, scalar2);
    const D sb = OfK(m0, m1, scalar1, scalar2, scalar0);
    const D s1 =
      Select(weighted, Mul(Add(Add(Mul(la, sa), Mul(lb, sb)), Mul(lc, sp)), inverse), s0);
    D t1 = Select(weighted, Mul(Add(Add(Mul(la, za), Mul(lb, zb)), Mul(lc, az)), inverse), t0);
    StoreI(b.Cell, cell);
    StoreD(b.T0, t0);
    StoreD(b.S0, s0);
    if (faceCache)
    {
      alignas(64) double depth[KernelLanes];
      alignas(64) std::int64_t faces[KernelLanes], as[KernelLanes], bs[KernelLanes],
        ps[KernelLanes];
      StoreD(depth, t1);
      StoreI(faces, face);
      StoreI(as, a);
      StoreI(bs, bb);
      StoreI(ps, apex);
      const int bits = Bits(decided);
      for (int l = 0; l < KernelLanes; ++l)
      {
        double cached;
        if ((bits & (1 << l)) &&
          b.Calls.ExitDepth(b.User, b, l, static_cast<int>(faces[l]), as[l], bs[l], ps[l], cached))
        {
          depth[l] = cached;
        }
      }
      t1 = LoadD(depth);
    }
    t1 = StdMin(StdMax(t1, t0), StdMax(tMax, t0));
    // The decided lanes' exits; the others take the exact scalar step, which writes its own.
    const int decidedBits = Bits(decided);
    if (decidedBits == AllLanes)
    {
      StoreD(b.T1, t1);
      StoreD(b.S1, s1);
      StoreD(b.TMax, tMax);
    }
    else
    {
      Update(b.T1, decided, t1);
      Update(b.S1, decided, s1);
      Update(b.TMax, decided, tMax);
    }
    decidedSteps += static_cast<std::uint64_t>(__builtin_popcount(decidedBits));
    // The exit in TetraExit's terms: the lanes' own, or the exact step's, which the Exit*
    // fields pass.
    I exitApex = apex, exitK = k, exitFace = face;
    D exitPX = rp.X, exitPY = rp.Y, exitPMX = rp.MX, exitPMY = rp.MY;
    D exitSideK1 = sideK1, exitSideK = sideK;
    const int exactBits = Bits(exact);
    if (exactBits)
    {
      StoreI(b.ExitApex, apex);
      StoreI(b.ExitK, k);
      StoreI(b.ExitFace, face);
      StoreD(b.ExitPX, rp.X);
      StoreD(b.ExitPY, rp.Y);
      StoreD(b.ExitPMX, rp.MX);
      StoreD(b.ExitPMY, rp.MY);
      StoreD(b.ExitSideK1, sideK1);
      StoreD(b.ExitSideK, sideK);
      for (int l = 0; l < KernelLanes; ++l)
      {
        if (exactBits & (1 << l))
        {
          ++b.ExactSteps;
          if (!b.Calls.Step(b.User, b, l))
          {
            b.Outcome[l] = LaneLost;
            b.Active[l] = 0;
          }
        }
      }
      active = And(active, LoadMask(b.Active));
      exitApex = LoadI(b.ExitApex);
      exitK = LoadI(b.ExitK);
      exitFace = LoadI(b.ExitFace);
      exitPX = LoadD(b.ExitPX);
      exitPY = LoadD(b.ExitPY);
      exitPMX = LoadD(b.ExitPMX);
      exitPMY = LoadD(b.ExitPMY);
      exitSideK1 = LoadD(b.ExitSideK1);
      exitSideK = LoadD(b.ExitSideK);
    }
    // The entry of the next cell: the exit face, the entry with the apex for X_k+2.
    const I slot = AddI(ShiftLeft(cell, 2), exitFace);
    I neighbor;
    if (cellRecords)
    {
      // The record's neighbour half, on the cache line the points came from.
      const I index = Select(active, AddI(ShiftLeft(cell, 3), AddI(exitFace, SetI(4))), zeroI);
      neighbor = GatherInt32(f.CellRecords, index);
    }
    else
    {
      const I offset = Select(active, MulLow32(slot, neighborWidth), zeroI);
      int escapes;
      const I delta = PackedDeltas(codec, f.PackedNeighbors, offset, escapes);
      neighbor = Select(Equal(delta, zeroI), onesI, AddI(cell, delta));
      if (const int escaped = escapes & Bits(active))
      {
        alignas(64) std::int64_t n[KernelLanes], slots[KernelLanes];
        StoreI(n, neighbor);
        StoreI(slots, slot);
        for (int l = 0; l < KernelLanes; ++l)
        {
          if (escaped & (1 << l))
          {
            n[l] = b.Calls.Escaped(b.User, slots[l]);
          }
        }
        neighbor = LoadI(n);
      }
    }
    const bool stepping = Bits(active) == AllLanes;
    if (stepping)
    {
      StoreI(b.Next, neighbor);
    }
    else
    {
      Update(b.Next, active, neighbor);
    }
    {
      // The next cells' points and neighbours are loaded after the lanes' integration: fetched
      // meanwhile, their lines a lane (no neighbour, -1: cell 0's, so that every address
      // lies in the arrays).
      alignas(64) std::int64_t n[KernelLanes];
      StoreI(n, Select(Greater(neighbor, SetI(-1)), neighbor, zeroI));
      for (int l = 0; l < KernelLanes; ++l)
      {
        if (cellRecords)
        {
          _mm_prefetch(reinterpret_cast<const char*>(f.CellRecords + 8 * n[l]), _MM_HINT_T0);
        }
        else
        {
          _mm_prefetch(reinterpret_cast<const char*>(f.Connectivity + 4 * n[l]), _MM_HINT_T0);
          _mm_prefetch(
            reinterpret_cast<const char*>(f.PackedNeighbors + 4 * f.NeighborWidth * n[l]),
            _MM_HINT_T0);
        }
      }
    }
    if (stepping && !exactBits)
    {
      // Every lane stepped here (the common case): the entry as FindExitTetra writes it,
      // (X_k, X_k+1, apex) -- the same oriented triangle rotated -- in plain stores from the
      // values at hand, where the update in place blends every slot with its old state.
      StoreI(b.Face, exitFace);
      StoreI(b.Ids[0], a);
      StoreI(b.Ids[1], bb);
      StoreI(b.Ids[2], apex);
      StoreD(b.Values[0], valueK);
      StoreD(b.Values[1], sideK1);
      StoreD(b.Values[2], Negate(sideK));
      RotateToExit(b.PX, m0, m1, rp.X);
      RotateToExit(b.PY, m0, m1, rp.Y);
      RotateToExit(b.PMX, m0, m1, rp.MX);
      RotateToExit(b.PMY, m0, m1, rp.MY);
      StoreD(b.PZ[0], za);
      StoreD(b.PZ[1], zb);
      StoreD(b.PZ[2], az);
      StoreD(b.PS[0], sa);
      StoreD(b.PS[1], sb);
      StoreD(b.PS[2], sp);
    }
    else
    {
      // In place: the apex in the slot of X_k+2, the exact steps' exits among them.
      Update(b.Face, active, exitFace);
      const M e0 = Equal(exitK, zeroI), e1 = Equal(exitK, SetI(1));
      const M e2 = Equal(exitK, SetI(2));
      const M slotK2[3] = { e1, e2, e0 }; // corner j is X_k+2
      const M slotK1[3] = { e2, e0, e1 }; // corner j is X_k+1
      const D sideKOut = Negate(exitSideK);
      for (int j = 0; j < 3; ++j)
      {
        const M k2 = And(active, slotK2[j]), k1 = And(active, slotK1[j]);
        Update(b.Ids[j], k2, exitApex);
        Update(b.Values[j], k1, exitSideK1);
        Update(b.Values[j], k2, sideKOut);
        Update(b.PX[j], k2, exitPX);
        Update(b.PY[j], k2, exitPY);
        Update(b.PMX[j], k2, exitPMX);
        Update(b.PMY[j], k2, exitPMY);
        Update(b.PZ[j], k2, az);
        Update(b.PS[j], k2, sp);
      }
    }
    // Run's loop head: what is not the common case goes back to it.
    const D t1Out = LoadD(b.T1);
    const M opaque = Cmp(LoadD(b.Alpha), Set(f.MaxOpacity), _CMP_NLT_UQ);
    const M spent = Greater(SetI(1), budget);
    const M ahead = Cmp(LoadD(b.TEntry), t1Out, _CMP_LT_OQ);
    const M limit = Cmp(t1Out, LoadD(b.TLimit), _CMP_GE_OQ);
    const M stop = And(active, Or(Or(opaque, spent), Or(ahead, limit)));
    if (Bits(stop))
    {
      // The first reason in the loop head's order.
      I outcome = LoadI(b.Outcome);
      outcome = Select(limit, SetI(LaneDepthLimit), outcome);
      outcome = Select(ahead, SetI(LaneEntryAhead), outcome);
      outcome = Select(spent, SetI(LaneBudget), outcome);
      outcome = Select(opaque, SetI(LaneOpaque), outcome);
      StoreI(b.Outcome, Select(stop, outcome, LoadI(b.Outcome)));
    }
    const M going = AndNot(stop, active);
    budget = DecrementIf(going, budget);
    StoreMask(b.Active, going);
    if (Bits(going) != activeBits)
    {
      FinishRun(b, iterations, decidedSteps, refinedValues, steps, budget);
      return;
    }
  }
}

// RefineSideValues (VectorWalk.h): the lanes' RefinedSide on `count` edges, a block at a time.
MERAY_KERNEL void RefineSideChunk(bool perspective, const double (&a)[3][KernelLanes],
  const double (&b)[3][KernelLanes], const std::int64_t* aIds, const std::int64_t* bIds,
  const double* p, const double* q, double* values)
{
  D av[3], bv[3];
  for (int i = 0; i < 3; ++i)
  {
    av[i] = LoadD(a[i]);
    bv[i] = LoadD(b[i]);
  }
  const M swapped = Greater(LoadI(aIds), LoadI(bIds));
  StoreD(values,
    perspective ? RefinedSide<true>(av, bv, swapped, LoadD(p), LoadD(q))
                : RefinedSide<false>(av, bv, swapped, LoadD(p), LoadD(q)));
}

inline void RefineSideValuesIn(bool perspective, int count, const double* a, const double* b,
  const std::int64_t* aIds, const std::int64_t* bIds, const double* p, const double* q,
  double* values)
{
  for (int first = 0; first < count; first += KernelLanes)
  {
    // A chunk's columns; past `count`, copies of its first edge.
    alignas(64) double ac[3][KernelLanes], bc[3][KernelLanes], pc[KernelLanes], qc[KernelLanes],
      out[KernelLanes];
    alignas(64) std::int64_t ai[KernelLanes], bi[KernelLanes];
    for (int l = 0; l < KernelLanes; ++l)
    {
      const int e = first + l < count ? first + l : first;
      for (int i = 0; i < 3; ++i)
      {
        ac[i][l] = a[3 * e + i];
        bc[i][l] = b[3 * e + i];
      }
      ai[l] = aIds[e];
      bi[l] = bIds[e];
      pc[l] = p[e];
      qc[l] = q[e];
    }
    RefineSideChunk(perspective, ac, bc, ai, bi, pc, qc, out);
    for (int l = 0; l < KernelLanes && first + l < count; ++l)
    {
      values[first + l] = out[l];
    }
  }
}

// The kernel of the frame's layout and projection.
template <bool Perspective>
MERAY_KERNEL void RunLanesIn(Block& block)
{
  const LaneFrame& f = block.Frame;
  if (f.FaceCache)
  {
    RunLanesOf<Perspective, LayoutFaceCache>(block); // its connectivity whatever else there is
  }
  else if (f.CellRecords && f.PointRecords)
  {
    RunLanesOf<Perspective, LayoutRecords>(block);
  }
  else if (f.CellRecords)
  {
    RunLanesOf<Perspective, LayoutCellRecords>(block);
  }
  else
  {
    RunLanesOf<Perspective, LayoutPlain>(block);
  }
}

MERAY_KERNEL void RunBlock(Block& block)
{
  if (block.Frame.Perspective)
  {
    RunLanesIn<true>(block);
  }
  else
  {
    RunLanesIn<false>(block);
  }
}
