/**
 * @file TestCellShapes.cxx
 * @brief What the core knows of each cell shape and mesh before any ray: closed, consistently
 * oriented face tables of every shape, the mixed box's counts, the meshes it refuses and why,
 * hexahedra collapsed into pyramids and wedges, the trilinear map and its inverse, tangled
 * hexahedra, face keys past 32 bits. (Rays through the cells: TestCells.)
 */
#include "CellScenes.h"
#include "CollapsedCells.h"
#include "ExactPredicates.h"
#include "FrameSetup.h"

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
  MERAY_CHECK(
    CollapseCell(ShapeHexahedron, hex, out) == ShapeHexahedron && std::equal(out, out + 8, hex));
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

int main()
{
  test01_face_tables();
  test04_mesh_counts();
  test08_bad_meshes();
  test12_collapsed_hexahedra();
  test13_trilinear_map();
  test15_tangled_hexahedra();
  test17_face_keys_past_32_bits();
  return Finish("TestCellShapes");
}
