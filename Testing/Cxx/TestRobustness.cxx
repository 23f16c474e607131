/**
 * Degenerate-ray stress suite judged by the exact oracle (ExactOracle.h, CGAL): every ray's
 * path length must be one of the exact answers (1e-9 relative, see Judge::Tolerance), every
 * positive-length segment must lie in its cell's exact interval, every cell the ray truly
 * crosses must be walked over its whole exact interval, depth never decreases, consecutive
 * cells share a face or the walk re-enters at a boundary face, and a walk that entered leaves
 * through a boundary face (watertight). Both traversal modes, parallel and perspective.
 *
 * Scenes: grids of 5 and 6 tets per cube along the three axes with rays on vertices, edge
 * midpoints and face planes; exact shear views along lines of edges; TetGen boxes (with and
 * without a cavity) under random rotations with rays aimed exactly at vertices and edge
 * midpoints; flat (zero-volume) and 1e-12-thin layers, 1e-9-wide needle columns; coordinates
 * offset by 1e6 and scaled by 1e-6; eyes inside the mesh; inconsistently oriented cells;
 * duplicated points (two parts touching along a plane) and unused duplicates. Then
 * determinism across thread counts and Render() = TraceRay() per pixel.
 *
 * Fuzzing: fixed seeds, MERAY_FUZZ_RAYS rays (default 6000, about 10 s here); set it to
 * millions for a long run (`MERAY_FUZZ_RAYS=5000000 bin/TestRobustness`), or pass
 * `--fuzz-rays N` (and `--fuzz-seed S`). Failures print literal coordinates.
 */
#ifdef MERAY_HAVE_CGAL
#include "RobustnessScenes.h"

#include <chrono>
#include <cstdlib>
#include <cstring>

using namespace meray;
using namespace meraytest;

namespace
{
void test01_oracle_on_boxes()
{
  // The oracle itself: the inside length of axis rays through the grid [0, n]^3 is n for
  // every ray strictly inside the square and 0 or n (two perturbations differ) on its edges.
  Tally t;
  for (bool five : { true, false })
  {
    const int n = 3;
    Judge judge(MakeGrid(n, five));
    double m[16];
    AxisMatrix(2, m);
    judge.SetView(m);
    const long long bad = CheckBoxLattice(judge, n, true, t.Rays);
    std::printf("oracle on the %s grid: %lld wrong answers\n", five ? "5-tet" : "6-tet", bad);
    MERAY_CHECK(bad == 0);
  }
}

void test02_axis_lattice()
{
  // Rays along each axis with centres on vertices, edge midpoints and face centres.
  for (bool five : { true, false })
  {
    Tally t;
    const int n = 4;
    Judge judge(MakeGrid(n, five));
    MERAY_CHECK(judge.Built);
    for (int axis = 0; axis < 3; ++axis)
    {
      double m[16];
      AxisMatrix(axis, m);
      judge.SetView(m);
      LatticeRays(judge, -0.5, n + 0.5, 0.25, "axis lattice", t);
    }
    Report(
      five ? "axis views, 5 tets/cube, lattice rays" : "axis views, 6 tets/cube, lattice rays", t);
  }
}

void test03_oblique_edge_lines()
{
  // Exact shear views whose rays run exactly along the lines of grid edges and face and cube
  // diagonals, with rays on the projected vertex lattice and halfway between.
  const int dirs[][3] = { { 1, 1, 0 }, { 1, 0, 1 }, { 0, 1, 1 }, { 1, 1, 1 }, { 1, -1, 0 },
    { -1, 1, 1 }, { 1, 2, 0 }, { 2, 1, 1 } };
  for (bool five : { true, false })
  {
    Tally t;
    const int n = 3;
    Judge judge(MakeGrid(n, five));
    for (const auto& d : dirs)
    {
      double m[16];
      ShearAlong(d, m);
      judge.SetView(m);
      LatticeRays(judge, -2.0 * n, 2.0 * n, 0.5, "shear lattice", t);
    }
    Report(five ? "shear views along edge lines, 5 tets/cube"
                : "shear views along edge lines, 6 tets/cube",
      t);
  }
}

#ifdef MERAY_HAVE_TETGEN
void test04_tetgen_vertices_and_edges()
{
  // Rays aimed exactly (in the view frame the renderer walks in) at vertices and edge
  // midpoints of TetGen meshes under random rotations; parallel and perspective.
  for (bool cavity : { false, true })
  {
    Tally t;
    Judge judge(TetGenBox(cavity, "pq1.4a0.004Q"));
    MERAY_CHECK(judge.Built);
    const GridMesh g = TetGenBox(cavity, "pq1.4a0.004Q");
    std::mt19937_64 rng(cavity ? 41 : 40);
    for (int rotation = 0; rotation < 4; ++rotation)
    {
      double m[16];
      const double shift[3] = { 0.1, -0.2, 4.0 };
      RandomRotation(rng, m, shift);
      judge.SetView(m);
      const std::vector<double>& p = judge.GetViewPoints();
      const std::int64_t np = static_cast<std::int64_t>(p.size() / 3);
      const std::int64_t nc = static_cast<std::int64_t>(g.Cells.size() / 4);
      for (int r = 0; r < 60; ++r)
      {
        const std::int64_t v = static_cast<std::int64_t>(rng() % np);
        const std::int64_t c = static_cast<std::int64_t>(rng() % nc);
        const std::int64_t a = g.Cells[4 * c + rng() % 4],
                           b = g.Cells[4 * c + (rng() % 3 + 1 + 0) % 4];
        oracle::Ray vr, er, pv, pe;
        vr.X = p[3 * v];
        vr.Y = p[3 * v + 1];
        er.X = 0.5 * (p[3 * a] + p[3 * b]);
        er.Y = 0.5 * (p[3 * a + 1] + p[3 * b + 1]);
        pv.Perspective = pe.Perspective = true;
        pv.X = p[3 * v] / p[3 * v + 2];
        pv.Y = p[3 * v + 1] / p[3 * v + 2];
        const double mz = 0.5 * (p[3 * a + 2] + p[3 * b + 2]);
        pe.X = 0.5 * (p[3 * a] + p[3 * b]) / mz;
        pe.Y = 0.5 * (p[3 * a + 1] + p[3 * b + 1]) / mz;
        Judge1(judge, vr, "vertex ray", t);
        Judge1(judge, er, "edge-midpoint ray", t);
        Judge1(judge, pv, "perspective vertex ray", t);
        Judge1(judge, pe, "perspective edge-midpoint ray", t);
      }
    }
    Report(cavity ? "TetGen box with cavity: rays at vertices and edges"
                  : "TetGen box: rays at vertices and edges",
      t);
  }
}
#endif

void test05_slivers_and_needles()
{
  struct Case
  {
    int FlatK;
    double Thickness;
    int NeedleI;
    double Width;
    const char* What;
  };
  const Case cases[] = { { 2, 0.0, 0, 0.0, "flat layer (zero-volume tets)" },
    { 2, 1e-12, 0, 0.0, "1e-12 thin layer (slivers)" }, { 0, 0.0, 2, 1e-9, "1e-9 needle column" },
    { 2, 1e-15, 2, 1e-12, "thin layer and needle column" } };
  for (const Case& c : cases)
  {
    for (bool five : { true, false })
    {
      Tally t;
      const int n = 3;
      Judge judge(MakeSquashedGrid(n, five, c.FlatK, c.Thickness, c.NeedleI, c.Width));
      MERAY_CHECK(judge.Built);
      for (int axis = 0; axis < 3; ++axis)
      {
        double m[16];
        AxisMatrix(axis, m);
        judge.SetView(m);
        LatticeRays(judge, -0.25, n + 0.25, 0.25, c.What, t);
        // Rays threading the thin column / layer.
        for (int k = 0; k < 40; ++k)
        {
          oracle::Ray r;
          r.X = 1.0 + c.Width * (k % 5) * 0.25;
          r.Y = 1.0 + c.Thickness * (k / 5) * 0.125 + (k % 3) * 0.5;
          Judge1(judge, r, c.What, t);
        }
      }
      double m[16];
      const int d[3] = { 1, 1, 1 };
      ShearAlong(d, m);
      judge.SetView(m);
      LatticeRays(judge, -2.0 * n, 2.0 * n, 0.5, c.What, t);
      char label[128];
      std::snprintf(label, sizeof label, "%s, %d tets/cube", c.What, five ? 5 : 6);
      Report(label, t);
    }
  }
}

void test06_offset_and_scale()
{
  struct Case
  {
    double Scale, Offset;
    bool CentreDepth;
    const char* What;
  };
  // Centred depth: x, y stay at 1e6 (the side tests lose 12 digits), depths are near 0.
  // Uncentred: depths ~1e6 too, lengths then carry the depths' rounding (64 ulps allowed).
  const Case cases[] = { { 1e-6, 1e6, true, "offset 1e6, scale 1e-6 (depth centred)" },
    { 1e-6, 1e6, false, "offset 1e6, scale 1e-6" }, { 1.0, 1e6, false, "offset 1e6" },
    { 1e-6, 0.0, false, "scale 1e-6" } };
  for (const Case& c : cases)
  {
    Tally t;
    const int n = 3;
    Judge judge(MakeGrid(n, true, c.Scale, c.Offset));
    for (int axis = 0; axis < 3; ++axis)
    {
      double m[16];
      AxisMatrix(axis, m, c.CentreDepth ? -c.Offset : 0.0);
      judge.SetView(m);
      for (int j = -1; j <= 2 * n + 1; ++j)
      {
        for (int i = -1; i <= 2 * n + 1; ++i)
        {
          oracle::Ray r;
          r.X = c.Offset + c.Scale * 0.5 * i;
          r.Y = c.Offset + c.Scale * 0.5 * j;
          Judge1(judge, r, c.What, t);
        }
      }
    }
    Report(c.What, t);
  }
}

#ifdef MERAY_HAVE_TETGEN
void test07_eyes_inside()
{
  // Perspective eyes inside a TetGen box (random points, a vertex, an edge midpoint) and
  // inside the grid on its vertices, looking in random directions.
  Tally t;
  const GridMesh g = TetGenBox(true, "pq1.4a0.004Q");
  Judge judge(TetGenBox(true, "pq1.4a0.004Q"));
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int e = 0; e < 6; ++e)
  {
    double eye[3];
    if (e < 3)
    {
      eye[0] = 1.0 + 0.9 * u(rng);
      eye[1] = 0.5 + 0.45 * u(rng);
      eye[2] = 0.5 + 0.45 * u(rng);
      if (std::fabs(eye[0] - 1.0) < 0.3 && std::fabs(eye[1] - 0.5) < 0.3)
      {
        eye[0] += 0.5; // not inside the cavity
      }
    }
    else
    {
      // An interior vertex or the midpoint of an edge between interior vertices (an eye on
      // the boundary has no unique inside: TestTraversal checks those against chords).
      std::int64_t c, a, b;
      do
      {
        c = static_cast<std::int64_t>(rng() % (g.Cells.size() / 4));
        a = g.Cells[4 * c];
        b = g.Cells[4 * c + 1];
      } while (judge.IsBoundaryPoint(a) || judge.IsBoundaryPoint(b));
      for (int k = 0; k < 3; ++k)
      {
        eye[k] = e == 3 ? g.Points[3 * a + k] : 0.5 * (g.Points[3 * a + k] + g.Points[3 * b + k]);
      }
    }
    double m[16];
    const double zero[3] = { 0, 0, 0 };
    RandomRotation(rng, m, zero);
    // Translate so the eye is the view origin: shift = -R eye.
    for (int i = 0; i < 3; ++i)
    {
      m[4 * i + 3] = -(m[4 * i] * eye[0] + m[4 * i + 1] * eye[1] + m[4 * i + 2] * eye[2]);
    }
    judge.SetView(m);
    for (int r = 0; r < 50; ++r)
    {
      oracle::Ray ray;
      ray.Perspective = true;
      ray.X = 1.5 * u(rng);
      ray.Y = 1.5 * u(rng);
      Judge1(judge, ray, "eye inside", t);
    }
  }
  Report("perspective eyes inside a TetGen mesh", t);
}
#endif

// Lattice rays of an n^3 grid along the three axes and along the shear direction d.
void AxesAndShear(
  Judge& judge, int n, const int d[3], const char* axes, const char* shear, Tally& t)
{
  for (int axis = 0; axis < 3; ++axis)
  {
    double m[16];
    AxisMatrix(axis, m);
    judge.SetView(m);
    LatticeRays(judge, -0.25, n + 0.25, 0.25, axes, t);
  }
  double m[16];
  ShearAlong(d, m);
  judge.SetView(m);
  LatticeRays(judge, -2.0 * n, 2.0 * n, 0.5, shear, t);
}

void test08_inconsistent_orientation()
{
  for (bool five : { true, false })
  {
    Tally t;
    const int n = 3;
    Judge judge(Misorient(MakeGrid(n, five), five ? 5 : 6));
    const int d[3] = { 1, 1, 1 };
    AxesAndShear(judge, n, d, "misoriented", "misoriented shear", t);
    Report(five ? "inconsistently oriented cells, 5 tets/cube"
                : "inconsistently oriented cells, 6 tets/cube",
      t);
  }
}

void test09_duplicate_points()
{
  for (bool five : { true, false })
  {
    Tally t;
    const int n = 4;
    Judge judge(DuplicatePoints(MakeGrid(n, five), 2.0, 10, 9));
    MERAY_CHECK(judge.Built);
    const int d[3] = { 1, 1, 0 };
    AxesAndShear(judge, n, d, "duplicate points", "duplicate points shear", t);
    Report(five ? "duplicated points (two parts), 5 tets/cube"
                : "duplicated points (two parts), 6 tets/cube",
      t);
  }
}

void test10_threads_and_render_equals_trace()
{
  // Render() with 1, 2, 3 and 5 threads gives bitwise the same image and path lengths, and
  // each pixel's path length is the float of TraceRay's (0 ulp: the same walk).
  MeshRenderer scene(MakeGrid(4, true), ConstantAttenuation(-1e3, 1e3, 0.05));
  View view;
  view.Width = 37;
  view.Height = 29;
  view.X0 = view.Y0 = -0.5;
  view.DX = view.DY = 0.125;
  view.PixelOffset = 0.0; // pixel rays on the lattice
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    for (int v = 0; v < 2; ++v)
    {
      if (v == 1)
      {
        const int d[3] = { 1, 1, 1 };
        ShearAlong(d, view.DataToView);
        view.X0 = view.Y0 = -4.0;
        view.DX = view.DY = 0.25;
      }
      std::vector<float> ref, refLength;
      long long differ = 0, traceDiffer = 0;
      for (int threads : { 1, 2, 3, 5 })
      {
        RenderOptions options;
        options.Mode = mode;
        options.NumberOfThreads = threads;
        options.TileSize = threads == 3 ? 8 : 16;
        std::vector<float> rgba(4 * view.Width * view.Height), length(view.Width * view.Height);
        MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), length.data()));
        MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
        MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
        if (ref.empty())
        {
          ref = rgba;
          refLength = length;
          for (int j = 0; j < view.Height; ++j)
          {
            for (int i = 0; i < view.Width; ++i)
            {
              std::vector<RaySegment> segments;
              double c[4], l;
              scene.Render.TraceRay(view, options, i, j, segments, c, l);
              traceDiffer += static_cast<float>(l) != length[j * view.Width + i];
            }
          }
        }
        else
        {
          differ += std::memcmp(ref.data(), rgba.data(), 4 * rgba.size()) != 0;
          differ += std::memcmp(refLength.data(), length.data(), 4 * length.size()) != 0;
        }
      }
      MERAY_CHECK(differ == 0);
      MERAY_CHECK(traceDiffer == 0);
    }
  }
}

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

// Random seeded scenes and rays; returns the number of rays judged.
long long Fuzz(long long rays, std::uint64_t seed)
{
  std::mt19937_64 rng(seed);
  Tally t;
  long long done = 0;
  const auto start = std::chrono::steady_clock::now();
  int sceneIndex = 0;
  while (done < rays)
  {
    const int kind = static_cast<int>(rng() % 6);
    char mesh[160] = "";
    GridMesh g;
    const int n = 2 + static_cast<int>(rng() % 3);
    switch (kind)
    {
      case 0:
      case 1:
        g = MakeGrid(n, kind == 0);
        break;
      case 2:
      {
        // A flat (zero-thickness) layer anywhere, on the boundary too (test12's case).
        const bool flat = rng() & 1;
        const int flatK = 1 + static_cast<int>(rng() % n);
        const bool five = rng() & 1;
        // A layer, or a needle column (below).
        if (rng() & 1)
        {
          g = MakeSquashedGrid(n, five, flatK, flat ? 0.0 : 1e-13, 0, 0.0);
          std::snprintf(mesh, sizeof mesh, "MakeSquashedGrid(%d, %d, %d, %g, 0, 0.0)", n,
            five ? 1 : 0, flatK, flat ? 0.0 : 1e-13);
        }
        else
        {
          // A needle column 1e-8 or 1e-10 wide, alone or meeting a 1e-13 layer (aspect up to
          // 1e13: test13's cases, exact since side values near zero are refined).
          const int needleI = 1 + static_cast<int>(rng() % n);
          const double width = (rng() & 1) ? 1e-8 : 1e-10;
          const int layerK = (rng() & 1) ? 1 + static_cast<int>(rng() % n) : 0;
          const double thickness = layerK ? 1e-13 : 0.0;
          g = MakeSquashedGrid(n, five, layerK, thickness, needleI, width);
          std::snprintf(mesh, sizeof mesh, "MakeSquashedGrid(%d, %d, %d, %g, %d, %g)", n,
            five ? 1 : 0, layerK, thickness, needleI, width);
        }
        break;
      }
      case 3:
        g = Misorient(MakeGrid(n, rng() & 1), rng());
        break;
      case 4:
        g = DuplicatePoints(MakeGrid(n, rng() & 1), 1.0, 3, rng());
        break;
      default:
#ifdef MERAY_HAVE_TETGEN
        g = TetGenBox(rng() & 1, (rng() & 1) ? "pq1.4a0.02Q" : "pQ");
#else
        g = MakeGrid(n, true);
#endif
        break;
    }
    Judge judge(g);
    if (!judge.Built)
    {
      continue;
    }
    const std::int64_t np = static_cast<std::int64_t>(g.Points.size() / 3);
    const std::int64_t nc = static_cast<std::int64_t>(g.Cells.size() / 4);
    for (int v = 0; v < 4 && done < rays; ++v)
    {
      double m[16];
      RandomView(rng, m);
      // Perspective eyes: outside (depth shift) or inside (at a random vertex or point).
      const bool perspective = rng() % 3 == 0;
      if (perspective)
      {
        if (rng() & 1)
        {
          m[11] += 2.0 * n + 1.0;
          m[3] -= 0.5 * n;
          m[7] -= 0.5 * n;
        }
        else
        {
          const std::int64_t p = static_cast<std::int64_t>(rng() % np);
          const double* q = &g.Points[3 * p];
          double eye[3] = { q[0], q[1], q[2] };
          // Off the vertex, off every grid and diagonal plane: an eye on a boundary face has
          // no unique inside (eyes on vertices: test07, on the boundary: TestTraversal).
          eye[0] += 0.37, eye[1] += 0.21, eye[2] += 0.13;
          for (int i = 0; i < 3; ++i)
          {
            m[4 * i + 3] = -(m[4 * i] * eye[0] + m[4 * i + 1] * eye[1] + m[4 * i + 2] * eye[2]);
          }
        }
      }
      judge.SetView(m);
      const std::vector<double>& p = judge.GetViewPoints();
      for (int r = 0; r < 100 && done < rays; ++r, ++done)
      {
        // Aim: a vertex, an edge midpoint, a face centroid, a lattice point, or random.
        double target[3];
        const int aim = static_cast<int>(rng() % 5);
        const std::int64_t c = static_cast<std::int64_t>(rng() % nc);
        const std::int64_t* cv = &g.Cells[4 * c];
        const int count = aim == 0 ? 1 : aim == 1 ? 2 : aim == 2 ? 3 : 0;
        for (int k = 0; k < 3; ++k)
        {
          double s = 0.0;
          for (int q = 0; q < count; ++q)
          {
            s += p[3 * cv[(q + r) % 4] + k];
          }
          target[k] = count ? s / count : 0.0;
        }
        if (aim == 3)
        {
          target[0] = 0.5 * static_cast<double>(rng() % (4 * n + 3)) - 0.75 - n;
          target[1] = 0.5 * static_cast<double>(rng() % (4 * n + 3)) - 0.75 - n;
          target[2] = 1.0;
        }
        else if (aim == 4)
        {
          std::uniform_real_distribution<double> u(-1.5 * n, 1.5 * n);
          target[0] = u(rng);
          target[1] = u(rng);
          target[2] = 1.0;
        }
        oracle::Ray ray;
        ray.Perspective = perspective;
        if (perspective)
        {
          if (!(std::fabs(target[2]) > 1e-3))
          {
            target[2] = 1.0;
          }
          ray.X = target[0] / target[2];
          ray.Y = target[1] / target[2];
          if (aim >= 3)
          {
            ray.X = target[0] / (2.0 * n);
            ray.Y = target[1] / (2.0 * n);
          }
        }
        else
        {
          ray.X = target[0];
          ray.Y = target[1];
        }
        char what[256];
        std::snprintf(what, sizeof what, "fuzz seed %" PRIu64 " scene %d kind %d %s", seed,
          sceneIndex, kind, mesh);
        Judge1(judge, ray, what, t, true);
      }
    }
    ++sceneIndex;
  }
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz: seed %" PRIu64 ", %d scenes, %lld rays, %lld defective, %lld with per-cell "
              "depths off by up to %.1e of the extent (%.1f s)\n",
    seed, sceneIndex, t.Rays, t.Defects, t.Attribution, t.AttributionMax, seconds);
  MERAY_CHECK(t.Defects == 0);
  return t.Rays;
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

int main(int argc, char** argv)
{
  const FuzzOptions fuzz = ParseFuzzOptions(argc, argv, 6000, 1);
  if (!fuzz.Only)
  {
    test01_oracle_on_boxes();
    test02_axis_lattice();
    test03_oblique_edge_lines();
#ifdef MERAY_HAVE_TETGEN
    test04_tetgen_vertices_and_edges();
#endif
    test05_slivers_and_needles();
    test06_offset_and_scale();
#ifdef MERAY_HAVE_TETGEN
    test07_eyes_inside();
#endif
    test08_inconsistent_orientation();
    test09_duplicate_points();
    test10_threads_and_render_equals_trace();
    test11_bad_cases();
    test12_flat_boundary_layer();
    MERAY_CHECK(test13_thin_cells_regressions());
    test14_zero_length_cells_keep_the_scalar();
    test15_face_plane_through_the_eye();
  }
  Fuzz(fuzz.Rays, fuzz.Seed);
  std::printf("judged %lld rays, %lld defective, %lld with per-cell depths off by 1e-9 .. %.1e "
              "of the extent (path lengths exact)\n",
    Totals().Rays, Totals().Defects, Totals().Attribution, Totals().AttributionMax);
  return Finish("TestRobustness");
}
#else
#include <cstdio>
int main()
{
  std::printf("CGAL not found at configure time: no exact oracle, nothing judged\n");
  return 1;
}
#endif
