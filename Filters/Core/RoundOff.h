/**
 * @file RoundOff.h
 * @brief Every round-off bound and slack of the core: eps multiples, conditioning limits.
 *
 * The exact predicates trust a double result only beyond its forward error bound; the walk
 * and the ME face records fall back to exact or barycentric answers where a conditioning
 * estimate says the double one is not good enough. All those thresholds live here, so that a
 * reader can see, and a change can keep, how they relate. (Accuracy targets of iterations,
 * such as Newton's step in CellShapes.h or the Reference quadrature's, stay with them.)
 */
#ifndef meray_RoundOff_h
#define meray_RoundOff_h

namespace meray
{

/// Unit round-off of IEEE double (2^-53).
constexpr double Epsilon = 0x1p-53;

/// Shewchuk's forward error bounds of the filtered orient2d and orient3d, per unit of the
/// permanent (the sum of the magnitudes of the products).
constexpr double Orient2DBound = (3.0 + 16.0 * Epsilon) * Epsilon;
constexpr double Orient3DBound = (7.0 + 56.0 * Epsilon) * Epsilon;
/// det[p, q, r] evaluated without differences: 2 products, a difference, a product and two
/// sums per term; 8 eps over the permanent is a safe first-order bound.
constexpr double Det3Bound = 8.0 * Epsilon;

/// The side of a parallel ray against an edge is an orient2d of the edge and the ray's origin.
constexpr double OrthoSideBound = Orient2DBound;
/// The ray coordinates of a point of a perspective ray carry two roundings each: 6 eps
/// (1 + O(eps)) over the magnitudes of the exact terms, which the computed magnitudes
/// underestimate by at most 7 eps.
constexpr double PerspectiveSideBound = 8.0 * Epsilon;

/// Side values are barycentric weights of the crossing points: where a value is within this
/// many error bounds of zero (relative error above ~1e-9; cells of aspect ratio beyond ~1e4
/// seen edge-on), it is refined to about an ulp (double-double where its sign is certain,
/// exactly otherwise), so that crossing depths keep their accuracy in needles and thin layers
/// (it was ~eps x aspect).
constexpr double SideRefineFactor = 0x1p30;

/// The predicates are exact while products of three coordinates neither overflow nor become
/// subnormal: view-space coordinates must stay below MaxCoordinate in magnitude, and the mesh's
/// extent above MinExtent.
constexpr double MaxCoordinate = 1e60;
constexpr double MinExtent = 1e-60;

/// ME face records of nearly edge-on faces (needles, slivers): the depth slopes' relative error
/// is about eps times |e1x e2y| + |e1y e2x| over |det|; beyond this ratio (1e3 eps) the depths
/// come from the barycentric weights instead
/// (TestRobustness: a 1e-10-wide column was 3.9e-8 too long in ME; at 1e6 a perspective face of
/// condition ~1e4 was still 1e-5 off, TestRobustnessCells test05).
constexpr double FaceRecordCondition = 1e3;
/// ME face records in perspective: the largest ratio of a record's projection rounding (times
/// its depth spread) to its determinant, which keeps depths within ~1e-10 (relative); see
/// ComputeFaceRecord.
constexpr double FaceRecordProjectionCondition = 1e6;

/// Polyhedral cells, choosing the exit among several crossed triangles: a crossing depth
/// computed from side values (relative error below 2^-30 each, SideRefineFactor) as their
/// weighted mean of the triangle's vertex depths is off by at most 2 x 2^-30 times the spread
/// of those depths (first order in the weights' errors) plus 6 eps of the largest depth (the
/// mean's own rounding); twice that is trusted, and two depths closer than their bounds are
/// compared exactly (CompareCrossingDepths).
constexpr double CrossingWeightBound = 0x1p-28;
constexpr double CrossingRoundOff = 8.0 * Epsilon;

/// Pixel bounds of an entry face, per unit of the magnitudes they are computed from: a
/// perspective projection (one division), the offset and the scale to pixels (a difference and
/// a division), and the rounding of each pixel's ray coordinate (X0 + i DX), with room.
constexpr double PixelBoundRoundOff = 8.0 * Epsilon;

/// Optical depths beyond this are treated as infinite (inf - inf would be NaN).
constexpr double OverflowDepth = 1e300;

} // namespace meray

#endif
