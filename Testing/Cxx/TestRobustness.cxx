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
 * determinism across thread counts and Render() = TraceRay() per pixel. The literal rays and
 * scenes that once failed (the fuzzer's and the reviews' finds) are TestRobustnessRegressions.
 *
 * Fuzzing: fixed seeds, MERAY_FUZZ_RAYS rays (default 6000, seconds); set it to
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
