/**
 * @file TestHelpers.h
 * @brief Checks with stated tolerances and small mesh builders shared by the core tests.
 */
#ifndef meray_TestHelpers_h
#define meray_TestHelpers_h

#include "CellShapes.h"
#include "Renderer.h"
#include "TransferFunction.h"
#include "UnstructuredMesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <map>
#include <random>
#include <vector>

#ifdef MERAY_HAVE_TETGEN
#include <tetgen.h>
#endif

namespace meraytest
{
inline int& Failures()
{
  static int failures = 0;
  return failures;
}
inline int& Checks()
{
  static int checks = 0;
  return checks;
}

#define MERAY_CHECK(cond)                                                                          \
  do                                                                                               \
  {                                                                                                \
    ++meraytest::Checks();                                                                         \
    if (!(cond))                                                                                   \
    {                                                                                              \
      ++meraytest::Failures();                                                                     \
      std::printf("FAILED %s:%d: %s\n", __FILE__, __LINE__, #cond);                                \
    }                                                                                              \
  } while (0)

/// |a - b| <= tol * max(1, |b|): relative for large values, absolute near zero.
#define MERAY_CHECK_CLOSE(a, b, tol)                                                               \
  do                                                                                               \
  {                                                                                                \
    ++meraytest::Checks();                                                                         \
    const double va_ = (a), vb_ = (b);                                                             \
    if (!(std::fabs(va_ - vb_) <= (tol)*std::fmax(1.0, std::fabs(vb_))))                           \
    {                                                                                              \
      ++meraytest::Failures();                                                                     \
      std::printf("FAILED %s:%d: %s = %.17g, expected %.17g (tol %g)\n", __FILE__, __LINE__, #a,   \
        va_, vb_, (double)(tol));                                                                  \
    }                                                                                              \
  } while (0)

/// Prints the summary line ctest users read and returns the exit code.
inline int Finish(const char* name)
{
  std::printf(
    "%s: %d checks, %d passed, %d failed\n", name, Checks(), Checks() - Failures(), Failures());
  return Failures() == 0 ? 0 : 1;
}

/// A structured n x n x n grid of unit cubes, each split into tetrahedra. With `five`, each
/// cube is split into 5 tets (parity alternating so neighbours match), otherwise into the 6
/// tets around its main diagonal.
struct GridMesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Cells;
  std::vector<double> Scalars;
};

inline GridMesh MakeGrid(int n, bool five, double scale = 1.0, double offset = 0.0)
{
  GridMesh g;
  auto id = [n](int i, int j, int k)
  { return static_cast<std::int64_t>((k * (n + 1) + j) * (n + 1) + i); };
  for (int k = 0; k <= n; ++k)
  {
    for (int j = 0; j <= n; ++j)
    {
      for (int i = 0; i <= n; ++i)
      {
        g.Points.push_back(offset + scale * i);
        g.Points.push_back(offset + scale * j);
        g.Points.push_back(offset + scale * k);
        g.Scalars.push_back(i + 2.0 * j + 3.0 * k);
      }
    }
  }
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        std::int64_t v[8];
        for (int c = 0; c < 8; ++c)
        {
          v[c] = id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        }
        if (five)
        {
          // Corners by bit pattern (x=1, y=2, z=4). Even cubes use the tet on corners
          // {1,2,4,7} as the centre, odd cubes the mirror {0,3,5,6}.
          static const int even[5][4] = { { 1, 2, 4, 7 }, { 0, 1, 2, 4 }, { 3, 1, 2, 7 },
            { 5, 1, 4, 7 }, { 6, 2, 4, 7 } };
          static const int odd[5][4] = { { 0, 3, 5, 6 }, { 1, 0, 3, 5 }, { 2, 0, 3, 6 },
            { 4, 0, 5, 6 }, { 7, 3, 5, 6 } };
          const auto& t = ((i + j + k) % 2 == 0) ? even : odd;
          for (const auto& tet : t)
          {
            for (int c : tet)
            {
              g.Cells.push_back(v[c]);
            }
          }
        }
        else
        {
          // Six tets sharing the diagonal 0-7, one per monotone path 0 -> 7.
          static const int paths[6][4] = { { 0, 1, 3, 7 }, { 0, 1, 5, 7 }, { 0, 2, 3, 7 },
            { 0, 2, 6, 7 }, { 0, 4, 5, 7 }, { 0, 4, 6, 7 } };
          for (const auto& tet : paths)
          {
            for (int c : tet)
            {
              g.Cells.push_back(v[c]);
            }
          }
        }
      }
    }
  }
  return g;
}

/// A mesh of any linear cells (VTK cell types, vtkCellArray-style offsets), built in place.
struct CellMesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Connectivity;
  std::vector<std::int64_t> Offsets{ 0 };
  std::vector<std::uint8_t> Shapes;
  std::vector<double> Scalars;

  std::int64_t AddPoint(double x, double y, double z, double s = 0.0)
  {
    this->Points.insert(this->Points.end(), { x, y, z });
    this->Scalars.push_back(s);
    return static_cast<std::int64_t>(this->Points.size() / 3 - 1);
  }
  void AddCell(int shape, std::initializer_list<std::int64_t> ids)
  {
    this->Connectivity.insert(this->Connectivity.end(), ids);
    this->Offsets.push_back(static_cast<std::int64_t>(this->Connectivity.size()));
    this->Shapes.push_back(static_cast<std::uint8_t>(shape));
  }
  std::int64_t NumberOfCells() const { return static_cast<std::int64_t>(this->Shapes.size()); }
};

/// The tetrahedra of `g` as a CellMesh.
inline CellMesh TetrahedralCellMesh(const GridMesh& g)
{
  CellMesh m;
  m.Points = g.Points;
  m.Scalars = g.Scalars;
  m.Connectivity = g.Cells;
  const std::int64_t n = static_cast<std::int64_t>(g.Cells.size() / 4);
  m.Shapes.assign(n, static_cast<std::uint8_t>(meray::ShapeTetra));
  for (std::int64_t c = 1; c <= n; ++c)
  {
    m.Offsets.push_back(4 * c);
  }
  return m;
}

/// The mixed box: five slabs of n x n unit cubes along x. x in [0, 2]: hexahedra (interior
/// points of the plane x = 1 displaced: curved, non-planar quads); [2, 3]: each cube as 6
/// pyramids around its centre; [3, 4]: each cube as 2 wedges; [4, 5]: each cube as 6 pyramids
/// of which the one on x = 4 stays a pyramid and the other five are split into 2 tetrahedra
/// along their base's global diagonal. The interface x = 4 (wedge quads against pyramid
/// quads) is conforming. The outer boundary is the planar box [0,5] x [0,n] x [0,n].
inline CellMesh MixedBox(int n, double warp, std::uint32_t seed)
{
  CellMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-warp, warp);
  std::map<std::array<int, 3>, std::int64_t> lattice;
  auto P = [&](int i, int j, int k)
  {
    const std::array<int, 3> key{ i, j, k };
    auto it = lattice.find(key);
    if (it != lattice.end())
    {
      return it->second;
    }
    double x = i, y = j, z = k;
    if (i == 1 && j > 0 && j < n && k > 0 && k < n)
    {
      x += jitter(rng);
      y += jitter(rng);
      z += jitter(rng);
    }
    const std::int64_t id = m.AddPoint(x, y, z, x * y + z);
    lattice[key] = id;
    return id;
  };
  for (int j = 0; j < n; ++j)
  {
    for (int k = 0; k < n; ++k)
    {
      for (int i = 0; i < 5; ++i)
      {
        std::int64_t v[8];
        for (int c = 0; c < 8; ++c)
        {
          v[c] = P(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        }
        // VTK hexahedron order from the bit-pattern corners (x = 1, y = 2, z = 4).
        const std::int64_t h[8] = { v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6] };
        if (i < 2)
        {
          m.AddCell(meray::ShapeHexahedron, { h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7] });
        }
        else if (i == 3)
        {
          // Split by the plane through the cube's vertical edges 0-4 and 2-6 (hex order).
          m.AddCell(meray::ShapeWedge, { h[0], h[1], h[2], h[4], h[5], h[6] });
          m.AddCell(meray::ShapeWedge, { h[0], h[2], h[3], h[4], h[6], h[7] });
        }
        else
        {
          const std::int64_t centre =
            m.AddPoint(i + 0.5, j + 0.5, k + 0.5, (i + 0.5) * (j + 0.5) + k + 0.5);
          const meray::ShapeFaces& hf = *meray::GetShapeFaces(meray::ShapeHexahedron);
          for (int f = 0; f < 6; ++f)
          {
            // Pyramid base = the hex face reversed (so the apex is on its inner side).
            const std::int64_t q[4] = { h[hf.Vertex[f][3]], h[hf.Vertex[f][2]], h[hf.Vertex[f][1]],
              h[hf.Vertex[f][0]] };
            if (i == 2 || f == 0)
            {
              m.AddCell(meray::ShapePyramid, { q[0], q[1], q[2], q[3], centre });
              continue;
            }
            int corner = 0;
            for (int c = 1; c < 4; ++c)
            {
              corner = q[c] < q[corner] ? c : corner;
            }
            const std::int64_t a = q[corner], b = q[(corner + 1) % 4], c = q[(corner + 2) % 4],
                               d = q[(corner + 3) % 4];
            m.AddCell(meray::ShapeTetra, { a, b, c, centre });
            m.AddCell(meray::ShapeTetra, { a, c, d, centre });
          }
        }
      }
    }
  }
  return m;
}

/// Hexahedra of `m` with an inverted or flat corner (the three edges at a vertex not
/// right-handed, VTK order): invalid cells, whose triangulated surface may fold through itself.
inline int InvertedHexahedra(const CellMesh& m)
{
  static const int adjacent[8][3] = { { 1, 3, 4 }, { 2, 0, 5 }, { 3, 1, 6 }, { 0, 2, 7 },
    { 7, 5, 0 }, { 4, 6, 1 }, { 5, 7, 2 }, { 6, 4, 3 } };
  int inverted = 0;
  for (std::size_t c = 0; c < m.Shapes.size(); ++c)
  {
    if (m.Shapes[c] != meray::ShapeHexahedron)
    {
      continue;
    }
    const std::int64_t* v = m.Connectivity.data() + m.Offsets[c];
    bool bad = false;
    for (int k = 0; k < 8 && !bad; ++k)
    {
      const double* p = &m.Points[3 * v[k]];
      bad = meray::Orient3DSign(p, &m.Points[3 * v[adjacent[k][0]]],
              &m.Points[3 * v[adjacent[k][1]]], &m.Points[3 * v[adjacent[k][2]]]) <= 0;
    }
    inverted += bad ? 1 : 0;
  }
  return inverted;
}

/// An n^3 grid of hexahedra over [0, n]^3 with its interior points (with `boundary`, all its
/// points: non-planar boundary quads) displaced by up to `warp` and its point ids shuffled (so
/// the quad diagonals go every way).
inline CellMesh WarpedHexGrid(int n, double warp, std::uint32_t seed, bool boundary = false)
{
  CellMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-warp, warp);
  const int side = n + 1;
  std::vector<std::int64_t> order(side * side * side);
  for (std::size_t k = 0; k < order.size(); ++k)
  {
    order[k] = static_cast<std::int64_t>(k);
  }
  std::shuffle(order.begin(), order.end(), rng);
  m.Points.resize(3 * order.size());
  m.Scalars.resize(order.size());
  for (int i = 0; i < side; ++i)
  {
    for (int j = 0; j < side; ++j)
    {
      for (int k = 0; k < side; ++k)
      {
        const std::int64_t id = order[(i * side + j) * side + k];
        const bool interior = boundary || (i > 0 && i < n && j > 0 && j < n && k > 0 && k < n);
        double x = i, y = j, z = k;
        if (interior)
        {
          x += jitter(rng);
          y += jitter(rng);
          z += jitter(rng);
        }
        m.Points[3 * id] = x, m.Points[3 * id + 1] = y, m.Points[3 * id + 2] = z;
        m.Scalars[id] = x + y * z;
      }
    }
  }
  auto P = [&](int i, int j, int k) { return order[(i * side + j) * side + k]; };
  for (int i = 0; i < n; ++i)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int k = 0; k < n; ++k)
      {
        m.AddCell(meray::ShapeHexahedron,
          { P(i, j, k), P(i + 1, j, k), P(i + 1, j + 1, k), P(i, j + 1, k), P(i, j, k + 1),
            P(i + 1, j, k + 1), P(i + 1, j + 1, k + 1), P(i, j + 1, k + 1) });
      }
    }
  }
  return m;
}

/// A mesh produced by TetGen (or any point/cell list), with a point scalar x + y.
struct TetGenMesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Cells;
  std::vector<double> Scalars;
};

#ifdef MERAY_HAVE_TETGEN
// Tetrahedralises the box [0,2]x[0,1]x[0,1], optionally with a cube cavity in its middle.
inline TetGenMesh GenerateBox(bool cavity, const char* switches)
{
  tetgenio in, out;
  std::vector<std::array<double, 3>> pts;
  std::vector<std::array<int, 4>> quads;
  auto addBox = [&](double x0, double y0, double z0, double x1, double y1, double z1)
  {
    const int base = static_cast<int>(pts.size());
    for (int c = 0; c < 8; ++c)
    {
      pts.push_back({ (c & 1) ? x1 : x0, (c & 2) ? y1 : y0, (c & 4) ? z1 : z0 });
    }
    const int faces[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 }, { 2, 6, 7, 3 },
      { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
    for (const auto& f : faces)
    {
      quads.push_back({ base + f[0], base + f[1], base + f[2], base + f[3] });
    }
  };
  addBox(0, 0, 0, 2, 1, 1);
  if (cavity)
  {
    addBox(0.75, 0.25, 0.25, 1.25, 0.75, 0.75);
  }
  in.numberofpoints = static_cast<int>(pts.size());
  in.pointlist = new REAL[3 * pts.size()];
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      in.pointlist[3 * i + k] = pts[i][k];
    }
  }
  in.numberoffacets = static_cast<int>(quads.size());
  in.facetlist = new tetgenio::facet[quads.size()];
  in.facetmarkerlist = new int[quads.size()];
  for (std::size_t f = 0; f < quads.size(); ++f)
  {
    tetgenio::facet& facet = in.facetlist[f];
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    facet.polygonlist[0].numberofvertices = 4;
    facet.polygonlist[0].vertexlist = new int[4];
    for (int k = 0; k < 4; ++k)
    {
      facet.polygonlist[0].vertexlist[k] = quads[f][k];
    }
    in.facetmarkerlist[f] = 1;
  }
  if (cavity)
  {
    in.numberofholes = 1;
    in.holelist = new REAL[3]{ 1.0, 0.5, 0.5 };
  }
  std::vector<char> sw(switches, switches + std::strlen(switches) + 1);
  tetrahedralize(sw.data(), &in, &out);
  TetGenMesh mesh;
  mesh.Points.assign(out.pointlist, out.pointlist + 3 * out.numberofpoints);
  for (int p = 0; p < out.numberofpoints; ++p)
  {
    mesh.Scalars.push_back(out.pointlist[3 * p] + out.pointlist[3 * p + 1]);
  }
  for (int k = 0; k < 4 * out.numberoftetrahedra; ++k)
  {
    mesh.Cells.push_back(out.tetrahedronlist[k]);
  }
  return mesh;
}
#endif

/// A 2-node transfer function: colour ramps black->white, attenuation `tau` constant.
inline meray::TransferFunction ConstantAttenuation(double lo, double hi, double tau)
{
  meray::TransferFunction tf;
  tf.SetColor({ lo, hi }, { 0, 0, 0, 1, 1, 1 }, true);
  tf.SetAttenuation({ lo, hi }, { tau, tau }, true);
  tf.Build();
  return tf;
}

/// A mesh with its topology built and a renderer reading it: points, point scalars (or the
/// given cell scalars) and a transfer function. Built in place (the renderer keeps pointers).
struct MeshRenderer
{
  GridMesh Grid;
  std::vector<double> CellScalars;
  meray::TransferFunction Function;
  meray::UnstructuredMesh Mesh;
  meray::Renderer Render;

  MeshRenderer(GridMesh grid, const meray::TransferFunction& tf,
    std::vector<double> cellScalars = std::vector<double>())
    : Grid(std::move(grid))
    , CellScalars(std::move(cellScalars))
    , Function(tf)
  {
    this->Mesh.SetCells(this->Grid.Cells.data(), this->Grid.Cells.size() / 4);
    this->Mesh.SetNumberOfPoints(this->Grid.Points.size() / 3);
    MERAY_CHECK(this->Mesh.Build());
    this->Render.SetMesh(&this->Mesh);
    this->Render.SetPoints(this->Grid.Points.data());
    if (this->CellScalars.empty())
    {
      this->Render.SetScalars(this->Grid.Scalars.data(), false);
    }
    else
    {
      this->Render.SetScalars(this->CellScalars.data(), true);
    }
    this->Render.SetTransferFunction(&this->Function);
  }
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;
};

/// A one-pixel parallel view whose single ray is the line x = x0, y = y0 (identity transform).
inline meray::View OrthoRayAt(double x0, double y0)
{
  meray::View v;
  v.Type = meray::Projection::Parallel;
  v.Width = v.Height = 1;
  v.PixelOffset = 0.0;
  v.X0 = x0;
  v.Y0 = y0;
  return v;
}

/// A one-pixel perspective view whose ray leaves the origin with direction (u, v, 1); the data
/// is translated by `shift`.
inline meray::View PerspectiveRayAt(double u, double v, const double shift[3])
{
  meray::View view;
  view.Type = meray::Projection::Perspective;
  view.Width = view.Height = 1;
  view.PixelOffset = 0.0;
  view.X0 = u;
  view.Y0 = v;
  view.DataToView[3] = shift[0];
  view.DataToView[7] = shift[1];
  view.DataToView[11] = shift[2];
  return view;
}

/// Number of vertices two cells share.
inline int SharedVertices(const meray::UnstructuredMesh& mesh, std::int64_t a, std::int64_t b)
{
  int shared = 0;
  for (int i = 0; i < 4; ++i)
  {
    for (int j = 0; j < 4; ++j)
    {
      shared += mesh.GetCellPoints(a)[i] == mesh.GetCellPoints(b)[j] ? 1 : 0;
    }
  }
  return shared;
}

} // namespace meraytest

#endif
