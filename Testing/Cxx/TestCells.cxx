/**
 * @file TestCells.cxx
 * @brief Hexahedra, voxels, wedges, pyramids and mixed meshes: face tables, exact path lengths
 * through single cells and through a curvilinear mixed mesh (rays aimed at vertices, edges and
 * quad diagonals), mesh counts, overlapping hex + tet parts, native interpolation, ME = EME,
 * ME's face records updated on a view change.
 */
#include "CellShapes.h"
#include "CollapsedCells.h"
#include "ExactPredicates.h"
#include "FrameSetup.h"
#include "TestHelpers.h"

#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>

using namespace meray;
using namespace meraytest;

namespace
{
struct CellRenderer
{
  CellMesh Cells;
  std::vector<double> CellScalars;
  TransferFunction Function;
  UnstructuredMesh Mesh;
  Renderer Render;
  bool Built = false;

  CellRenderer(CellMesh cells, const TransferFunction& tf, std::vector<double> cellScalars = {})
    : Cells(std::move(cells))
    , CellScalars(std::move(cellScalars))
    , Function(tf)
  {
    this->Mesh.SetCells(this->Cells.Connectivity.data(), this->Cells.Offsets.data(),
      this->Cells.Shapes.data(), this->Cells.NumberOfCells());
    this->Mesh.SetNumberOfPoints(static_cast<std::int64_t>(this->Cells.Points.size() / 3));
    this->Built = this->Mesh.Build();
    MERAY_CHECK(this->Built);
    if (!this->Built)
    {
      std::printf("  build error: %s\n", this->Mesh.Error().c_str());
    }
    this->Render.SetMesh(&this->Mesh);
    this->Render.SetPoints(this->Cells.Points.data());
    if (this->CellScalars.empty())
    {
      this->Render.SetScalars(this->Cells.Scalars.data(), false);
    }
    else
    {
      this->Render.SetScalars(this->CellScalars.data(), true);
    }
    this->Render.SetTransferFunction(&this->Function);
  }
};

// Reference geometry of every shape: its parametric corners (VTK's vertex order), mapped.
CellMesh SingleCell(int shape, const double transform[12])
{
  const int n = GetShapeFaces(shape)->Points;
  CellMesh m;
  for (int k = 0; k < n; ++k)
  {
    const double* t = transform;
    double p[3];
    ShapeCorner(shape, k, p);
    m.AddPoint(t[0] * p[0] + t[1] * p[1] + t[2] * p[2] + t[3],
      t[4] * p[0] + t[5] * p[1] + t[6] * p[2] + t[7],
      t[8] * p[0] + t[9] * p[1] + t[10] * p[2] + t[11], p[0] + 2 * p[1]);
  }
  m.Connectivity.resize(n);
  for (int k = 0; k < n; ++k)
  {
    m.Connectivity[k] = k;
  }
  m.Offsets.push_back(n);
  m.Shapes.push_back(static_cast<std::uint8_t>(shape));
  return m;
}

// Length of the line p + t d (|d| = 1) inside the convex cell of `m` (planar faces), by
// clipping against every face plane.
double ConvexChord(const CellMesh& m, int shape, const double p[3], const double d[3])
{
  const ShapeFaces& faces = *GetShapeFaces(shape);
  double centre[3] = { 0, 0, 0 };
  for (int k = 0; k < faces.Points; ++k)
  {
    for (int a = 0; a < 3; ++a)
    {
      centre[a] += m.Points[3 * k + a] / faces.Points;
    }
  }
  double t0 = -1e300, t1 = 1e300;
  for (int f = 0; f < faces.Faces; ++f)
  {
    const double* a = &m.Points[3 * faces.Vertex[f][0]];
    const double* b = &m.Points[3 * faces.Vertex[f][1]];
    const double* c = &m.Points[3 * faces.Vertex[f][2]];
    double nrm[3] = { (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
      (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
      (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) };
    const double inside =
      nrm[0] * (centre[0] - a[0]) + nrm[1] * (centre[1] - a[1]) + nrm[2] * (centre[2] - a[2]);
    if (inside > 0)
    {
      nrm[0] = -nrm[0], nrm[1] = -nrm[1], nrm[2] = -nrm[2]; // outward
    }
    const double num = nrm[0] * (p[0] - a[0]) + nrm[1] * (p[1] - a[1]) + nrm[2] * (p[2] - a[2]);
    const double den = nrm[0] * d[0] + nrm[1] * d[1] + nrm[2] * d[2];
    if (den == 0.0)
    {
      if (num > 0)
      {
        return 0.0;
      }
      continue;
    }
    const double t = -num / den;
    if (den < 0)
    {
      t0 = std::max(t0, t);
    }
    else
    {
      t1 = std::min(t1, t);
    }
  }
  return std::max(0.0, t1 - t0);
}

// Entry and exit parameters of the line p + t d through the box [lo, hi]; false if it misses.
bool BoxInterval(const double lo[3], const double hi[3], const double p[3], const double d[3],
  double& t0, double& t1)
{
  t0 = -1e300;
  t1 = 1e300;
  for (int a = 0; a < 3; ++a)
  {
    if (d[a] == 0.0)
    {
      if (p[a] < lo[a] || p[a] > hi[a])
      {
        return false;
      }
      continue;
    }
    double ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0;
}

// Length of the line p + t d inside the box [lo, hi].
double BoxChord(const double lo[3], const double hi[3], const double p[3], const double d[3])
{
  double t0, t1;
  return BoxInterval(lo, hi, p, d, t0, t1) ? t1 - t0 : 0.0;
}

// A rotation (row-major 3x3) from two angles.
void Rotation(double yaw, double pitch, double r[9])
{
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  const double m[9] = { cy, 0, sy, sy * sp, cp, -cy * sp, -sy * cp, sp, cy * cp };
  std::copy(m, m + 9, r);
}

// Sets the rotation part of a view's data-to-view transform (row-major 3x3 r).
void SetRotation(View& view, const double r[9])
{
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      view.DataToView[4 * a + b] = r[3 * a + b];
    }
  }
}

// View-space position of data point q, computed exactly as the renderer does.
void ToView(const View& v, const double* q, double out[3])
{
  const double* m = v.DataToView;
  out[0] = m[0] * q[0] + m[1] * q[1] + m[2] * q[2] + m[3];
  out[1] = m[4] * q[0] + m[5] * q[1] + m[6] * q[2] + m[7];
  out[2] = m[8] * q[0] + m[9] * q[1] + m[10] * q[2] + m[11];
}

// Makes `view` (a parallel view) a single pixel whose ray passes through data point `target`.
void AimParallelPixel(View& view, const double* target)
{
  double q[3];
  ToView(view, target, q);
  view.Width = view.Height = 1;
  view.PixelOffset = 0.0;
  view.X0 = q[0];
  view.Y0 = q[1];
}

RenderOptions Options(TraversalMode mode)
{
  RenderOptions o;
  o.Mode = mode;
  o.NumberOfThreads = 1;
  return o;
}

// ---------------------------------------------------------------------------------------------
void test01_face_tables()
{
  // Every shape's triangulated surface is closed and consistently oriented for any global ids
  // (each directed edge once, its reverse once), and encloses the cell's volume.
  const int shapes[7] = { ShapeTetra, ShapeVoxel, ShapeHexahedron, ShapeWedge, ShapePyramid,
    ShapePentagonalPrism, ShapeHexagonalPrism };
  // The prisms stand on regular polygons of circumradius 1/2 (VTK's parametric cells).
  const double pi = 3.14159265358979323846;
  const double volumes[7] = { 1.0 / 6.0, 1.0, 1.0, 0.5, 1.0 / 3.0,
    2.5 * 0.25 * std::sin(2.0 * pi / 5.0), 1.5 * std::sqrt(3.0) * 0.25 };
  const double identity[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  std::mt19937 rng(7);
  for (int s = 0; s < 7; ++s)
  {
    const ShapeFaces& faces = *GetShapeFaces(shapes[s]);
    const CellMesh cell = SingleCell(shapes[s], identity);
    for (int trial = 0; trial < 50; ++trial)
    {
      std::vector<std::int64_t> ids(faces.Points);
      for (int k = 0; k < faces.Points; ++k)
      {
        ids[k] = k;
      }
      std::shuffle(ids.begin(), ids.end(), rng);
      CellTriangle tris[MaxCellTriangles];
      const int count = GetCellTriangles(faces, ids.data(), tris);
      std::map<std::pair<int, int>, int> directed;
      double volume = 0.0;
      for (int t = 0; t < count; ++t)
      {
        for (int e = 0; e < 3; ++e)
        {
          ++directed[{ tris[t].V[e], tris[t].V[(e + 1) % 3] }];
        }
        const double* a = &cell.Points[3 * tris[t].V[0]];
        const double* b = &cell.Points[3 * tris[t].V[1]];
        const double* c = &cell.Points[3 * tris[t].V[2]];
        volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                    a[2] * (b[0] * c[1] - b[1] * c[0])) /
          6.0;
      }
      bool closed = true;
      for (const auto& [edge, k] : directed)
      {
        closed = closed && k == 1 && directed.count({ edge.second, edge.first }) == 1;
      }
      MERAY_CHECK(closed);
      MERAY_CHECK_CLOSE(std::fabs(volume), volumes[s], 1e-14);
      // Triangle numbering does not depend on the face orientation: the reversed polygon
      // gives the same vertex sets for every part.
      for (int f = 0; f < faces.Faces; ++f)
      {
        const int n = faces.Size[f];
        if (n < 4)
        {
          continue;
        }
        int reversed[MaxFaceSize];
        for (int k = 0; k < n; ++k)
        {
          reversed[k] = faces.Vertex[f][n - 1 - k];
        }
        for (int part = 0; part < n - 2; ++part)
        {
          int a[3], b[3];
          PolygonTriangle(faces.Vertex[f], n, ids.data(), part, a);
          PolygonTriangle(reversed, n, ids.data(), part, b);
          std::sort(a, a + 3);
          std::sort(b, b + 3);
          MERAY_CHECK(std::equal(a, a + 3, b));
        }
      }
    }
  }
}

void test02_single_cells()
{
  // Exact chords through one cell of each shape (planar faces, after an affine map with a
  // negative determinant too: inverted orientation), parallel and perspective, ME and EME.
  const int shapes[7] = { ShapeTetra, ShapeVoxel, ShapeHexahedron, ShapeWedge, ShapePyramid,
    ShapePentagonalPrism, ShapeHexagonalPrism };
  const double maps[2][12] = { { 1.3, 0.2, 0.1, 0.3, -0.1, 0.9, 0.3, -0.2, 0.2, 0.1, 1.1, 0.5 },
    { 0.9, 0.1, 0.0, 0.1, 0.2, -1.2, 0.1, 0.4, 0.1, 0.3, 0.8, -0.3 } };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 1.6);
  int rays = 0, hits = 0;
  double worst = 0.0;
  for (int s = 0; s < 7; ++s)
  {
    for (const auto& map : maps)
    {
      CellRenderer cr(SingleCell(shapes[s], map), ConstantAttenuation(0.0, 3.0, 0.5));
      for (int trial = 0; trial < 200; ++trial)
      {
        const bool perspective = trial % 2 == 1;
        View view;
        double p[3], d[3];
        if (!perspective)
        {
          view = OrthoRayAt(u(rng), u(rng));
          p[0] = view.X0, p[1] = view.Y0, p[2] = 0.0;
          d[0] = 0, d[1] = 0, d[2] = 1;
        }
        else
        {
          const double shift[3] = { 0.0, 0.0, 4.0 };
          view = PerspectiveRayAt(0.3 * u(rng), 0.3 * u(rng), shift);
          const double norm = std::sqrt(view.X0 * view.X0 + view.Y0 * view.Y0 + 1.0);
          p[0] = 0.0, p[1] = 0.0, p[2] = -4.0; // the eye in data coordinates
          d[0] = view.X0 / norm, d[1] = view.Y0 / norm, d[2] = 1.0 / norm;
        }
        const double expected = ConvexChord(cr.Cells, shapes[s], p, d);
        for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
        {
          std::vector<RaySegment> segments;
          double rgba[4], length = 0.0;
          MERAY_CHECK(cr.Render.TraceRay(view, Options(mode), 0, 0, segments, rgba, length));
          MERAY_CHECK_CLOSE(length, expected, 1e-12);
          worst = std::max(worst, std::fabs(length - expected));
          ++rays;
          hits += expected > 0 ? 1 : 0;
        }
      }
    }
  }
  std::printf(
    "test02: %d rays through single cells (%d inside), worst |error| %.3g\n", rays, hits, worst);
}

// Casts the ray (view of one pixel at x0, y0) through the mixed box and checks its length
// against the chord, contiguous segments and no lost ray.
struct BoxChecker
{
  CellRenderer& CR;
  double Lo[3], Hi[3];
  int Rays = 0, Inside = 0;
  double Worst = 0.0;

  // The ray of `view` exactly through the data point `point` (its view-space position
  // computed as the renderer computes it).
  void CheckThrough(const View& view, const double* point, TraversalMode mode)
  {
    double q[3];
    ToView(view, point, q);
    if (view.Type == Projection::Parallel)
    {
      this->Check(view, q[0], q[1], mode);
    }
    else
    {
      this->Check(view, q[0] / q[2], q[1] / q[2], mode);
    }
  }

  void Check(View view, double x0, double y0, TraversalMode mode)
  {
    view.X0 = x0;
    view.Y0 = y0;
    view.Width = view.Height = 1;
    view.PixelOffset = 0.0;
    // The ray in data coordinates: the view transform is a rotation R and a translation T.
    const double* m = view.DataToView;
    double p[3], d[3];
    if (view.Type == Projection::Parallel)
    {
      const double q[3] = { x0 - m[3], y0 - m[7], -m[11] };
      for (int a = 0; a < 3; ++a)
      {
        p[a] = m[a] * q[0] + m[4 + a] * q[1] + m[8 + a] * q[2];
        d[a] = m[8 + a];
      }
    }
    else
    {
      const double norm = std::sqrt(x0 * x0 + y0 * y0 + 1.0);
      const double q[3] = { -m[3], -m[7], -m[11] };
      for (int a = 0; a < 3; ++a)
      {
        p[a] = m[a] * q[0] + m[4 + a] * q[1] + m[8 + a] * q[2];
        d[a] = (m[a] * x0 + m[4 + a] * y0 + m[8 + a]) / norm;
      }
    }
    double expected = BoxChord(this->Lo, this->Hi, p, d);
    std::vector<RaySegment> segments;
    double rgba[4], length = 0.0;
    const bool ok = this->CR.Render.TraceRay(view, Options(mode), 0, 0, segments, rgba, length);
    MERAY_CHECK(ok);
    // A ray exactly in a plane of the box's boundary is inside or outside by the symbolic
    // perturbation; either is right, as long as it is all or nothing.
    bool onBoundary = false;
    for (int a = 0; a < 3; ++a)
    {
      onBoundary = onBoundary || (d[a] == 0.0 && (p[a] == this->Lo[a] || p[a] == this->Hi[a]));
    }
    if (onBoundary && length == 0.0)
    {
      expected = 0.0;
    }
    MERAY_CHECK_CLOSE(length, expected, 1e-12);
    if (!(std::fabs(length - expected) <= 1e-12 * std::max(1.0, expected)))
    {
      std::printf(
        "  ray x0 = %.17g, y0 = %.17g: length %.17g, chord %.17g\n", x0, y0, length, expected);
    }
    for (std::size_t k = 1; k < segments.size(); ++k)
    {
      MERAY_CHECK(
        segments[k].T0 >= segments[k - 1].T1 - 1e-12 * std::max(1.0, std::fabs(segments[k].T0)));
    }
    this->Worst = std::max(this->Worst, std::fabs(length - expected));
    ++this->Rays;
    this->Inside += expected > 0 ? 1 : 0;
  }
};

void test03_mixed_box_watertight()
{
  // Rays exactly through vertices, edge midpoints, quad-diagonal midpoints and face centres of
  // the curvilinear mixed mesh, along the axes, obliquely (aimed at the view-space positions
  // of vertices) and in perspective: every path length is the box's chord.
  const int n = 3;
  CellRenderer cr(MixedBox(n, 0.3, 5), ConstantAttenuation(0.0, 30.0, 0.1));
  if (!cr.Built)
  {
    return;
  }
  BoxChecker box{ cr, { 0, 0, 0 }, { 5, double(n), double(n) } };
  const std::vector<double>& pts = cr.Cells.Points;
  const std::int64_t nPoints = static_cast<std::int64_t>(pts.size() / 3);
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    // Along z (identity view) and along x (a quarter turn): through every vertex's (x, y),
    // and through midpoints of every pair of vertices of a cell (edges, diagonals, centres).
    for (int axis = 0; axis < 2; ++axis)
    {
      View view;
      if (axis == 1)
      {
        const double r[16] = { 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0, 1 };
        std::copy(r, r + 16, view.DataToView);
      }
      for (std::int64_t v = 0; v < nPoints; ++v)
      {
        box.CheckThrough(view, &pts[3 * v], mode);
      }
      for (std::int64_t c = 0; c < cr.Cells.NumberOfCells(); c += 3)
      {
        const std::int64_t b = cr.Cells.Offsets[c], e = cr.Cells.Offsets[c + 1];
        for (std::int64_t i = b; i < e; ++i)
        {
          for (std::int64_t j = i + 1; j < e; ++j)
          {
            double qi[3], qj[3];
            ToView(view, &pts[3 * cr.Cells.Connectivity[i]], qi);
            ToView(view, &pts[3 * cr.Cells.Connectivity[j]], qj);
            box.Check(view, 0.5 * (qi[0] + qj[0]), 0.5 * (qi[1] + qj[1]), mode);
          }
        }
      }
    }
    // Oblique parallel and perspective views aimed at vertices.
    for (int trial = 0; trial < 4; ++trial)
    {
      View view;
      double r[9];
      Rotation(0.4 + 0.7 * trial, 0.3 - 0.25 * trial, r);
      SetRotation(view, r);
      view.DataToView[3] = -2.5;
      view.DataToView[7] = -1.5;
      view.DataToView[11] = trial % 2 ? 12.0 : 0.0;
      view.Type = trial % 2 ? Projection::Perspective : Projection::Parallel;
      for (std::int64_t v = 0; v < nPoints; v += 2)
      {
        box.CheckThrough(view, &pts[3 * v], mode);
      }
    }
  }
  std::printf("test03: %d rays through the mixed box (%d inside), worst |error| %.3g\n", box.Rays,
    box.Inside, box.Worst);
}

void test04_mesh_counts()
{
  // Counts of the mixed box, computed independently from its construction.
  const int n = 3;
  CellRenderer cr(MixedBox(n, 0.3, 5), ConstantAttenuation(0.0, 30.0, 0.1));
  const std::int64_t* counts = cr.Mesh.GetShapeCounts();
  const std::int64_t cubes = n * n;
  MERAY_CHECK(counts[ShapeHexahedron - ShapeTetra] == 2 * cubes);
  MERAY_CHECK(counts[ShapeWedge - ShapeTetra] == 2 * cubes);
  MERAY_CHECK(counts[ShapePyramid - ShapeTetra] == 6 * cubes + cubes);
  MERAY_CHECK(counts[ShapeTetra - ShapeTetra] == 10 * cubes);
  const MeshStatistics stats = cr.Mesh.ComputeStatistics();
  // Boundary: x = 0 and x = 5: n^2 quads and 2 n^2 triangles; y and z sides: hex, pyramid
  // slabs and tet slab (split pyramids) 4 n per side... per side of the 4 long sides, each
  // slab contributes n faces: quads for hex (2 slabs), pyramid and wedge slabs on y sides;
  // on z sides the wedge slab shows 2 triangles per cube, the tet slab 2 triangles per cube.
  const std::int64_t ySides = 2 * (n * (2 + 1 + 1) + 2 * n); // quads + the tet slab's pairs
  const std::int64_t zSides = 2 * (n * (2 + 1) + 2 * n + 2 * n);
  MERAY_CHECK(stats.BoundaryFaces == cubes + 2 * cubes + ySides + zSides);
  MERAY_CHECK(stats.Cells == cr.Cells.NumberOfCells());
  // Boundary points: the box surface lattice (6 x (n+1) x (n+1) points) without its interior.
  const std::int64_t lattice = 6 * (n + 1) * (n + 1), interior = 4 * (n - 1) * (n - 1);
  MERAY_CHECK(stats.BoundaryPoints == lattice - interior);
  MERAY_CHECK(stats.UnusedPoints == 0);
  std::printf("test04: %lld cells, %lld faces, %lld boundary faces, %lld boundary points\n",
    static_cast<long long>(stats.Cells), static_cast<long long>(stats.Faces),
    static_cast<long long>(stats.BoundaryFaces), static_cast<long long>(stats.BoundaryPoints));
}

void test05_overlapping_hex_and_tet()
{
  // A hex block (red) and a tetrahedral block (blue) overlapping in space in one mesh,
  // unconnected: media add up, so alpha = 1 - exp(-(s1 L1 + s2 L2)) whatever their depth
  // order, and the colour is the closed form of the piecewise-constant medium along the ray
  // (front part, overlap, back part), which depends on the true depth order.
  CellMesh m;
  const double sigma[2] = { 0.7, 0.3 };
  // Part 1: 2 x 2 x 2 hexahedra over [0, 2]^3 with warped interior point.
  std::map<std::array<int, 3>, std::int64_t> ids;
  for (int k = 0; k <= 2; ++k)
  {
    for (int j = 0; j <= 2; ++j)
    {
      for (int i = 0; i <= 2; ++i)
      {
        const bool centre = i == 1 && j == 1 && k == 1;
        ids[{ i, j, k }] = m.AddPoint(i + (centre ? 0.2 : 0.0), j - (centre ? 0.1 : 0.0), k);
      }
    }
  }
  for (int k = 0; k < 2; ++k)
  {
    for (int j = 0; j < 2; ++j)
    {
      for (int i = 0; i < 2; ++i)
      {
        auto P = [&](int a, int b, int c) { return ids[{ i + a, j + b, k + c }]; };
        m.AddCell(ShapeHexahedron,
          { P(0, 0, 0), P(1, 0, 0), P(1, 1, 0), P(0, 1, 0), P(0, 0, 1), P(1, 0, 1), P(1, 1, 1),
            P(0, 1, 1) });
      }
    }
  }
  const std::int64_t hexCells = m.NumberOfCells();
  // Part 2: a tetrahedralised grid over [1, 2.5] x [0.5, 2] x [0.75, 2.25], its own points.
  const GridMesh g = MakeGrid(3, true, 0.5, 0.0);
  const std::int64_t base = static_cast<std::int64_t>(m.Points.size() / 3);
  for (std::size_t k = 0; k < g.Points.size(); k += 3)
  {
    m.AddPoint(g.Points[k] + 1.0, g.Points[k + 1] + 0.5, g.Points[k + 2] + 0.75);
  }
  for (std::size_t k = 0; k < g.Cells.size(); k += 4)
  {
    m.AddCell(ShapeTetra,
      { base + g.Cells[k], base + g.Cells[k + 1], base + g.Cells[k + 2], base + g.Cells[k + 3] });
  }
  std::vector<double> cellScalars(m.NumberOfCells(), 2.0);
  std::fill(cellScalars.begin(), cellScalars.begin() + hexCells, 1.0);
  TransferFunction tf;
  tf.SetColor({ 1.0, 2.0 }, { 1, 0, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 1.0, 2.0 }, { sigma[0], sigma[1] }, true);
  MERAY_CHECK(tf.Build());
  CellRenderer cr(std::move(m), tf, cellScalars);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.05, 2.45);
  double worst = 0.0;
  int overlapping = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    View view;
    double r[9];
    Rotation(0.3 * trial, 0.2 + 0.01 * trial, r);
    SetRotation(view, r);
    const double centre[3] = { u(rng), u(rng), u(rng) };
    const double p[3] = { centre[0] - 10 * r[6], centre[1] - 10 * r[7], centre[2] - 10 * r[8] };
    const double d[3] = { r[6], r[7], r[8] };
    const double lo1[3] = { 0, 0, 0 }, hi1[3] = { 2, 2, 2 };
    const double lo2[3] = { 1, 0.5, 0.75 }, hi2[3] = { 2.5, 2, 2.25 };
    const double l1 = BoxChord(lo1, hi1, p, d), l2 = BoxChord(lo2, hi2, p, d);
    View one = view;
    AimParallelPixel(one, centre);
    std::vector<RaySegment> segments;
    double rgba[4], length = 0.0;
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      MERAY_CHECK(cr.Render.TraceRay(one, Options(mode), 0, 0, segments, rgba, length));
      const double expected = 1.0 - std::exp(-(sigma[0] * l1 + sigma[1] * l2));
      MERAY_CHECK_CLOSE(rgba[3], expected, 1e-9);
      MERAY_CHECK_CLOSE(length, l1 + l2, 1e-12);
      // Front to back over the sub-intervals between the two boxes' entry and exit depths.
      double a1, b1, a2, b2;
      const bool in1 = BoxInterval(lo1, hi1, p, d, a1, b1),
                 in2 = BoxInterval(lo2, hi2, p, d, a2, b2);
      std::vector<double> cuts;
      for (double t : { a1, b1, a2, b2 })
      {
        cuts.push_back(t);
      }
      std::sort(cuts.begin(), cuts.end());
      double red = 0.0, blue = 0.0, transmittance = 1.0;
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
      {
        const double mid = 0.5 * (cuts[k] + cuts[k + 1]), span = cuts[k + 1] - cuts[k];
        const double s1 = in1 && mid > a1 && mid < b1 ? sigma[0] : 0.0;
        const double s2 = in2 && mid > a2 && mid < b2 ? sigma[1] : 0.0;
        if (s1 + s2 <= 0.0 || span <= 0.0)
        {
          continue;
        }
        const double absorbed = transmittance * (1.0 - std::exp(-(s1 + s2) * span));
        red += absorbed * s1 / (s1 + s2);
        blue += absorbed * s2 / (s1 + s2);
        transmittance *= std::exp(-(s1 + s2) * span);
      }
      MERAY_CHECK_CLOSE(rgba[0], red, 1e-9);
      MERAY_CHECK_CLOSE(rgba[2], blue, 1e-9);
      MERAY_CHECK_CLOSE(rgba[1], 0.0, 1e-12);
      worst = std::max(worst, std::max(std::fabs(rgba[0] - red), std::fabs(rgba[2] - blue)));
      worst = std::max(worst, std::fabs(rgba[3] - expected));
    }
    overlapping += l1 > 0 && l2 > 0 ? 1 : 0;
  }
  MERAY_CHECK(overlapping > 100);
  std::printf(
    "test05: 300 rays, %d through both parts, worst |rgba error| %.3g\n", overlapping, worst);
}

void test06_native_interpolation()
{
  // One hexahedron (a unit cube seen obliquely) with the trilinear scalar s = x y z + x on its
  // corners, colour c = s and a constant attenuation tau: the native mode must integrate
  // C = int tau s(t) exp(-tau (t - t0)) dt for the cubic s(t) (reference: composite Simpson
  // with 20,000 intervals), the face mode the straight line between its entry and exit values.
  const double identity[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  CellMesh m = SingleCell(ShapeHexahedron, identity);
  for (int k = 0; k < 8; ++k)
  {
    const double* p = &m.Points[3 * k];
    m.Scalars[k] = p[0] * p[1] * p[2] + p[0];
  }
  const double tau = 0.5;
  TransferFunction tf;
  tf.SetColor({ 0.0, 2.0 }, { 0, 0, 0, 2, 2, 2 }, true);
  tf.SetAttenuation({ 0.0, 2.0 }, { tau, tau }, true);
  MERAY_CHECK(tf.Build());
  CellRenderer cr(std::move(m), tf);
  double r[9];
  Rotation(0.5, 0.6, r);
  View view;
  SetRotation(view, r);
  const double centre[3] = { 0.55, 0.45, 0.5 };
  AimParallelPixel(view, centre);
  // The ray in data space and its chord through the cube.
  const double d[3] = { r[6], r[7], r[8] };
  const double p[3] = { centre[0] - 5 * d[0], centre[1] - 5 * d[1], centre[2] - 5 * d[2] };
  double t0 = -1e300, t1 = 1e300;
  for (int a = 0; a < 3; ++a)
  {
    double ta = -p[a] / d[a], tb = (1 - p[a]) / d[a];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  auto field = [&](double t)
  {
    const double x = p[0] + t * d[0], y = p[1] + t * d[1], z = p[2] + t * d[2];
    return x * y * z + x;
  };
  const double length = t1 - t0;
  // Emission-absorption of a scalar profile f along the chord, by composite Simpson.
  auto integrate = [&](auto f)
  {
    const int intervals = 20000;
    const double h = length / intervals;
    double sum = 0.0;
    for (int k = 0; k <= intervals; ++k)
    {
      const double t = t0 + k * h;
      const double weight = k == 0 || k == intervals ? 1.0 : (k % 2 ? 4.0 : 2.0);
      sum += weight * tau * f(t) * std::exp(-tau * (t - t0));
    }
    return sum * h / 3.0;
  };
  const double exact = integrate(field);
  const double chord =
    integrate([&](double t) { return field(t0) + (field(t1) - field(t0)) * (t - t0) / length; });
  MERAY_CHECK(std::fabs(exact - chord) > 1e-3 * std::fabs(exact)); // the test can tell them apart
  RenderOptions native = Options(TraversalMode::EME);
  native.Interpolation = CellInterpolation::Native;
  native.CellTolerance = 1e-9;
  native.CellMaxDepth = 6;
  RenderOptions faces = Options(TraversalMode::EME);
  std::vector<RaySegment> segments;
  double rgba[4], traced = 0.0;
  MERAY_CHECK(cr.Render.TraceRay(view, native, 0, 0, segments, rgba, traced));
  MERAY_CHECK_CLOSE(traced, length, 1e-12);
  MERAY_CHECK(segments.size() == 1);
  if (segments.size() == 1)
  {
    // End values are the trilinear field at the entry and exit points.
    MERAY_CHECK_CLOSE(segments[0].S0, field(t0), 1e-10);
    MERAY_CHECK_CLOSE(segments[0].S1, field(t1), 1e-10);
  }
  // Up to 2187 linear pieces: chord errors of about 1e-8 relative.
  MERAY_CHECK_CLOSE(rgba[0], exact, 1e-7);
  const double nativeError = std::fabs(rgba[0] - exact);
  MERAY_CHECK(cr.Render.TraceRay(view, faces, 0, 0, segments, rgba, traced));
  MERAY_CHECK(segments.size() == 1);
  if (segments.size() == 1)
  {
    const double s0 = segments[0].S0, s1 = segments[0].S1;
    MERAY_CHECK_CLOSE(
      rgba[0], integrate([&](double t) { return s0 + (s1 - s0) * (t - t0) / length; }), 1e-9);
  }
  std::printf("test06: native |error| %.3g, faces |error| %.3g (the integral is %.6g)\n",
    nativeError, std::fabs(rgba[0] - exact), exact);
}

// Rotates `view` by (yaw, pitch) about the centre of MixedBox(3, ...), which it puts `depth`
// in front of the eye (0: at the view origin, for a parallel view).
void AimAtMixedBox(View& view, double yaw, double pitch, double depth)
{
  double r[9];
  Rotation(yaw, pitch, r);
  SetRotation(view, r);
  double c[3];
  const double centre[3] = { 2.5, 1.5, 1.5 };
  ToView(view, centre, c);
  view.DataToView[3] = -c[0];
  view.DataToView[7] = -c[1];
  view.DataToView[11] = depth - c[2];
}

void test07_images_modes_threads()
{
  // An oblique perspective image of the curvilinear mixed box: every pixel's path length is
  // its ray's chord through the box, and ME (2 threads) = EME (1 thread).
  const int n = 3;
  CellRenderer cr(MixedBox(n, 0.3, 9), ConstantAttenuation(0.0, 30.0, 0.05));
  View view;
  view.Type = Projection::Perspective;
  view.Width = 64;
  view.Height = 48;
  AimAtMixedBox(view, 0.7, 0.35, 12.0);
  view.X0 = -0.4;
  view.DX = 0.8 / 64;
  view.Y0 = -0.3;
  view.DY = 0.6 / 48;
  const std::size_t pixels = 64 * 48;
  std::vector<float> a(4 * pixels), b(4 * pixels), la(pixels), lb(pixels);
  for (CellInterpolation interpolation : { CellInterpolation::Faces, CellInterpolation::Native })
  {
    RenderOptions o = Options(TraversalMode::EME);
    o.Interpolation = interpolation;
    MERAY_CHECK(cr.Render.Render(view, o, a.data(), la.data()));
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().MissingRays == 0);
    o.Mode = TraversalMode::ME;
    o.NumberOfThreads = 2;
    MERAY_CHECK(cr.Render.Render(view, o, b.data(), lb.data()));
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().MissingRays == 0);
    double rgbaDiff = 0.0, lengthDiff = 0.0, chordDiff = 0.0;
    int covered = 0, expectedCovered = 0;
    for (std::size_t k = 0; k < pixels; ++k)
    {
      // The pixel's ray in data coordinates and its chord through the box.
      const double u = view.X0 + (k % 64 + 0.5) * view.DX, v = view.Y0 + (k / 64 + 0.5) * view.DY;
      const double* m = view.DataToView;
      const double norm = std::sqrt(u * u + v * v + 1.0);
      double p[3], d[3];
      for (int ax = 0; ax < 3; ++ax)
      {
        p[ax] = -(m[ax] * m[3] + m[4 + ax] * m[7] + m[8 + ax] * m[11]);
        d[ax] = (m[ax] * u + m[4 + ax] * v + m[8 + ax]) / norm;
      }
      const double lo[3] = { 0, 0, 0 }, hi[3] = { 5, double(n), double(n) };
      const double chord = BoxChord(lo, hi, p, d);
      expectedCovered += chord > 0 ? 1 : 0;
      chordDiff = std::max(chordDiff, std::fabs(la[k] - chord) / std::max(1.0, chord));
      lengthDiff = std::max(lengthDiff, double(std::fabs(la[k] - lb[k])));
      covered += la[k] > 0 ? 1 : 0;
      for (int ch = 0; ch < 4; ++ch)
      {
        rgbaDiff = std::max(rgbaDiff, double(std::fabs(a[4 * k + ch] - b[4 * k + ch])));
      }
    }
    // ME takes exit depths from its face records, EME from barycentric weights: equal to
    // rounding (float images).
    MERAY_CHECK(rgbaDiff <= 1e-6);
    MERAY_CHECK(lengthDiff <= 1e-5);
    MERAY_CHECK(covered == expectedCovered);
    MERAY_CHECK(chordDiff <= 1e-6); // float path lengths
    std::printf("test07 (%s): %d covered pixels (box: %d), worst relative |length - chord| "
                "%.3g, ME vs EME max |rgba| %.3g, |length| %.3g\n",
      interpolation == CellInterpolation::Faces ? "faces" : "native", covered, expectedCovered,
      chordDiff, rgbaDiff, lengthDiff);
  }
}

#ifdef MERAY_HAVE_TETGEN
// Hexahedra over [0, 2]^3 (2 x 2 x 2), a pyramid on each quad of their x = 2 face (apex half a
// unit out), and TetGen's tetrahedra filling the rest of [2, 4] x [0, 2]^2 with the pyramids'
// triangles as constrained facets (-Y: kept as they are), so tets meet pyramids conformingly.
CellMesh HexPyramidTetGen()
{
  CellMesh m;
  std::map<std::array<int, 3>, std::int64_t> lattice;
  for (int i = 0; i <= 2; ++i)
  {
    for (int j = 0; j <= 2; ++j)
    {
      for (int k = 0; k <= 2; ++k)
      {
        lattice[{ i, j, k }] = m.AddPoint(i, j, k, i + j * k);
      }
    }
  }
  for (int j = 0; j < 2; ++j)
  {
    for (int k = 0; k < 2; ++k)
    {
      for (int i = 0; i < 2; ++i)
      {
        auto P = [&](int a, int b, int c) { return lattice[{ i + a, j + b, k + c }]; };
        m.AddCell(ShapeHexahedron,
          { P(0, 0, 0), P(1, 0, 0), P(1, 1, 0), P(0, 1, 0), P(0, 0, 1), P(1, 0, 1), P(1, 1, 1),
            P(0, 1, 1) });
      }
    }
  }
  // TetGen's input: the x = 2 lattice points, the apexes, the corners of x = 4.
  std::vector<std::int64_t> ids; // TetGen point -> mesh point
  for (int j = 0; j <= 2; ++j)
  {
    for (int k = 0; k <= 2; ++k)
    {
      ids.push_back(lattice[{ 2, j, k }]);
    }
  }
  auto onFace = [](int j, int k) { return 3 * j + k; };
  int apex[2][2];
  for (int j = 0; j < 2; ++j)
  {
    for (int k = 0; k < 2; ++k)
    {
      apex[j][k] = static_cast<int>(ids.size());
      ids.push_back(m.AddPoint(2.5, j + 0.5, k + 0.5, 2.5 + (j + 0.5) * (k + 0.5)));
    }
  }
  const int far = static_cast<int>(ids.size());
  for (int c = 0; c < 4; ++c)
  {
    const int j = 2 * (c & 1), k = 2 * (c >> 1);
    ids.push_back(m.AddPoint(4, j, k, 4 + j * k));
  }
  std::vector<std::vector<int>> facets;
  for (int j = 0; j < 2; ++j)
  {
    for (int k = 0; k < 2; ++k)
    {
      const int c[4] = { onFace(j, k), onFace(j + 1, k), onFace(j + 1, k + 1), onFace(j, k + 1) };
      m.AddCell(ShapePyramid, { ids[c[0]], ids[c[1]], ids[c[2]], ids[c[3]], ids[apex[j][k]] });
      for (int e = 0; e < 4; ++e)
      {
        facets.push_back({ c[e], c[(e + 1) % 4], apex[j][k] });
      }
    }
  }
  facets.push_back({ far + 0, far + 1, far + 3, far + 2 });                         // x = 4
  facets.push_back({ onFace(0, 0), onFace(0, 1), onFace(0, 2), far + 2, far + 0 }); // y = 0
  facets.push_back({ onFace(2, 0), onFace(2, 1), onFace(2, 2), far + 3, far + 1 }); // y = 2
  facets.push_back({ onFace(0, 0), onFace(1, 0), onFace(2, 0), far + 1, far + 0 }); // z = 0
  facets.push_back({ onFace(0, 2), onFace(1, 2), onFace(2, 2), far + 3, far + 2 }); // z = 2
  tetgenio in, out;
  in.numberofpoints = static_cast<int>(ids.size());
  in.pointlist = new REAL[3 * ids.size()];
  for (std::size_t p = 0; p < ids.size(); ++p)
  {
    std::copy(&m.Points[3 * ids[p]], &m.Points[3 * ids[p]] + 3, in.pointlist + 3 * p);
  }
  in.numberoffacets = static_cast<int>(facets.size());
  in.facetlist = new tetgenio::facet[facets.size()];
  in.facetmarkerlist = new int[facets.size()];
  for (std::size_t f = 0; f < facets.size(); ++f)
  {
    tetgenio::facet& facet = in.facetlist[f];
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    facet.polygonlist[0].numberofvertices = static_cast<int>(facets[f].size());
    facet.polygonlist[0].vertexlist = new int[facets[f].size()];
    std::copy(facets[f].begin(), facets[f].end(), facet.polygonlist[0].vertexlist);
    in.facetmarkerlist[f] = 1;
  }
  char switches[] = "pq1.5a0.05YQ";
  tetrahedralize(switches, &in, &out);
  for (int p = in.numberofpoints; p < out.numberofpoints; ++p)
  {
    const double* q = out.pointlist + 3 * p;
    ids.push_back(m.AddPoint(q[0], q[1], q[2], q[0] + q[1] * q[2]));
  }
  for (int t = 0; t < out.numberoftetrahedra; ++t)
  {
    const int* v = out.tetrahedronlist + 4 * t;
    m.AddCell(ShapeTetra, { ids[v[0]], ids[v[1]], ids[v[2]], ids[v[3]] });
  }
  return m;
}

void test09_tetgen_beside_hexahedra()
{
  CellRenderer cr(HexPyramidTetGen(), ConstantAttenuation(0.0, 12.0, 0.2));
  if (!cr.Built)
  {
    return;
  }
  const std::int64_t* counts = cr.Mesh.GetShapeCounts();
  MERAY_CHECK(counts[ShapeHexahedron - ShapeTetra] == 8);
  MERAY_CHECK(counts[ShapePyramid - ShapeTetra] == 4);
  MERAY_CHECK(counts[0] > 20);
  // Conforming: every boundary face lies on the box [0, 4] x [0, 2]^2 (no face inside is
  // left unmatched between hexahedra, pyramids and tetrahedra).
  int inside = 0;
  for (meray::FaceKey key : cr.Mesh.GetBoundaryFaces())
  {
    const std::int64_t cell = key / cr.Mesh.GetKeyStride();
    int v[3];
    GetCellTriangle(*GetShapeFaces(cr.Mesh.GetCellShape(cell)), cr.Mesh.GetCellPoints(cell),
      key % cr.Mesh.GetKeyStride(), v);
    bool onBox = false;
    for (int a = 0; a < 3 && !onBox; ++a)
    {
      for (double plane : { 0.0, a == 0 ? 4.0 : 2.0 })
      {
        bool all = true;
        for (int k = 0; k < 3; ++k)
        {
          all = all && cr.Cells.Points[3 * cr.Mesh.GetCellPoints(cell)[v[k]] + a] == plane;
        }
        onBox = onBox || all;
      }
    }
    inside += onBox ? 0 : 1;
  }
  MERAY_CHECK(inside == 0);
  BoxChecker box{ cr, { 0, 0, 0 }, { 4, 2, 2 } };
  const std::vector<double>& pts = cr.Cells.Points;
  const std::int64_t nPoints = static_cast<std::int64_t>(pts.size() / 3);
  for (int trial = 0; trial < 6; ++trial)
  {
    View view;
    if (trial > 0)
    {
      double r[9];
      Rotation(0.3 + 0.9 * trial, 0.5 - 0.2 * trial, r);
      SetRotation(view, r);
      view.DataToView[3] = -2.0;
      view.DataToView[7] = -1.0;
      view.DataToView[11] = trial % 2 ? 9.0 : 0.0;
      view.Type = trial % 2 ? Projection::Perspective : Projection::Parallel;
    }
    for (std::int64_t v = 0; v < nPoints; ++v)
    {
      for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
      {
        box.CheckThrough(view, &pts[3 * v], mode);
      }
    }
  }
  std::printf("test09: %lld tetrahedra from TetGen beside 8 hexahedra and 4 pyramids; %d rays "
              "through vertices (%d inside), worst |error| %.3g\n",
    static_cast<long long>(counts[0]), box.Rays, box.Inside, box.Worst);
}
#endif

void test10_cavity_and_components()
{
  // Hexahedra only: a 6 x 6 x 6 block with its central 2 x 2 x 2 cells removed (an inner
  // cavity, rays leave and re-enter) and a second, separate 1 x 2 x 2 block beside it (another
  // component), interior points of the big block displaced (curved faces). Every ray's path
  // length is the chord of the block minus the cavity's plus the second block's.
  CellMesh m;
  std::map<std::array<int, 4>, std::int64_t> lattice;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  auto P = [&](int part, int i, int j, int k)
  {
    const std::array<int, 4> key{ part, i, j, k };
    auto it = lattice.find(key);
    if (it != lattice.end())
    {
      return it->second;
    }
    double x = i + (part ? 7 : 0), y = j, z = k;
    // Displace points off the block's and the cavity's boundary planes only.
    const bool onPlanes = part != 0 || i == 0 || i == 6 || j == 0 || j == 6 || k == 0 || k == 6 ||
      (i >= 2 && i <= 4 && j >= 2 && j <= 4 && k >= 2 && k <= 4);
    if (!onPlanes)
    {
      x += jitter(rng);
      y += jitter(rng);
      z += jitter(rng);
    }
    return lattice[key] = m.AddPoint(x, y, z, x + y);
  };
  auto block = [&](int part, int ni, int nj, int nk, bool cavity)
  {
    for (int i = 0; i < ni; ++i)
    {
      for (int j = 0; j < nj; ++j)
      {
        for (int k = 0; k < nk; ++k)
        {
          if (cavity && i >= 2 && i <= 3 && j >= 2 && j <= 3 && k >= 2 && k <= 3)
          {
            continue;
          }
          m.AddCell(ShapeHexahedron,
            { P(part, i, j, k), P(part, i + 1, j, k), P(part, i + 1, j + 1, k),
              P(part, i, j + 1, k), P(part, i, j, k + 1), P(part, i + 1, j, k + 1),
              P(part, i + 1, j + 1, k + 1), P(part, i, j + 1, k + 1) });
        }
      }
    }
  };
  block(0, 6, 6, 6, true);
  block(1, 1, 2, 2, false);
  CellRenderer cr(std::move(m), ConstantAttenuation(0.0, 12.0, 0.2));
  if (!cr.Built)
  {
    return;
  }
  MERAY_CHECK(cr.Mesh.GetShapeCounts()[ShapeHexahedron - ShapeTetra] == 216 - 8 + 4);
  std::mt19937 rays(23);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  double worst = 0.0;
  int count = 0, reentering = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    View view;
    double r[9];
    Rotation(0.2 + 0.05 * trial, 0.1 + 0.02 * trial, r);
    SetRotation(view, r);
    // Through a random point of the cavity or of the second block, or a random lattice point.
    double target[3];
    if (trial % 3 == 0)
    {
      target[0] = 2 + 2 * u(rng), target[1] = 2 + 2 * u(rng), target[2] = 2 + 2 * u(rng);
    }
    else if (trial % 3 == 1)
    {
      target[0] = 7 + u(rng), target[1] = 2 * u(rng), target[2] = 2 * u(rng);
    }
    else
    {
      const std::int64_t v = rays() % (cr.Cells.Points.size() / 3);
      std::copy(&cr.Cells.Points[3 * v], &cr.Cells.Points[3 * v] + 3, target);
    }
    AimParallelPixel(view, target);
    const double d[3] = { r[6], r[7], r[8] };
    const double p[3] = { target[0] - 20 * d[0], target[1] - 20 * d[1], target[2] - 20 * d[2] };
    const double lo1[3] = { 0, 0, 0 }, hi1[3] = { 6, 6, 6 }, lo2[3] = { 2, 2, 2 },
                 hi2[3] = { 4, 4, 4 }, lo3[3] = { 7, 0, 0 }, hi3[3] = { 8, 2, 2 };
    const double expected =
      BoxChord(lo1, hi1, p, d) - BoxChord(lo2, hi2, p, d) + BoxChord(lo3, hi3, p, d);
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      std::vector<RaySegment> segments;
      double rgba[4], length = 0.0;
      MERAY_CHECK(cr.Render.TraceRay(view, Options(mode), 0, 0, segments, rgba, length));
      MERAY_CHECK_CLOSE(length, expected, 1e-12);
      worst = std::max(worst, std::fabs(length - expected));
      reentering += cr.Render.GetLastFrameStatistics().Reentries > 0 ? 1 : 0;
      ++count;
    }
  }
  MERAY_CHECK(reentering > 100);
  std::printf("test10: %d rays through a hex block with a cavity and a second block, %d "
              "re-entering, worst |error| %.3g\n",
    count, reentering, worst);
}

void test11_eye_inside_warped_hexahedra()
{
  // Perspective eyes inside a grid of warped (non-convex) hexahedra: every pixel's path is the
  // distance from the eye to the box boundary along its ray. The first eye, at the centre
  // (1.5, 1.5, 1.5) of a cell warped by 0.45, was found in no cell by a convex-only test and
  // the image came out empty with no lost ray reported.
  CellRenderer cr(WarpedHexGrid(3, 0.45, 3), ConstantAttenuation(0.0, 12.0, 0.2));
  if (!cr.Built)
  {
    return;
  }
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(0.1, 2.9);
  const double lo[3] = { 0, 0, 0 }, hi[3] = { 3, 3, 3 };
  double worst = 0.0;
  int images = 0;
  for (int trial = 0; trial < 12; ++trial)
  {
    const double eye[3] = { trial == 0 ? 1.5 : u(rng), trial == 0 ? 1.5 : u(rng),
      trial == 0 ? 1.5 : u(rng) };
    double r[9];
    Rotation(0.4 * trial, 0.3 - 0.05 * trial, r);
    View view;
    view.Type = Projection::Perspective;
    view.Width = view.Height = 33;
    view.X0 = view.Y0 = -1.0;
    view.DX = view.DY = 2.0 / 33;
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        view.DataToView[4 * a + b] = r[3 * a + b];
      }
      view.DataToView[4 * a + 3] =
        -(r[3 * a] * eye[0] + r[3 * a + 1] * eye[1] + r[3 * a + 2] * eye[2]);
    }
    std::vector<float> rgba(4 * 33 * 33), length(33 * 33);
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      MERAY_CHECK(cr.Render.Render(view, Options(mode), rgba.data(), length.data()));
      MERAY_CHECK(cr.Render.GetLastFrameStatistics().LostRays == 0);
      MERAY_CHECK(cr.Render.GetLastFrameStatistics().MissingRays == 0);
      MERAY_CHECK(cr.Render.GetLastFrameStatistics().EyeCell >= 0);
      int wrong = 0;
      for (int j = 0; j < 33; ++j)
      {
        for (int i = 0; i < 33; ++i)
        {
          const double pu = view.X0 + (i + 0.5) * view.DX, pv = view.Y0 + (j + 0.5) * view.DY;
          const double norm = std::sqrt(pu * pu + pv * pv + 1.0);
          double d[3];
          for (int a = 0; a < 3; ++a)
          {
            d[a] = (r[a] * pu + r[3 + a] * pv + r[6 + a]) / norm;
          }
          // Forward distance to the box boundary: the chord of the ray from the eye.
          double t1 = 1e300;
          for (int a = 0; a < 3; ++a)
          {
            if (d[a] != 0.0)
            {
              t1 = std::min(t1, ((d[a] > 0 ? hi[a] : lo[a]) - eye[a]) / d[a]);
            }
          }
          const double error = std::fabs(length[j * 33 + i] - t1) / t1;
          worst = std::max(worst, error);
          wrong += error > 1e-5 ? 1 : 0;
        }
      }
      MERAY_CHECK(wrong == 0);
      ++images;
    }
  }
  std::printf("test11: %d images from eyes inside warped hexahedra, worst relative path error "
              "%.3g\n",
    images, worst);
}

void test13_trilinear_map()
{
  // The monomial form of the hexahedron's and voxel's maps agrees with their interpolation
  // functions, and its Newton inverse recovers the parametric point (warped cells).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25), unit(0.0, 1.0);
  double worstValue = 0.0, worstInverse = 0.0;
  for (int shape : { ShapeHexahedron, ShapeVoxel })
  {
    for (int trial = 0; trial < 200; ++trial)
    {
      double pts[8][3], values[8];
      const double* points[8];
      for (int k = 0; k < 8; ++k)
      {
        double corner[3];
        ShapeCorner(shape, k, corner);
        for (int a = 0; a < 3; ++a)
        {
          pts[k][a] = 10.0 + 2.0 * corner[a] + jitter(rng);
        }
        points[k] = pts[k];
        values[k] = unit(rng);
      }
      Trilinear map;
      map.Build(shape, points, values);
      const double r[3] = { unit(rng), unit(rng), unit(rng) };
      double weights[8], x[3] = { 0, 0, 0 }, value = 0.0;
      ShapeFunctions(shape, r, weights, nullptr);
      for (int k = 0; k < 8; ++k)
      {
        value += weights[k] * values[k];
        for (int a = 0; a < 3; ++a)
        {
          x[a] += weights[k] * pts[k][a];
        }
      }
      MERAY_CHECK_CLOSE(map.Value(r), value, 1e-13);
      double guess[3] = { 0.5, 0.5, 0.5 }, generic[3] = { 0.5, 0.5, 0.5 };
      MERAY_CHECK(map.Inverse(x, guess));
      MERAY_CHECK(InverseMap(shape, points, 8, x, generic));
      for (int a = 0; a < 3; ++a)
      {
        MERAY_CHECK_CLOSE(guess[a], r[a], 1e-10);
        MERAY_CHECK_CLOSE(generic[a], r[a], 1e-10);
        worstInverse = std::max(worstInverse, std::fabs(guess[a] - r[a]));
      }
      worstValue = std::max(worstValue, std::fabs(map.Value(r) - value));
    }
  }
  std::printf("test13: trilinear map vs interpolation functions %.3g, inverse %.3g\n", worstValue,
    worstInverse);
}

void test14_flat_cap_on_a_solid()
{
  // Regression (final review): a flat tet {0,1,2,4} lying on the face 012 of a solid tet, its
  // 4th point coplanar. In view space the rotation's rounding makes it a sliver of arbitrary
  // orientation, whose "front" faces could be the one it shares with the solid: seen from the
  // flat side about 10 % of the rays that hit the solid got no entry (length 0). Flatness is
  // now decided on the input coordinates. Every path must be the solid's exact chord.
  const double caps[3][3] = { { 1, 1, 0 }, { 0.3, 0.3, 0 }, { -0.7, -0.7, 0 } };
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(0.0, 6.283), u(-1.5, 1.5);
  int rays = 0, hits = 0, wrong = 0;
  for (const auto& cap : caps)
  {
    CellMesh m;
    m.AddPoint(0, 0, 0, 0);
    m.AddPoint(1, 0, 0, 1);
    m.AddPoint(0, 1, 0, 2);
    m.AddPoint(0.2, 0.2, -1, 3);
    m.AddPoint(cap[0], cap[1], cap[2], 4);
    m.AddCell(ShapeTetra, { 0, 1, 2, 3 });
    m.AddCell(ShapeTetra, { 0, 1, 2, 4 });
    CellRenderer cr(m, ConstantAttenuation(0.0, 5.0, 0.1));
    for (int v = 0; v < 40; ++v)
    {
      double r[9];
      Rotation(angle(rng), angle(rng) / 2 - 1.5, r);
      for (int k = 0; k < 100; ++k)
      {
        View view;
        SetRotation(view, r);
        view.Width = view.Height = 1;
        view.PixelOffset = 0.0;
        view.X0 = u(rng);
        view.Y0 = u(rng);
        double p[3], d[3];
        for (int a = 0; a < 3; ++a)
        {
          p[a] = r[a] * view.X0 + r[3 + a] * view.Y0;
          d[a] = r[6 + a];
        }
        const double expected = ConvexChord(m, ShapeTetra, p, d);
        for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
        {
          std::vector<RaySegment> segments;
          double rgba[4], length = 0.0;
          MERAY_CHECK(cr.Render.TraceRay(view, Options(mode), 0, 0, segments, rgba, length));
          MERAY_CHECK_CLOSE(length, expected, 1e-9);
          wrong += std::fabs(length - expected) > 1e-9 * std::max(1.0, expected) ? 1 : 0;
          ++rays;
          hits += expected > 0 ? 1 : 0;
        }
      }
    }
  }
  std::printf("test14: %d rays past a flat cap on a solid tet (%d hitting it), %d wrong\n", rays,
    hits, wrong);
}

void test08_bad_meshes()
{
  auto message = [](CellMesh m, bool offsets = true)
  {
    UnstructuredMesh mesh;
    mesh.SetCells(m.Connectivity.data(), offsets ? m.Offsets.data() : nullptr, m.Shapes.data(),
      m.NumberOfCells());
    mesh.SetNumberOfPoints(static_cast<std::int64_t>(m.Points.size() / 3));
    return mesh.Build() ? std::string() : mesh.Error();
  };
  const double identity[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  CellMesh unknown = SingleCell(ShapeHexahedron, identity);
  unknown.Shapes[0] = 25; // VTK_QUADRATIC_HEXAHEDRON
  MERAY_CHECK(message(unknown).find("unsupported type 25") != std::string::npos);
  CellMesh degenerate = SingleCell(ShapeHexahedron, identity);
  degenerate.Connectivity[7] = degenerate.Connectivity[6];
  MERAY_CHECK(
    message(degenerate).find("repeats point 6 (a degenerate hexahedron)") != std::string::npos);
  CellMesh sizes = SingleCell(ShapeWedge, identity);
  sizes.Shapes[0] = ShapePyramid;
  MERAY_CHECK(message(sizes).find("has 6 points instead of 5") != std::string::npos);
  CellMesh mixed = MixedBox(1, 0.0, 1);
  MERAY_CHECK(message(mixed, false).find("needs cell offsets") != std::string::npos);
  CellMesh range = SingleCell(ShapePyramid, identity);
  range.Connectivity[4] = 99;
  MERAY_CHECK(message(range).find("refers to point 99") != std::string::npos);
  // Mixed cells whose offsets do not start at 0 (would read unvalidated ids before them).
  CellMesh shifted = MixedBox(1, 0.0, 1);
  for (std::int64_t& o : shifted.Offsets)
  {
    o += 1;
  }
  shifted.Connectivity.insert(shifted.Connectivity.begin(), 1000000);
  MERAY_CHECK(message(shifted).find("offsets must start at 0") != std::string::npos);
  // The cell count's one limit is the 32-bit neighbour ids (face keys are 64-bit): 2^31
  // tetrahedra are refused before any cell is read (the connectivity here holds one).
  UnstructuredMesh huge;
  const CellMesh one = SingleCell(ShapeTetra, identity);
  huge.SetCells(one.Connectivity.data(), std::int64_t(1) << 31);
  huge.SetNumberOfPoints(4);
  MERAY_CHECK(!huge.Build() &&
    huge.Error().find("too many cells for 32-bit neighbour ids") != std::string::npos);
}

void test17_face_keys_past_32_bits()
{
  // Boundary triangles of cells past 2^27 (16 slots) or 2^26 (32 slots) have keys beyond
  // 32 bits: a front face keeps them in 40 bits and gives them back whole.
  for (const FaceKey key : { FaceKey(0), FaceKey(15), (FaceKey(1) << 31) + 7,
         FaceKey(253265000) * NarrowKeyStride + 5, (FaceKey(1) << 35) * WideKeyStride - 1 })
  {
    detail::FrontFace ff{};
    ff.SetCellFace(key);
    MERAY_CHECK(ff.CellFace() == key);
  }
  // Lists of keys are 4 bytes a key while every key fits 31 bits, 8 once one does not.
  const std::vector<FaceKey> narrow = { 3, 17, std::numeric_limits<std::int32_t>::max() };
  const std::vector<FaceKey> wide = { 3, FaceKey(253265000) * NarrowKeyStride + 5, 17 };
  const FaceKeyList a(narrow), b(wide);
  MERAY_CHECK(!a.IsWide() && a.Bytes() == 3 * sizeof(std::int32_t) && a[2] == narrow[2]);
  MERAY_CHECK(b.IsWide() && b.size() == 3 && b[1] == wide[1] && b[2] == 17);
  std::vector<FaceKey> seen;
  for (FaceKey key : b)
  {
    seen.push_back(key);
  }
  MERAY_CHECK(seen == wide && a != b);
}

void test12_collapsed_hexahedra()
{
  // Hexahedra with repeated points: pyramids and wedges in any of the three directions.
  std::int64_t out[8];
  const std::int64_t hex[8] = { 0, 1, 2, 3, 4, 5, 6, 7 };
  MERAY_CHECK(CollapseCell(ShapeHexahedron, hex, out) == ShapeHexahedron && std::equal(out, out + 8, hex));
  const std::int64_t top[8] = { 0, 1, 2, 3, 4, 4, 4, 4 };
  MERAY_CHECK(CollapseCell(ShapeHexahedron, top, out) == ShapePyramid);
  // The base in its cyclic order (either way round: the walk takes either orientation).
  MERAY_CHECK(out[4] == 4);
  for (int k = 0; k < 4; ++k)
  {
    const std::int64_t step = (out[(k + 1) % 4] - out[k] + 4) % 4;
    MERAY_CHECK(out[k] < 4 && (step == 1 || step == 3));
  }
  const std::int64_t side[8] = { 0, 9, 9, 3, 4, 9, 9, 7 }; // face {1, 2, 6, 5} to one point
  MERAY_CHECK(CollapseCell(ShapeHexahedron, side, out) == ShapePyramid && out[4] == 9);
  std::int64_t sorted[5];
  std::copy(out, out + 5, sorted);
  std::sort(sorted, sorted + 4);
  MERAY_CHECK(sorted[0] == 0 && sorted[1] == 3 && sorted[2] == 4 && sorted[3] == 7);
  const std::int64_t wedge[8] = { 0, 1, 2, 2, 4, 5, 6, 6 }; // VTK's wedge-as-hexahedron
  MERAY_CHECK(CollapseCell(ShapeHexahedron, wedge, out) == ShapeWedge);
  // Bottom triangle {0, 1, 2}, top {4, 5, 6}, matched along the hexahedron's vertical edges.
  for (int i = 0; i < 3; ++i)
  {
    MERAY_CHECK(out[i] < 3 && out[i + 3] == out[i] + 4);
  }
  const std::int64_t wedgeX[8] = { 0, 1, 2, 3, 0, 5, 6, 3 }; // edges 0-4 and 3-7 collapsed
  MERAY_CHECK(CollapseCell(ShapeHexahedron, wedgeX, out) == ShapeWedge);
  const std::int64_t odd[8] = { 0, 0, 0, 3, 4, 5, 6, 7 }; // three points into one
  MERAY_CHECK(CollapseCell(ShapeHexahedron, odd, out) == 0);
  const std::int64_t twisted[8] = { 0, 1, 2, 2, 4, 4, 6, 7 }; // edges not on opposite faces
  MERAY_CHECK(CollapseCell(ShapeHexahedron, twisted, out) == 0);
}
} // namespace

void test15_tangled_hexahedra()
{
  // IsTangledCell: the unit hexahedron and voxel, mirrored, sheared and randomly warped
  // (within 0.2) are not tangled; a vertex pushed through the opposite face, two vertices
  // swapped (a bow tie) or a corner made flat are.
  auto orient = [](const double* a, const double* b, const double* c, const double* d)
  { return meray::Orient3DSign(a, b, c, d); };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  int wrong = 0, cases = 0;
  for (int shape : { static_cast<int>(ShapeHexahedron), static_cast<int>(ShapeVoxel) })
  {
    for (int variant = 0; variant < 7; ++variant)
    {
      double p[8][3];
      for (int k = 0; k < 8; ++k)
      {
        ShapeCorner(shape, k, p[k]);
        if (variant == 1)
        {
          p[k][0] = -p[k][0]; // mirrored
        }
        else if (variant == 2)
        {
          p[k][0] += 0.7 * p[k][2]; // sheared
        }
        else if (variant == 3)
        {
          for (double& x : p[k])
          {
            x += jitter(rng);
          }
        }
      }
      if (variant == 4)
      {
        p[6][2] = -0.5; // through the bottom face
      }
      else if (variant == 5)
      {
        std::swap(p[0], p[1]); // bow tie
      }
      else if (variant == 6)
      {
        p[0][2] = 1.0; // corner 0 on the top face's plane: the corner at 3 is flat
        p[0][0] = p[0][1] = 0.5;
      }
      const double* points[8];
      for (int k = 0; k < 8; ++k)
      {
        points[k] = p[k];
      }
      const bool expected = variant >= 4;
      wrong += IsTangledCell(shape, points, orient) == expected ? 0 : 1;
      ++cases;
    }
  }
  std::printf("tangled hexahedra: %d cases, %d wrong\n", cases, wrong);
  MERAY_CHECK(wrong == 0);
}

// ME's face records (moved from TestRenderer, whose tetrahedral grids have ME's cell records
// instead): a frame creates them, a new view updates them in place and the image equals a
// fresh renderer's; the same view again re-projects nothing.
namespace
{
View FaceCacheView(double yaw)
{
  View view;
  view.Width = view.Height = 32;
  AimAtMixedBox(view, yaw, 0.2, 0.0);
  view.X0 = view.Y0 = -3.5;
  view.DX = view.DY = 7.0 / 32;
  return view;
}
} // namespace

void test16_face_cache_updates()
{
  const int n = 3;
  CellRenderer cr(MixedBox(n, 0.3, 9), ConstantAttenuation(0.0, 30.0, 0.05));
  const RenderOptions options = Options(TraversalMode::ME);
  std::vector<float> a(4 * 32 * 32), b(4 * 32 * 32), c(4 * 32 * 32);
  MERAY_CHECK(cr.Render.Render(FaceCacheView(0.3), options, a.data(), nullptr));
  const std::int64_t cached = cr.Render.GetCachedFaceCount();
  MERAY_CHECK(cached > 0);
  MERAY_CHECK(cr.Render.GetFaceCacheBytes() > 0);
  MERAY_CHECK(cr.Render.Render(FaceCacheView(0.6), options, b.data(), nullptr));
  MERAY_CHECK(cr.Render.GetLastFrameStatistics().UpdatedFaceCache);
  MERAY_CHECK(cr.Render.GetCachedFaceCount() >= cached);
  CellRenderer fresh(MixedBox(n, 0.3, 9), ConstantAttenuation(0.0, 30.0, 0.05));
  MERAY_CHECK(fresh.Render.Render(FaceCacheView(0.6), options, c.data(), nullptr));
  MERAY_CHECK(b == c);
  MERAY_CHECK(cr.Render.Render(FaceCacheView(0.6), options, b.data(), nullptr));
  MERAY_CHECK(!cr.Render.GetLastFrameStatistics().TransformedPoints);
  std::printf("test16: %lld cached faces after the first frame, %lld after the second\n",
    static_cast<long long>(cached), static_cast<long long>(cr.Render.GetCachedFaceCount()));
}

int main()
{
  test01_face_tables();
  test02_single_cells();
  test03_mixed_box_watertight();
  test04_mesh_counts();
  test05_overlapping_hex_and_tet();
  test06_native_interpolation();
  test07_images_modes_threads();
  test08_bad_meshes();
  test10_cavity_and_components();
  test11_eye_inside_warped_hexahedra();
  test12_collapsed_hexahedra();
  test13_trilinear_map();
  test14_flat_cap_on_a_solid();
  test15_tangled_hexahedra();
  test16_face_cache_updates();
  test17_face_keys_past_32_bits();
#ifdef MERAY_HAVE_TETGEN
  test09_tetgen_beside_hexahedra();
#endif
  return Finish("TestCells");
}
