/**
 * @file TestCells.cxx
 * @brief Exact path lengths through hexahedra, voxels, wedges, pyramids, prisms and mixed
 * meshes: single cells, the curvilinear mixed box (rays aimed at vertices, edges and quad
 * diagonals), TetGen's tetrahedra beside hexahedra and pyramids, a cavity and a second
 * component, eyes inside warped hexahedra, a flat cap on a solid tetrahedron. The shapes'
 * tables, maps and refusals are TestCellShapes; what the cells render to, TestCellImages.
 */
#include "CellScenes.h"

#include <algorithm>
#include <map>
#include <random>

using namespace meray;
using namespace meraytest;

namespace
{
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
} // namespace

int main()
{
  test02_single_cells();
  test03_mixed_box_watertight();
  test10_cavity_and_components();
  test11_eye_inside_warped_hexahedra();
  test14_flat_cap_on_a_solid();
#ifdef MERAY_HAVE_TETGEN
  test09_tetgen_beside_hexahedra();
#endif
  return Finish("TestCells");
}
