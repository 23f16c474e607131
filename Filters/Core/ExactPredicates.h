/**
 * @file ExactPredicates.h
 * @brief Sign-exact geometric predicates for the ray walk (VTK-free).
 *
 * Every decision the traversal takes about which side of an edge a ray passes is made here.
 * Each predicate first evaluates in double precision with a forward error bound (the cheap,
 * filtered path, after Shewchuk 1997); only when the result is within the bound is the sign
 * recomputed exactly with floating-point expansions (error-free products via FMA and
 * error-free sums). The exact path is therefore taken only for true or near ties.
 *
 * Ties that remain exactly zero are broken by Simulation of Simplicity: the ray is perturbed
 * symbolically (origin by (eps, eps^2), direction by (eps^4, eps^8)), so every edge gets a
 * nonzero sign that is the sign of a real, slightly moved line. Cells sharing an edge thus
 * make identical, geometrically realisable decisions and a ray is never lost or stuck.
 */
#ifndef meray_ExactPredicates_h
#define meray_ExactPredicates_h

#include "RoundOff.h"

#include <cmath>
#include <cstdint>

namespace meray
{

/// Counters of how often the filtered path was not enough (per thread, summed by the caller).
struct PredicateCounters
{
  std::uint64_t Evaluations = 0;  ///< side tests evaluated
  std::uint64_t ExactCalls = 0;   ///< side tests whose double result was uncertain
  std::uint64_t SymbolicTies = 0; ///< side tests that were exactly zero (broken symbolically)
  /// Side tests whose sign was certain but whose value, within SideRefineFactor error bounds of
  /// zero, was refined to about an ulp (ill-conditioned: needles, thin layers; see OrthoSide).
  std::uint64_t RefinedValues = 0;
};

/// Exact sign (-1, 0, +1) of a sum of terms; each term is the product of up to three doubles.
/// `factors[i]` holds term i's factors; unused factors must be 1.0.
/// With `value`, also its exact sum rounded to about a unit in the last place.
int ExactSignOfSumOfProducts(
  const double (*factors)[3], int numberOfTerms, double* value = nullptr);

/// Exact sign of orient2d(a, b, c) = (a - c) x (b - c): positive when a, b, c turn
/// counter-clockwise. `value` receives the double approximation.
int Orient2DSign(const double* a, const double* b, const double* c, double& value);

/// Exact sign of det[b - a, c - a, d - a]: positive when d lies on the side of the plane
/// (a, b, c) that its normal (b - a) x (c - a) points to.
int Orient3DSign(const double* a, const double* b, const double* c, const double* d);

/// Exact sign of det[p, q, r] = p . (q x r) for points given relative to the origin.
int Det3Sign(const double* p, const double* q, const double* r, double& value);

/// Exact sign of the volume a closed, consistently oriented triangulated surface encloses:
/// the sum of det[a, b, c] over its `count` triangles (corner k of triangle t is
/// `corners[3 t + k]`). The double sum of det[a - o, b - o, c - o] decides where it is beyond
/// its error bound, the exact sum of the raw determinants (the same volume: the surface is
/// closed) otherwise. `value` receives the double sum.
int SurfaceVolumeSign(const double* o, const double* const* corners, int count, double& value);

/// Exact sign of t1 - t2, where t1 and t2 are the depths at which a ray crosses the planes of
/// the triangles (a1, b1, c1) and (a2, b2, c2): a parallel ray x = p, y = q towards +z (depth
/// z), or (`perspective`) the ray from the origin along (p, q, 1) (depth z as well). A plane
/// crossing at t = (det[a, b, c] - o . n) / (d . n), n = a x b + b x c + c x a (o, d the ray's
/// origin and direction), so the sign is that of P1 Q2 - P2 Q1 times the signs of Q1 and Q2,
/// evaluated with expansions. Returns 2 when a plane is parallel to the ray (Q = 0: no
/// crossing depth). Exact while no non-zero product of five coordinates is below 2^-969 (the
/// error-free products' low parts must not be subnormal): with MaxCoordinate and view
/// coordinates above 1e-58 in magnitude, or zero.
int CompareCrossingDepths(bool perspective, double p, double q, const double* a1, const double* b1,
  const double* c1, const double* a2, const double* b2, const double* c2);
/// The same with either depth a given value instead (`t1` or `t2` null: depth `v1` or `v2`).
int CompareCrossingDepths(bool perspective, double p, double q, const double* const* t1, double v1,
  const double* const* t2, double v2);

/// Slow paths of OrthoSide / PerspectiveSide, called with the filtered `value` of a -> b and its
/// error `bound`: a value whose sign is certain is only refined (double-double, to about an
/// ulp); otherwise exact evaluation (sign and a value accurate to about an ulp) and symbolic
/// ties.
int OrthoSideExact(const double* a, const double* b, std::int64_t aId, std::int64_t bId, double ox,
  double oy, double bound, double& value, PredicateCounters& counters);
int PerspectiveSideExact(const double* a, const double* b, std::int64_t aId, std::int64_t bId,
  double u, double v, double bound, double& value, PredicateCounters& counters);

/// The sign of a double `value` whose error is at most `bound`, or 0 when that is uncertain.
inline int FilteredSign(double value, double bound)
{
#ifdef MERAY_FILTERED_ONLY
  // Measurement build only (what exactness costs and buys): trust the double sign; exact
  // arithmetic and symbolic ties only when the double value is exactly zero.
  bound = 0.0;
#endif
  return value > bound ? 1 : (-value > bound ? -1 : 0);
}

/**
 * A point in the frame of one ray, for its side tests: the ray is the z axis there, and the
 * side of the ray against the edge a->b is the 2D cross product a x b of the points' (X, Y).
 * Parallel rays x = ox, y = oy: (X, Y) = (a_x - ox, a_y - oy). Perspective rays from the eye
 * (origin) along d = (u, v, 1): (X, Y) = (a_x - u a_z, a_y - v a_z), since
 * d . (a x b) = det[d, a - a_z d, b - b_z d]. MX, MY bound |X|, |Y| and their rounding.
 * A walk computes a vertex's RayPoint once and uses it for all the edges at that vertex.
 */
struct RayPoint
{
  double X, Y, MX, MY;
};

inline RayPoint OrthoRayPoint(const double* a, double ox, double oy)
{
  const double x = a[0] - ox, y = a[1] - oy;
  return RayPoint{ x, y, std::fabs(x), std::fabs(y) };
}

inline RayPoint PerspectiveRayPoint(const double* a, double u, double v)
{
  const double ux = u * a[2], vy = v * a[2];
  return RayPoint{ a[0] - ux, a[1] - vy, std::fabs(a[0]) + std::fabs(ux),
    std::fabs(a[1]) + std::fabs(vy) };
}

/// The filtered side a x b of two RayPoints and its magnitude (error bound = the projection's
/// constant times it). Antisymmetric bit for bit: exchanging a and b exchanges the two rounded
/// products, and rounding a difference is symmetric, so both cells sharing an edge compute
/// the same value up to its sign whatever their order.
inline double RaySideValue(const RayPoint& a, const RayPoint& b, double& magnitude)
{
  magnitude = a.MX * b.MY + a.MY * b.MX;
  return a.X * b.Y - a.Y * b.X;
}

/// Signature of OrthoSideExact / PerspectiveSideExact (the ray's two parameters after the ids).
using RaySideExact = int (*)(const double*, const double*, std::int64_t, std::int64_t, double,
  double, double, double&, PredicateCounters&);

/// The filtered side of two RayPoints with its slow path `Exact` (the projection's bound per
/// unit magnitude `boundFactor`; `p`, `q` the ray's parameters), shared by both projections.
template <RaySideExact Exact>
inline int FilteredRaySide(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
  std::int64_t aId, std::int64_t bId, double p, double q, double boundFactor, double& value,
  PredicateCounters& counters)
{
  ++counters.Evaluations;
  double magnitude;
  value = RaySideValue(pa, pb, magnitude);
  const double bound = boundFactor * magnitude;
  if (const int sign = FilteredSign(value, SideRefineFactor * bound))
  {
    return sign;
  }
  // The exact path and its symbolic perturbation are defined from the lower vertex id.
  if (aId < bId)
  {
    return Exact(a, b, aId, bId, p, q, bound, value, counters);
  }
  value = -value; // the value of b -> a, bit for bit
  const int sign = Exact(b, a, bId, aId, p, q, bound, value, counters);
  value = -value;
  return -sign;
}

/**
 * Side of a ray against the directed edge a->b for a parallel projection in view space: the
 * ray is the line x = ox, y = oy, travelling towards +z. Returns +1 or -1, never 0 (ties are
 * broken symbolically, see file comment), and `value` = orient2d(a, b, o) in double (exact
 * to about an ulp when it is close to zero).
 * `aId`/`bId` are global vertex ids: the exact path evaluates from the lower one (its symbolic
 * perturbation is defined that way) and orders coincident points by them.
 */
inline int OrthoSide(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
  std::int64_t aId, std::int64_t bId, double ox, double oy, double& value,
  PredicateCounters& counters)
{
  return FilteredRaySide<OrthoSideExact>(
    pa, pb, a, b, aId, bId, ox, oy, OrthoSideBound, value, counters);
}

inline int OrthoSide(const double* a, const double* b, std::int64_t aId, std::int64_t bId,
  double ox, double oy, double& value, PredicateCounters& counters)
{
  return OrthoSide(
    OrthoRayPoint(a, ox, oy), OrthoRayPoint(b, ox, oy), a, b, aId, bId, ox, oy, value, counters);
}

/**
 * Side of a ray against the directed edge a->b for a perspective projection in eye space: the
 * ray starts at the eye (origin) with direction d = (u, v, 1). Returns +1 or -1, never 0, and
 * `value` = d . (a x b) in double (exact to about an ulp when it is close to zero).
 */
inline int PerspectiveSide(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
  std::int64_t aId, std::int64_t bId, double u, double v, double& value,
  PredicateCounters& counters)
{
  return FilteredRaySide<PerspectiveSideExact>(
    pa, pb, a, b, aId, bId, u, v, PerspectiveSideBound, value, counters);
}

inline int PerspectiveSide(const double* a, const double* b, std::int64_t aId, std::int64_t bId,
  double u, double v, double& value, PredicateCounters& counters)
{
  return PerspectiveSide(PerspectiveRayPoint(a, u, v), PerspectiveRayPoint(b, u, v), a, b, aId, bId,
    u, v, value, counters);
}

} // namespace meray

#endif
