/**
 * Ray walks through one tetrahedron and through cubes split into 5 and 6 tetrahedra, with rays
 * exactly through vertices, along edges and within faces (parallel and perspective). The
 * accumulated path length must equal the exact chord length (relative 1e-12), consecutive
 * cells of a walk must share a face, and no ray may be lost.
 */
#include "TestHelpers.h"

#include <algorithm>
#include <cstdio>
#include <random>

using namespace meray;
using namespace meraytest;

namespace
{
struct Scene : MeshRenderer
{
  explicit Scene(GridMesh grid)
    : MeshRenderer(std::move(grid), ConstantAttenuation(-1e3, 1e3, 0.0))
  {
  }

  // Traces one ray in both modes; checks adjacency and returns the path length.
  double Trace(const View& view, const char* what)
  {
    double result = -1.0;
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      RenderOptions options;
      options.Mode = mode;
      options.NumberOfThreads = 1;
      std::vector<RaySegment> segments;
      double rgba[4], length = 0.0;
      const bool ok = this->Render.TraceRay(view, options, 0, 0, segments, rgba, length);
      if (!ok)
      {
        std::printf("lost ray: %s\n", what);
      }
      MERAY_CHECK(ok);
      MERAY_CHECK(this->Render.GetLastFrameStatistics().LostRays == 0);
      MERAY_CHECK(this->Render.GetLastFrameStatistics().MissingRays == 0);
      for (std::size_t k = 1; k < segments.size(); ++k)
      {
        // Depth never decreases; each step crosses a shared face (same entry = re-entry).
        MERAY_CHECK(segments[k].T0 >= segments[k - 1].T1 - 1e-12);
        const std::int64_t a = segments[k - 1].Cell, b = segments[k].Cell;
        MERAY_CHECK(a == b || SharedVertices(this->Mesh, a, b) == 3);
      }
      if (mode == TraversalMode::EME)
      {
        result = length;
      }
      else
      {
        MERAY_CHECK_CLOSE(length, result, 1e-12);
      }
    }
    return result;
  }
};

// Exact chord of the line o + t d through the box [lo, hi]^3 (slab method), times |d|.
double BoxChord(const double o[3], const double d[3], double lo, double hi)
{
  double t0 = -1e300, t1 = 1e300;
  for (int k = 0; k < 3; ++k)
  {
    if (d[k] == 0.0)
    {
      if (o[k] < lo || o[k] > hi)
      {
        return 0.0;
      }
      continue;
    }
    double a = (lo - o[k]) / d[k], b = (hi - o[k]) / d[k];
    if (a > b)
    {
      std::swap(a, b);
    }
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t1 > t0 ? (t1 - t0) * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) : 0.0;
}

void test01_single_tetrahedron()
{
  GridMesh g;
  g.Points = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  g.Cells = { 0, 1, 2, 3 };
  g.Scalars = { 0, 1, 2, 3 };
  Scene scene(g);
  // Chord of the ray (x, y) along +z: 1 - x - y inside the unit tet. The symbolic perturbation
  // moves a ray by (+eps, +eps^2): rays on the faces x = 0 or y = 0 count as inside, rays on
  // the slanted face as outside.
  struct Case
  {
    double X, Y, Chord;
    const char* What;
  };
  const Case cases[] = { { 0.25, 0.25, 0.5, "interior" }, { 0.0, 0.0, 1.0, "along edge v0-v3" },
    { 0.5, 0.0, 0.5, "within face y = 0" }, { 0.0, 0.5, 0.5, "within face x = 0" },
    { 1.0, 0.0, 0.0, "through vertex v1" }, { 0.5, 0.5, 0.0, "along the slanted face" },
    { 0.125, 0.375, 0.5, "interior (dyadic)" }, { 2.0, 2.0, 0.0, "miss" } };
  for (const Case& c : cases)
  {
    MERAY_CHECK_CLOSE(scene.Trace(OrthoRayAt(c.X, c.Y), c.What), c.Chord, 1e-12);
  }
}

void test02_cubes_parallel(bool five)
{
  const int n = 3;
  Scene scene(MakeGrid(n, five));
  MERAY_CHECK(scene.Mesh.GetNumberOfCells() == n * n * n * (five ? 5 : 6));
  // Rays on the vertex lattice, on edge midpoints and inside faces, all along +z.
  for (int j = 0; j <= 2 * n; ++j)
  {
    for (int i = 0; i <= 2 * n; ++i)
    {
      const double x = 0.5 * i, y = 0.5 * j;
      // Perturbed by (+eps, +eps^2): inside iff 0 <= x < n and 0 <= y < n.
      const double chord = (x < n && y < n) ? n : 0.0;
      MERAY_CHECK_CLOSE(scene.Trace(OrthoRayAt(x, y), "lattice"), chord, 1e-12);
    }
  }
  // Rays through random points of the face diagonals' planes x = y (split-face diagonals).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, n);
  for (int r = 0; r < 200; ++r)
  {
    const double x = u(rng);
    MERAY_CHECK_CLOSE(scene.Trace(OrthoRayAt(x, x), "diagonal plane"), n, 1e-12);
    const double y = u(rng);
    MERAY_CHECK_CLOSE(scene.Trace(OrthoRayAt(x, y), "random"), n, 1e-12);
  }
}

void test03_cubes_perspective(bool five)
{
  const int n = 3;
  Scene scene(MakeGrid(n, five));
  // Data [0,3]^3 shifted to [-1,2] x [-1,2] x [2,5] in eye space: the eye is outside.
  const double shift[3] = { -1.0, -1.0, 2.0 };
  const double eye[3] = { 1.0, 1.0, -2.0 }; // the eye in data coordinates
  // Directions through lattice vertices and edges: (u, v) dyadic so the rays are exact.
  for (int j = -4; j <= 4; ++j)
  {
    for (int i = -4; i <= 4; ++i)
    {
      const double d[3] = { 0.125 * i, 0.125 * j, 1.0 };
      const double expected = BoxChord(eye, d, 0.0, 3.0);
      const double got = scene.Trace(PerspectiveRayAt(d[0], d[1], shift), "perspective lattice");
      // Rays leaving exactly through a boundary edge or vertex are exact too; rays grazing a
      // boundary face plane are decided by the perturbation: there only 0 or the chord is right.
      const bool grazing = std::fabs(std::fabs(d[0]) * 2.0 - 1.0) < 1e-15 ||
        std::fabs(std::fabs(d[1]) * 2.0 - 1.0) < 1e-15;
      if (grazing)
      {
        MERAY_CHECK(std::fabs(got) <= 1e-12 || std::fabs(got - expected) <= 1e-12 * expected);
      }
      else
      {
        MERAY_CHECK_CLOSE(got, expected, 1e-12);
      }
    }
  }
}

// Exact length from the eye (inside the box) to the box's boundary along d.
double ChordFromInside(const double o[3], const double d[3], double lo, double hi)
{
  double t1 = 1e300;
  for (int k = 0; k < 3; ++k)
  {
    if (d[k] > 0.0)
    {
      t1 = std::min(t1, (hi - o[k]) / d[k]);
    }
    else if (d[k] < 0.0)
    {
      t1 = std::min(t1, (lo - o[k]) / d[k]);
    }
  }
  return t1 * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

void test05_eye_inside_the_mesh(bool five)
{
  const int n = 3;
  Scene scene(MakeGrid(n, five));
  // A generic eye, and eyes exactly on a vertex, an edge and a face of the grid.
  const double eyes[][3] = { { 1.4, 1.45, 1.55 }, { 1.0, 1.0, 1.0 }, { 1.0, 1.0, 1.5 },
    { 1.0, 1.5, 1.5 } };
  for (const auto& eye : eyes)
  {
    const double shift[3] = { -eye[0], -eye[1], -eye[2] };
    for (int j = -4; j <= 4; ++j)
    {
      for (int i = -4; i <= 4; ++i)
      {
        const double d[3] = { 0.25 * i, 0.25 * j, 1.0 };
        const double got = scene.Trace(PerspectiveRayAt(d[0], d[1], shift), "eye inside");
        MERAY_CHECK_CLOSE(got, ChordFromInside(eye, d, 0.0, n), 1e-12);
      }
    }
  }
}

void test06_eye_on_the_boundary(bool five)
{
  // Review findings (2026-12-13): an eye exactly on a boundary vertex lost its rays, and an eye
  // on a boundary face started a walk at the eye *and* entered through the same face, counting
  // the medium twice. Literal positions on the [0,3]^3 grid.
  const int n = 3;
  Scene scene(MakeGrid(n, five));
  struct Case
  {
    double Eye[3];
    const char* What;
  };
  const Case cases[] = { { { 0.0, 0.0, 0.0 }, "eye on a boundary vertex" },
    { { 1.5, 1.5, 0.0 }, "eye inside a boundary face, looking in" },
    { { 1.5, 1.0, 0.0 }, "eye on a boundary edge" },
    { { 1.5, 1.5, 3.0 }, "eye on a boundary face, looking out" } };
  for (const Case& c : cases)
  {
    const double shift[3] = { -c.Eye[0], -c.Eye[1], -c.Eye[2] };
    for (int j = -4; j <= 4; ++j)
    {
      for (int i = -4; i <= 4; ++i)
      {
        const double d[3] = { 0.25 * i + 0.0625, 0.25 * j + 0.03125, 1.0 };
        // Inside iff the ray's first step goes into the box.
        bool in = c.Eye[2] < n;
        for (int k = 0; k < 2; ++k)
        {
          in = in && !(c.Eye[k] == 0.0 && d[k] < 0.0) && !(c.Eye[k] == n && d[k] > 0.0);
        }
        const double expected = in ? ChordFromInside(c.Eye, d, 0.0, n) : 0.0;
        MERAY_CHECK_CLOSE(
          scene.Trace(PerspectiveRayAt(d[0], d[1], shift), c.What), expected, 1e-12);
      }
    }
  }
}

void test04_duplicate_and_bad_cells()
{
  UnstructuredMesh mesh;
  const std::int64_t repeated[] = { 0, 1, 1, 2 };
  mesh.SetCells(repeated, 1);
  mesh.SetNumberOfPoints(3);
  MERAY_CHECK(!mesh.Build());
  MERAY_CHECK(mesh.Error().find("repeats point") != std::string::npos);
  const std::int64_t outOfRange[] = { 0, 1, 2, 9 };
  mesh.SetCells(outOfRange, 1);
  mesh.SetNumberOfPoints(4);
  MERAY_CHECK(!mesh.Build());
  MERAY_CHECK(mesh.Error().find("outside") != std::string::npos);
  // Three tets on the face (0, 1, 2): non-manifold.
  const std::int64_t fan[] = { 0, 1, 2, 3, 0, 1, 2, 4, 0, 1, 2, 5 };
  mesh.SetCells(fan, 3);
  mesh.SetNumberOfPoints(6);
  MERAY_CHECK(!mesh.Build());
  MERAY_CHECK(mesh.Error().find("non-manifold") != std::string::npos);
  const std::int64_t twice[] = { 0, 1, 2, 3, 3, 2, 1, 0 };
  mesh.SetCells(twice, 2);
  mesh.SetNumberOfPoints(4);
  MERAY_CHECK(!mesh.Build());
  MERAY_CHECK(mesh.Error().find("duplicated") != std::string::npos);
  mesh.SetCells(nullptr, 0);
  MERAY_CHECK(!mesh.Build());
}
} // namespace

int main()
{
  test01_single_tetrahedron();
  test02_cubes_parallel(true);
  test02_cubes_parallel(false);
  test03_cubes_perspective(true);
  test03_cubes_perspective(false);
  test04_duplicate_and_bad_cells();
  test05_eye_inside_the_mesh(true);
  test05_eye_inside_the_mesh(false);
  test06_eye_on_the_boundary(true);
  test06_eye_on_the_boundary(false);
  return Finish("TestTraversal");
}
