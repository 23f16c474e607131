/**
 * The literal cases the degenerate-ray suite (TestRobustness) and the reviews once found wrong,
 * judged by the exact oracle (ExactOracle.h, CGAL) as the suite judges its rays: an exact
 * determinant read as a tie (the predicate and the ray), a flat boundary layer that hid the
 * mesh, needles and 1e-13 layers of aspect up to 1e13, a cell of zero length along the ray that
 * kept the scalar before it, a face plane through a perspective eye. Each keeps its literal
 * coordinates, so that a regression names the very ray.
 */
#ifdef MERAY_HAVE_CGAL
#include "RobustnessScenes.h"

using namespace meray;
using namespace meraytest;

namespace
{
void test11_bad_cases()
{
  // Found by the fuzzer (seed 2026, scene 0): the exact sum of products cancelled its top
  // component to an exact zero and kept it as the expansion's largest component, so a
  // nonzero determinant (-2.3e-18) was read as an exact tie and broken symbolically; the
  // inconsistent edge signs lost the ray. Literal view-space coordinates and direction.
  {
    const double a[3] = { -0x1p+0, -0x1p-2, 0x1.4p+2 };
    const double b[3] = { -0x1.6aaaaaaaaaaaap-1, -0x1.2aaaaaaaaaaacp-2, 0x1.4p+2 };
    const double d[3] = { -0x1.2222222222222p-3, -0x1.dddddddddddep-5, 1.0 };
    double value;
    MERAY_CHECK(Det3Sign(d, a, b, value) == -1); // CGAL: -1 (exact value -2.312964634635747e-18)
    PredicateCounters counters;
    MERAY_CHECK(PerspectiveSide(a, b, 21, 88, d[0], d[1], value, counters) == -1);
    const double terms[6][3] = { { d[0], a[1], b[2] }, { -d[0], a[2], b[1] }, { d[1], a[2], b[0] },
      { -d[1], a[0], b[2] }, { d[2], a[0], b[1] }, { -d[2], a[1], b[0] } };
    MERAY_CHECK(ExactSignOfSumOfProducts(terms, 6) == -1);
  }
#ifdef MERAY_HAVE_TETGEN
  {
    // The ray itself: TetGen box "pq1.4a0.02Q", perspective, sheared view; it passes within
    // 1e-17 of boundary vertex 88 = (0.29166666666666669, 0.70833333333333326, 0).
    Tally t;
    Judge judge(TetGenBox(false, "pq1.4a0.02Q"));
    const double m[16] = { 1, 0, 2, -1, 0, 1, -0.0, -1, 0, 0, 1, 5, 0, 0, 0, 1 };
    judge.SetView(m);
    oracle::Ray r;
    r.Perspective = true;
    r.X = -0.14166666666666666;
    r.Y = -0.058333333333333348;
    Judge1(judge, r, "bad case: near a boundary vertex", t);
    Report("bad cases (literal coordinates)", t);
  }
#endif
}

void test12_flat_boundary_layer()
{
  // Regression (found by the fuzzer, seed 2026 scene 13): when the mesh's boundary is covered
  // by zero-volume cells, the rays that should enter through them got no entry at all (a flat
  // boundary cell was skipped in the entry-face setup, and the solid cells under it have no
  // boundary face there), so they silently missed the mesh: path length 0 instead of 1, and
  // no lost ray counted. Literal case: the 2 x 2 x 2 grid whose top layer (z planes 1 and 2)
  // has zero thickness, seen from above (view = diag(1, -1, -1)), ray x = 0.625, y = -0.375.
  Tally t;
  for (bool five : { true, false })
  {
    Judge judge(MakeSquashedGrid(2, five, 2, 0.0, 0, 0.0));
    const double m[16] = { 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1 };
    judge.SetView(m);
    oracle::Ray r;
    r.X = 0.625;
    r.Y = -0.375;
    Judge1(judge, r, "bad case: flat boundary layer", t);
  }
  Report("flat boundary layer (literal coordinates)", t);
  MERAY_CHECK(t.Defects == 0);
}

bool test13_thin_cells_regressions()
{
  // Former known defects (run only with MERAY_KNOWN_DEFECTS=1 until fixed): crossing depths
  // come from barycentric weights of side values, whose relative error was ~eps * aspect in
  // cells of aspect 1e10 .. 1e13 seen edge-on. Side values near zero are now recomputed
  // exactly (SideRefineFactor, ExactPredicates.h); these rays are exact.
  Tally t;
  // Fuzzer, seed 2026 scene 14: in a 1e-10-wide needle column (aspect 1e10) on the boundary
  // the path length of this ray was 3.03e-8 (EME; ME 1.58e-10 here, but also 3.03e-8 with 5
  // tets per cube) instead of the exact 1.5792875635480457e-10.
  {
    Judge judge(MakeSquashedGrid(3, false, 0, 0.0, 1, 1e-10));
    const double m[16] = { -0.91655112262337624, 0.37581789946418842, 0.13672946302883532, 0,
      -0.24433299528021102, -0.79689454117392544, 0.55250382592756697, 0, 0.31659979001134675,
      0.4729904826627318, 0.82221929938140415, 0, 0, 0, 0, 1 };
    judge.SetView(m);
    oracle::Ray r;
    r.X = 1.1958184298611552;
    r.Y = -2.1144317105702095;
    Judge1(judge, r, "1e-10 needle", t);
  }
  // Fuzzer, seed 2026 scene 14: a 1e-13 top layer and a 1e-8 needle column meet in cells of
  // aspect ~1e13; perspective EME gave 2.3047574380436289 instead of 2.3023999928836982 (1e-3
  // relative), ME was right.
  {
    Judge judge(MakeSquashedGrid(3, true, 3, 1e-13, 1, 1e-8));
    const double m[16] = { 0.20856441574977458, -0.95817917587841406, 0.19594272478435792, -1.5,
      0.65341938146152223, 0.28559070894742145, 0.70105710102198593, -1.5, -0.72769773698521079,
      -0.018182790651400715, 0.6856569037869672, 7, 0, 0, 0, 1 };
    judge.SetView(m);
    oracle::Ray r;
    r.Perspective = true;
    r.X = -0.24619397395231452;
    r.Y = 0.049997919152010781;
    Judge1(judge, r, "1e-13 layer x 1e-8 needle", t);
  }
  // Long fuzz run, seed 7 scene 35: the same family inside a 1e-13-thin interior layer: this
  // parallel ray's length was 2.0479041551177621 (both modes) instead of 2.0479088030594594
  // (2.3e-6 relative); the perspective ray (eye outside, grazing a corner) got
  // 1.1852143114311635e-4 instead of 8.6928340746635294e-17.
  {
    Judge judge(MakeSquashedGrid(3, false, 2, 1e-13, 0, 0.0));
    const double m[16] = { -0.040742385877803988, 0.44495805090534196, 0.89462416182858784, 0,
      -0.57966131614164307, -0.73981595811358969, 0.34156274195147485, 0, 0.81383832335539619,
      -0.50466293806360574, 0.28806683665963162, 0, 0, 0, 0, 1 };
    judge.SetView(m);
    oracle::Ray r;
    r.X = 2.1751751333742679;
    r.Y = -2.6507668872447958;
    Judge1(judge, r, "1e-13 interior layer", t);
    const double mp[16] = { -0.75993272017076641, -0.12766443809540756, -0.63734139364993658,
      3.3079785737999465, -0.11267168182467914, -0.93980733919701609, 0.32259457110469625,
      0.2125312436322353, -0.64016197397897501, 0.31696049665093684, 0.69980618076302648,
      1.3000031637502292, 0, 0, 0, 1 };
    judge.SetView(mp);
    r.Perspective = true;
    r.X = 0.0076156745673313393;
    r.Y = -2.5454268528873638;
    Judge1(judge, r, "1e-13 interior layer, perspective", t);
  }
  std::printf("thin-cell regressions (needles, thin layers): %lld of %lld rays defective\n",
    t.Defects, t.Rays);
  return t.Defects == 0;
}
} // namespace

void test15_face_plane_through_the_eye()
{
  // Review finding (fuzz seed 4242 scene 171, a TetGen box seen from inside): ME took the exit
  // depth of a face whose plane passes (within rounding) through the eye from its cached
  // record, whose slopes were rounding noise: the face projects onto the line v = -1, and the
  // ray along it got 1.91 instead of 1.26 (EME was right). The two tets of that walk, in the
  // view frame (eye at the origin), and the two fuzz rays.
  Tally t;
  GridMesh g;
  g.Points = { -0.95999999999999996, 0.12, 0.87999999999999989, -0.70999999999999996, -0.13,
    0.12999999999999989, -0.20999999999999996, -0.13, 0.12999999999999989, -0.95999999999999996,
    -0.88, 0.87999999999999989, -0.70999999999999996, -0.63, 0.12999999999999989 };
  g.Cells = { 0, 1, 2, 3, 1, 2, 3, 4 };
  g.Scalars = { 0.0, 1.0, 2.0, 3.0, 4.0 };
  Judge judge(g);
  MERAY_CHECK(judge.Built);
  const double identity[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
  judge.SetView(identity);
  for (double x : { -1.6534653465346538, -1.1584158415841586 })
  {
    oracle::Ray r;
    r.Perspective = true;
    r.X = x;
    r.Y = -1.0000000000000002;
    Judge1(judge, r, "face plane through the eye", t);
  }
  std::printf("face plane through the eye: %lld rays, %lld defective\n", t.Rays, t.Defects);
  MERAY_CHECK(t.Rays == 2 && t.Defects == 0);
}

void test14_zero_length_cells_keep_the_scalar()
{
  // Review finding (regression): a cell of zero length along the ray (here the flat layer of a
  // squashed grid, across which the point scalars i + 2j + 3k jump by 3) did not move the
  // walk's transfer-function sample to its exit, so the next cell was integrated from the
  // scalar before the layer: 0.12 in alpha at a pixel of MakeSquashedGrid(6, true, 3, 0, 3,
  // 1e-7) in perspective. The image must be the limit of a thin layer's (the same grid with a
  // 1e-12-thick layer: ordinary cells; the old code differed by 1.5e-2), each traced segment
  // must start at the scalar its predecessor ended with (an invariant: Sample0 is at S0), and
  // Render() (the fused tetrahedral loop) must give TraceRay's colour and opacity (both halves
  // of the fix are caught separately: 595 broken chains without Integrate's, 1,699 differing
  // channels without RunTetra's).
  TransferFunction tf;
  tf.SetColor({ 0.0, 18.0, 36.0 }, { 0.1, 0.2, 0.9, 0.9, 0.9, 0.9, 0.9, 0.4, 0.1 }, true);
  tf.SetAttenuation({ 0.0, 36.0 }, { 0.02, 0.6 }, true);
  MERAY_CHECK(tf.Build());
  MeshRenderer scene(MakeSquashedGrid(6, true, 3, 0.0, 3, 1e-7), tf);
  MeshRenderer thin(MakeSquashedGrid(6, true, 3, 1e-12, 3, 1e-7), tf);
  View view;
  view.Type = Projection::Perspective;
  view.Width = view.Height = 48;
  view.X0 = view.Y0 = -0.3;
  view.DX = view.DY = 0.6 / 48;
  const double r[9] = { 0.8, 0.0, 0.6, 0.36, 0.8, -0.48, -0.48, 0.6, 0.64 };
  const double centre[3] = { 3.0, 3.0, 2.5 };
  for (int a = 0; a < 3; ++a)
  {
    double shift = 0.0;
    for (int b = 0; b < 3; ++b)
    {
      view.DataToView[4 * a + b] = r[3 * a + b];
      shift -= r[3 * a + b] * centre[b];
    }
    view.DataToView[4 * a + 3] = shift + (a == 2 ? 16.0 : 0.0);
  }
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    RenderOptions options;
    options.Mode = mode;
    options.Integrator = IntegratorType::Linear;
    std::vector<float> rgba(4 * view.Width * view.Height);
    MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), nullptr));
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
    std::vector<float> limit(rgba.size());
    MERAY_CHECK(thin.Render.Render(view, options, limit.data(), nullptr));
    MERAY_CHECK(thin.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(thin.Render.GetLastFrameStatistics().MissingRays == 0);
    double worstLimit = 0.0;
    for (std::size_t k = 0; k < rgba.size(); ++k)
    {
      worstLimit = std::max(worstLimit, static_cast<double>(std::fabs(rgba[k] - limit[k])));
    }
    long long rays = 0, zeroLength = 0, broken = 0, differ = 0;
    double worst = 0.0;
    for (int j = 0; j < view.Height; ++j)
    {
      for (int i = 0; i < view.Width; ++i)
      {
        std::vector<RaySegment> segments;
        double c[4], l;
        MERAY_CHECK(scene.Render.TraceRay(view, options, i, j, segments, c, l));
        rays += !segments.empty();
        for (std::size_t k = 0; k < segments.size(); ++k)
        {
          zeroLength += segments[k].T1 == segments[k].T0 && segments[k].S1 != segments[k].S0;
          broken += k > 0 && segments[k].S0 != segments[k - 1].S1;
        }
        for (int ch = 0; ch < 4; ++ch)
        {
          const double d = std::fabs(c[ch] - rgba[4 * (j * view.Width + i) + ch]);
          worst = std::max(worst, d);
          differ += d > 1e-6;
        }
      }
    }
    std::printf("zero-length cells (%s): %lld rays, %lld zero-length cells with a scalar jump, "
                "image - 1e-12 layer's %.2e, %lld broken scalar chains, %lld channels Render != "
                "TraceRay (worst %.2e)\n",
      mode == TraversalMode::EME ? "EME" : "ME", rays, zeroLength, worstLimit, broken, differ,
      worst);
    MERAY_CHECK(rays > 1000 && zeroLength > 100);
    MERAY_CHECK(worstLimit <= 1e-5);
    MERAY_CHECK(broken == 0 && differ == 0);
  }
}

int main()
{
  test11_bad_cases();
  test12_flat_boundary_layer();
  MERAY_CHECK(test13_thin_cells_regressions());
  test14_zero_length_cells_keep_the_scalar();
  test15_face_plane_through_the_eye();
  std::printf("judged %lld rays, %lld defective, %lld with per-cell depths off by 1e-9 .. %.1e "
              "of the extent (path lengths exact)\n",
    Totals().Rays, Totals().Defects, Totals().Attribution, Totals().AttributionMax);
  return Finish("TestRobustnessRegressions");
}
#else
#include <cstdio>
int main()
{
  std::printf("CGAL not found at configure time: no exact oracle, nothing judged\n");
  return 1;
}
#endif
