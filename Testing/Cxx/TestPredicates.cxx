/**
 * The exact predicates against CGAL's exact kernel on random, nearly degenerate and exactly
 * degenerate inputs, and the properties the walk relies on: edge sides are antisymmetric and
 * never zero, and exact ties follow the symbolic perturbation.
 */
#include "TestHelpers.h"

#include "ExactPredicates.h"
#include "VectorWalk.h"

#include <cmath>
#include <cstring>
#include <random>

#ifdef MERAY_HAVE_CGAL
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
#endif

using namespace meray;
using namespace meraytest;

namespace
{
// Points that make the double evaluation uncertain: near a common line/plane, tiny offsets,
// large translations (1e6) so that the differences lose bits.
void RandomPoint(std::mt19937_64& rng, int kind, double p[3])
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> grid(-8, 8);
  const double t = u(rng);
  switch (kind)
  {
    case 0: // generic
      p[0] = u(rng), p[1] = u(rng), p[2] = u(rng);
      break;
    case 1: // on the line/plane x + 2y + 3z = 0.1 up to rounding
      p[0] = t;
      p[1] = u(rng);
      p[2] = (0.1 - p[0] - 2.0 * p[1]) / 3.0;
      break;
    case 2: // exactly on the dyadic lattice: exact ties are common
      p[0] = grid(rng) * 0.25, p[1] = grid(rng) * 0.25, p[2] = grid(rng) * 0.25;
      break;
    default: // far from the origin, nearly collinear in x-y
      p[0] = 1e6 + t;
      p[1] = 1e6 + 3.0 * t + 1e-10 * u(rng);
      p[2] = 1e6 + u(rng);
      break;
  }
}

void test01_against_cgal()
{
#ifdef MERAY_HAVE_CGAL
  std::mt19937_64 rng(2005);
  long long disagreements = 0, zeros = 0;
  for (int trial = 0; trial < 200000; ++trial)
  {
    const int kind = trial % 4;
    double a[3], b[3], c[3], d[3];
    RandomPoint(rng, kind, a);
    RandomPoint(rng, kind, b);
    RandomPoint(rng, kind, c);
    RandomPoint(rng, kind, d);
    double value;
    const int o2 = Orient2DSign(a, b, c, value);
    const int e2 = static_cast<int>(CGAL::orientation(
      Kernel::Point_2(a[0], a[1]), Kernel::Point_2(b[0], b[1]), Kernel::Point_2(c[0], c[1])));
    const int o3 = Orient3DSign(a, b, c, d);
    const int e3 = static_cast<int>(
      CGAL::orientation(Kernel::Point_3(a[0], a[1], a[2]), Kernel::Point_3(b[0], b[1], b[2]),
        Kernel::Point_3(c[0], c[1], c[2]), Kernel::Point_3(d[0], d[1], d[2])));
    const int d3 = Det3Sign(a, b, c, value);
    const int f3 = static_cast<int>(
      CGAL::orientation(Kernel::Point_3(0, 0, 0), Kernel::Point_3(a[0], a[1], a[2]),
        Kernel::Point_3(b[0], b[1], b[2]), Kernel::Point_3(c[0], c[1], c[2])));
    disagreements += (o2 != e2) + (o3 != e3) + (d3 != f3);
    // The walk's edge sides: where the exact sign is not a tie, it must be CGAL's.
    PredicateCounters counters;
    const int os = OrthoSide(a, b, 1, 2, c[0], c[1], value, counters);
    const int es = static_cast<int>(CGAL::orientation(
      Kernel::Point_2(a[0], a[1]), Kernel::Point_2(b[0], b[1]), Kernel::Point_2(c[0], c[1])));
    disagreements += es != 0 && os != es;
    const double u = d[0] * 0.5, v = d[1] * 0.5;
    const int ps = PerspectiveSide(a, b, 1, 2, u, v, value, counters);
    const int fs =
      static_cast<int>(CGAL::orientation(Kernel::Point_3(0, 0, 0), Kernel::Point_3(u, v, 1.0),
        Kernel::Point_3(a[0], a[1], a[2]), Kernel::Point_3(b[0], b[1], b[2])));
    disagreements += fs != 0 && ps != fs;
    zeros += (e2 == 0) + (e3 == 0) + (f3 == 0);
  }
  std::printf(
    "predicates vs CGAL: %lld disagreements, %lld exact zeros seen\n", disagreements, zeros);
  MERAY_CHECK(disagreements == 0);
  MERAY_CHECK(zeros > 1000); // the lattice cases really exercise ties
#else
  std::printf("CGAL not found at configure time: cannot validate the predicates\n");
  ++meraytest::Failures();
#endif
}

void test02_sides_antisymmetric_never_zero()
{
  std::mt19937_64 rng(42);
  PredicateCounters counters;
  long long bad = 0;
  for (int trial = 0; trial < 100000; ++trial)
  {
    const int kind = trial % 4 == 1 ? 2 : trial % 4;
    double a[3], b[3];
    RandomPoint(rng, kind, a);
    RandomPoint(rng, kind, b);
    if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2])
    {
      continue;
    }
    double o[3];
    RandomPoint(rng, kind, o);
    double v1, v2;
    const int s1 = OrthoSide(a, b, 1, 2, o[0], o[1], v1, counters);
    const int s2 = OrthoSide(b, a, 2, 1, o[0], o[1], v2, counters);
    bad += (s1 == 0) + (s1 != -s2);
    const double u = o[0] * 0.5, v = o[1] * 0.5;
    const int p1 = PerspectiveSide(a, b, 1, 2, u, v, v1, counters);
    const int p2 = PerspectiveSide(b, a, 2, 1, u, v, v2, counters);
    bad += (p1 == 0) + (p1 != -p2);
  }
  MERAY_CHECK(bad == 0);
  MERAY_CHECK(counters.SymbolicTies > 0);
}

void test03_symbolic_ties()
{
  PredicateCounters counters;
  double v;
  // Ray x = 0, y = 0 along +z; edge from (0,-1,0) to (0,1,0) passes through the ray: the
  // perturbed ray (eps, eps^2) lies at x > 0, i.e. left of the upward edge... orient2d(a,b,o')
  // = eps * (a_y - b_y) = -2 eps < 0.
  const double a[3] = { 0, -1, 0 }, b[3] = { 0, 1, 0 };
  MERAY_CHECK(OrthoSide(a, b, 0, 1, 0.0, 0.0, v, counters) == -1);
  MERAY_CHECK(OrthoSide(b, a, 1, 0, 0.0, 0.0, v, counters) == 1);
  // An edge parallel to the ray, at y = 1 above it: eps^4 term (a_y - o_y)(b_z - a_z) > 0.
  const double c[3] = { 0, 1, 0 }, d[3] = { 0, 1, 5 };
  MERAY_CHECK(OrthoSide(c, d, 0, 1, 0.0, 0.0, v, counters) == 1);
  // The ray runs along the edge itself: eps^6 term a_z - b_z.
  const double e[3] = { 0, 0, 0 }, f[3] = { 0, 0, 5 };
  MERAY_CHECK(OrthoSide(e, f, 0, 1, 0.0, 0.0, v, counters) == -1);
  // Perspective: the eye at the origin and an edge on a line through it.
  const double g[3] = { 1, 1, 2 }, h[3] = { 2, 2, 4 };
  const int s = PerspectiveSide(g, h, 0, 1, 0.5, 0.5, v, counters);
  MERAY_CHECK(s == -PerspectiveSide(h, g, 1, 0, 0.5, 0.5, v, counters));
  MERAY_CHECK(s != 0);
  MERAY_CHECK(counters.SymbolicTies == 6);
}

void test04_cancelling_top_component()
{
  // Regression: the expansion sum kept a zero running sum as its top component when it
  // cancelled exactly (1 + 2^-60 - 1), so its sign read 0 instead of +1 ...
  const double terms[3][3] = { { 1.0, 1.0, 1.0 }, { 0x1p-60, 1.0, 1.0 }, { -1.0, 1.0, 1.0 } };
  MERAY_CHECK(ExactSignOfSumOfProducts(terms, 3) == 1);
  const double negative[3][3] = { { 1.0, 1.0, 1.0 }, { -0x1p-60, 1.0, 1.0 }, { -1.0, 1.0, 1.0 } };
  MERAY_CHECK(ExactSignOfSumOfProducts(negative, 3) == -1);
  // ... which lost a perspective ray aimed at the vertex (0, 1, 1) of a hexahedron
  // (TestCells test09): d . (a x b) = +1.635e-16 exactly, Det3Sign said 0, symbolic
  // perturbation then -1, and the walk found no exit.
  const double u = -0x1.64dcb1b7c4e6p-2, v = -0x1.32b2542613489p-7;
  const double a[3] = { -0x1p+1, -0x1p+0, 0x1.2p+3 };
  const double b[3] = { -0x1.7f82526830f8p+1, -0x1.49990380e35d8p-4, 0x1.131d97010f07ap+3 };
  const double d[3] = { u, v, 1.0 };
  double value;
  MERAY_CHECK(Det3Sign(d, a, b, value) == 1);
  PredicateCounters counters;
  MERAY_CHECK(PerspectiveSide(a, b, 0, 4, u, v, value, counters) == 1);
  MERAY_CHECK(PerspectiveSide(b, a, 4, 0, u, v, value, counters) == -1);
}

void test05_ray_frame_sides_near_edges()
{
  // The walk evaluates edge sides in the ray's frame (RayPoint: a_x - u a_z, a_y - v a_z for
  // perspective rays, a - o for parallel ones), a vertex's RayPoint reused for all its edges,
  // with the bounds of ExactPredicates.h. Rays aimed at a point of an edge and moved by 0-64
  // ulps, edges near and far from the eye (z up to 1e6) and off-centre: the sign must be
  // CGAL's; the value antisymmetric bit for bit, the same through cached RayPoints, and
  // within 2^-29 (relative) of the exact value; within 4 eps where it was refined.
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  std::uniform_int_distribution<int> ulps(0, 64), decade(0, 6);
  PredicateCounters counters;
  long long wrongSigns = 0, asymmetric = 0, uncached = 0, inaccurate = 0, checked = 0;
  double worst = 0.0, worstRefined = 0.0;
  for (int trial = 0; trial < 100000; ++trial)
  {
    const double z = std::pow(10.0, decade(rng)), shift = 10.0 * unit(rng) * z;
    double a[3], b[3];
    for (int i = 0; i < 2; ++i)
    {
      a[i] = shift * (i + 1) * 0.3 + unit(rng) * z;
      b[i] = a[i] + unit(rng) * (trial % 3 == 0 ? 1e-6 : 1.0) * z;
    }
    a[2] = z * (2.0 + fraction(rng));
    b[2] = a[2] + unit(rng) * z;
    const double t = fraction(rng);
    const double q[3] = { a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
      a[2] + t * (b[2] - a[2]) };
    const bool perspective = trial % 2 == 0;
    double u = perspective ? q[0] / q[2] : q[0], v = perspective ? q[1] / q[2] : q[1];
    const double towards = unit(rng) > 0.0 ? 1e300 : -1e300;
    for (int k = ulps(rng); k > 0; --k)
    {
      u = std::nextafter(u, towards);
    }
    double value, reversed, cached;
    int sign, back, viaPoints;
    if (perspective)
    {
      sign = PerspectiveSide(a, b, 1, 2, u, v, value, counters);
      back = PerspectiveSide(b, a, 2, 1, u, v, reversed, counters);
      viaPoints = PerspectiveSide(PerspectiveRayPoint(a, u, v), PerspectiveRayPoint(b, u, v), a, b,
        1, 2, u, v, cached, counters);
    }
    else
    {
      sign = OrthoSide(a, b, 1, 2, u, v, value, counters);
      back = OrthoSide(b, a, 2, 1, u, v, reversed, counters);
      viaPoints = OrthoSide(
        OrthoRayPoint(a, u, v), OrthoRayPoint(b, u, v), a, b, 1, 2, u, v, cached, counters);
    }
    asymmetric += back != -sign || reversed != -value;
    uncached += viaPoints != sign || cached != value;
    // The exact value: d . (a x b) with d = (u, v, 1), or (a - o) x (b - o).
    double exact = 0.0;
    int exactSign;
    if (perspective)
    {
      const double terms[6][3] = { { u, a[1], b[2] }, { -u, a[2], b[1] }, { v, a[2], b[0] },
        { -v, a[0], b[2] }, { a[0], b[1], 1.0 }, { -a[1], b[0], 1.0 } };
      exactSign = ExactSignOfSumOfProducts(terms, 6, &exact);
    }
    else
    {
      const double terms[6][3] = { { a[0], b[1], 1.0 }, { -a[0], v, 1.0 }, { -u, b[1], 1.0 },
        { -a[1], b[0], 1.0 }, { a[1], u, 1.0 }, { v, b[0], 1.0 } };
      exactSign = ExactSignOfSumOfProducts(terms, 6, &exact);
    }
#ifdef MERAY_HAVE_CGAL
    const int cgal = perspective
      ? static_cast<int>(CGAL::orientation(Kernel::Point_3(0, 0, 0), Kernel::Point_3(u, v, 1.0),
          Kernel::Point_3(a[0], a[1], a[2]), Kernel::Point_3(b[0], b[1], b[2])))
      : static_cast<int>(CGAL::orientation(
          Kernel::Point_2(a[0], a[1]), Kernel::Point_2(b[0], b[1]), Kernel::Point_2(u, v)));
    wrongSigns += exactSign != cgal;
#endif
    if (exactSign != 0)
    {
      ++checked;
      wrongSigns += sign != exactSign;
      const double error = std::fabs(value - exact) / std::fabs(exact);
      worst = std::max(worst, error);
      inaccurate += error > 0x1p-29;
      // Values the filter left within SideRefineFactor bounds are refined to about an ulp.
      double magnitude;
      const RayPoint pa = perspective ? PerspectiveRayPoint(a, u, v) : OrthoRayPoint(a, u, v);
      const RayPoint pb = perspective ? PerspectiveRayPoint(b, u, v) : OrthoRayPoint(b, u, v);
      const double filtered = RaySideValue(pa, pb, magnitude);
      if (std::fabs(filtered) <=
        SideRefineFactor * (perspective ? PerspectiveSideBound : OrthoSideBound) * magnitude)
      {
        worstRefined = std::max(worstRefined, error);
      }
    }
  }
  std::printf("ray-frame sides near edges: %lld checked, %lld wrong signs, %lld asymmetric, "
              "%lld differ through RayPoints, %lld above 2^-29 (worst relative error %.2e, "
              "%.2e where refined); %llu exact, %llu refined\n",
    checked, wrongSigns, asymmetric, uncached, inaccurate, worst, worstRefined,
    static_cast<unsigned long long>(counters.ExactCalls),
    static_cast<unsigned long long>(counters.RefinedValues));
  MERAY_CHECK(checked > 90000);
  MERAY_CHECK(wrongSigns == 0 && asymmetric == 0 && uncached == 0 && inaccurate == 0);
  MERAY_CHECK(counters.ExactCalls > 1000 && counters.RefinedValues > 1000);
  MERAY_CHECK(worstRefined <= 4.0 * 1.1102230246251565e-16);
}
#ifdef MERAY_HAVE_CGAL
// The ray's crossing depth of the plane of (a, b, c), exactly: parallel rays x = p, y = q
// towards +z, perspective ones from the origin along (p, q, 1); false when the plane contains
// the ray's direction.
bool ExactCrossingDepth(bool perspective, double p, double q, const double* a, const double* b,
  const double* c, CGAL::Exact_rational& t)
{
  using Q = CGAL::Exact_rational;
  const Q o[3] = { perspective ? Q(0) : Q(p), perspective ? Q(0) : Q(q), Q(0) };
  const Q d[3] = { perspective ? Q(p) : Q(0), perspective ? Q(q) : Q(0), Q(1) };
  Q u[3], w[3], r[3];
  for (int i = 0; i < 3; ++i)
  {
    u[i] = Q(b[i]) - Q(a[i]);
    w[i] = Q(c[i]) - Q(a[i]);
    r[i] = Q(a[i]) - o[i];
  }
  const Q n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
    u[0] * w[1] - u[1] * w[0] };
  const Q den = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
  if (den == 0)
  {
    return false;
  }
  t = (n[0] * r[0] + n[1] * r[1] + n[2] * r[2]) / den;
  return true;
}
#endif

void test06_crossing_depths_and_cell_volumes()
{
#ifdef MERAY_HAVE_CGAL
  // CompareCrossingDepths (the exit among several crossed triangles of a non-tetrahedral cell)
  // against exact rationals: pairs of triangles through nearly the same point of the ray
  // (one corner moved by 1e-13 ... 1e-17, or not at all: exact ties), far from the origin too.
  std::mt19937_64 rng(1414);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  long long wrong = 0, ties = 0;
  for (int trial = 0; trial < 20000; ++trial)
  {
    const bool perspective = trial % 2 == 1;
    const double shift = trial % 3 == 2 ? 1e6 : 0.0;
    const double p = perspective ? 0.3 * u(rng) : shift + u(rng);
    const double q = perspective ? 0.3 * u(rng) : shift + u(rng);
    const double t = 5.0 + u(rng);
    const double x[3] = { perspective ? p * t : p, perspective ? q * t : q, t };
    double tri[2][3][3];
    for (int k = 0; k < 3; ++k)
    {
      for (int i = 0; i < 3; ++i)
      {
        tri[0][k][i] = x[i] + u(rng);
        tri[1][k][i] = tri[0][k][i];
      }
    }
    const int mode = trial % 5;
    if (mode < 4)
    {
      const double size = std::ldexp(1.0, -43 - 3 * mode); // ~1e-13 ... 1e-17 (relative)
      tri[1][trial % 3][2] += size * u(rng) * (1.0 + std::fabs(x[2]));
    }
    const double* a[3] = { tri[0][0], tri[0][1], tri[0][2] };
    const double* b[3] = { tri[1][0], tri[1][1], tri[1][2] };
    const int got = CompareCrossingDepths(perspective, p, q, a[0], a[1], a[2], b[0], b[1], b[2]);
    CGAL::Exact_rational ta, tb;
    if (!ExactCrossingDepth(perspective, p, q, a[0], a[1], a[2], ta) ||
      !ExactCrossingDepth(perspective, p, q, b[0], b[1], b[2], tb))
    {
      wrong += got == 2 ? 0 : 1;
      continue;
    }
    const int expected = ta < tb ? -1 : (ta > tb ? 1 : 0);
    ties += expected == 0 ? 1 : 0;
    wrong += got == expected ? 0 : 1;
  }
  // Against a given depth (an entry crossed only symbolically): the plane z = 0.1 (as a
  // double) tilted about the ray x = 0.25, y = 0.5, so its crossing is that double exactly.
  {
    const double a[3] = { 0.25, 0.0, 0.1 }, b[3] = { 0.25, 1.0, 0.1 }, c[3] = { 1.25, 0.0, 0.7 };
    const double* tri[3] = { a, b, c };
    const double z = 0.1, above = std::nextafter(z, 1.0), below = std::nextafter(z, 0.0);
    MERAY_CHECK(CompareCrossingDepths(false, 0.25, 0.5, tri, 0.0, nullptr, z) == 0);
    MERAY_CHECK(CompareCrossingDepths(false, 0.25, 0.5, tri, 0.0, nullptr, above) == -1);
    MERAY_CHECK(CompareCrossingDepths(false, 0.25, 0.5, nullptr, below, tri, 0.0) == -1);
  }
  std::printf("crossing depths: 20000 pairs, %lld exact ties, %lld wrong\n", ties, wrong);
  MERAY_CHECK(wrong == 0);
  MERAY_CHECK(ties > 1000);

  // SurfaceVolumeSign (a non-tetrahedral cell's entering sign) on the triangulated surface of
  // a box of thickness 1e-10 ... 1e-300 relative to its size, and exactly 0, offset by 1e6:
  // the sign of the thickness, 0 for a flat one.
  for (int e = 10; e <= 300; e += 10)
  {
    for (double sign : { 1.0, -1.0, 0.0 })
    {
      const double h = sign * std::ldexp(1.0, -e) * 1e6;
      double pts[8][3];
      for (int k = 0; k < 8; ++k)
      {
        pts[k][0] = 1e6 + ((k & 1) ? 1.0 : 0.0);
        pts[k][1] = 1e6 + ((k & 2) ? 1.0 : 0.0);
        pts[k][2] = 1e6 + ((k & 4) ? h : 0.0);
      }
      // Outward triangles of the box (corner bits x = 1, y = 2, z = 4).
      const int faces[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 }, { 2, 6, 7, 3 },
        { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
      const double* corners[36];
      for (int f = 0; f < 6; ++f)
      {
        const int* v = faces[f];
        const int tris[2][3] = { { v[0], v[1], v[2] }, { v[0], v[2], v[3] } };
        for (int t = 0; t < 2; ++t)
        {
          for (int k = 0; k < 3; ++k)
          {
            corners[3 * (2 * f + t) + k] = pts[tris[t][k]];
          }
        }
      }
      double value;
      const int got = SurfaceVolumeSign(pts[0], corners, 12, value);
      const int expected = (1e6 + h) - 1e6 == 0.0 ? 0 : (sign > 0.0 ? 1 : -1);
      MERAY_CHECK(got == expected);
    }
  }
#endif
}
// The lanes refine side values themselves (VectorKernel.h's RefinedSide): bit for bit the exact
// path's double-double values, parallel and perspective, in both orders of the ids (the exact
// path evaluates from the lower one), on rays aimed at an edge and moved by a few ulps.
void test07_lanes_refine_as_the_exact_path()
{
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  std::uniform_real_distribution<double> offset(6.0, 15.0);
  std::uniform_int_distribution<int> decade(0, 6);
  for (const bool perspective : { false, true })
  {
    std::vector<double> a, b, p, q, expected;
    std::vector<std::int64_t> aIds, bIds;
    long long trials = 0;
    while (expected.size() < 20000 && trials < 10000000)
    {
      ++trials;
      const double z = std::pow(10.0, decade(rng)), shift = 10.0 * unit(rng) * z;
      double ea[3], eb[3];
      for (int i = 0; i < 2; ++i)
      {
        ea[i] = shift * (i + 1) * 0.3 + unit(rng) * z;
        eb[i] = ea[i] + unit(rng) * z;
      }
      ea[2] = z * (2.0 + fraction(rng));
      eb[2] = ea[2] + unit(rng) * z;
      const double t = fraction(rng);
      const double at[3] = { ea[0] + t * (eb[0] - ea[0]), ea[1] + t * (eb[1] - ea[1]),
        ea[2] + t * (eb[2] - ea[2]) };
      double u = perspective ? at[0] / at[2] : at[0], v = perspective ? at[1] / at[2] : at[1];
      // Off the edge by 1e-15 to 1e-6 of its scale: mostly within the refining band.
      u += (unit(rng) > 0.0 ? 1.0 : -1.0) * std::pow(10.0, -offset(rng)) * std::fabs(u);
      const std::int64_t ia = expected.size() % 2 ? 7 : 3, ib = 5;
      PredicateCounters counters;
      double value;
      if (perspective)
      {
        PerspectiveSide(ea, eb, ia, ib, u, v, value, counters);
      }
      else
      {
        OrthoSide(ea, eb, ia, ib, u, v, value, counters);
      }
      if (counters.RefinedValues == 1 && counters.ExactCalls == 0)
      {
        a.insert(a.end(), ea, ea + 3);
        b.insert(b.end(), eb, eb + 3);
        aIds.push_back(ia);
        bIds.push_back(ib);
        p.push_back(u);
        q.push_back(v);
        expected.push_back(value);
      }
    }
    MERAY_CHECK(expected.size() == 20000);
    const int n = static_cast<int>(expected.size());
    std::printf("%s: %d refined values in %lld trials\n", perspective ? "perspective" : "parallel",
      n, trials);
    auto differing = [&](auto refine)
    {
      std::vector<double> got(n);
      refine(perspective, n, a.data(), b.data(), aIds.data(), bIds.data(), p.data(), q.data(),
        got.data());
      long long wrong = 0;
      for (int k = 0; k < n; ++k)
      {
        wrong += std::memcmp(&got[k], &expected[k], sizeof(double)) != 0;
      }
      return wrong;
    };
    if (detail::VectorWalkSupported())
    {
      const long long wrong = differing(detail::RefineSideValues<detail::NarrowLanes>);
      std::printf("%s refinements in four lanes: %d, %lld differ\n",
        perspective ? "perspective" : "parallel", n, wrong);
      MERAY_CHECK(wrong == 0);
    }
    if (detail::WideVectorWalkSupported())
    {
      const long long wrong = differing(detail::RefineSideValues<detail::WideLanes>);
      std::printf("%s refinements in eight lanes: %d, %lld differ\n",
        perspective ? "perspective" : "parallel", n, wrong);
      MERAY_CHECK(wrong == 0);
    }
  }
}

} // namespace

int main()
{
  test01_against_cgal();
  test02_sides_antisymmetric_never_zero();
  test03_symbolic_ties();
  test04_cancelling_top_component();
  test05_ray_frame_sides_near_edges();
  test06_crossing_depths_and_cell_volumes();
  test07_lanes_refine_as_the_exact_path();
  return Finish("TestPredicates");
}
