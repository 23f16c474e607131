/**
 * Use-sets and neighbours against brute force on TetGen meshes (a box and a box with a cavity),
 * plus mesh statistics: every point's use-set equals the cells that list it, every face's
 * neighbour equals the other cell found by a sorted-face map (from whole use-sets and from
 * those of each cell's two lowest vertices), boundary counts agree; boundary keys of every
 * shape against their definition.
 */
#include "CellScenes.h"
#include "TestHelpers.h"

#include <algorithm>
#include <array>
#include <map>

using namespace meray;
using namespace meraytest;

namespace
{
// `width`: the packed neighbour width Build() must choose (0: any); `pack`: packing enabled.
void CheckAgainstBruteForce(
  const TetGenMesh& input, std::int64_t expectedHoles, int width = 0, bool pack = true)
{
  UnstructuredMesh mesh;
  mesh.SetPackNeighbors(pack);
  const std::int64_t nCells = static_cast<std::int64_t>(input.Cells.size() / 4);
  const std::int64_t nPoints = static_cast<std::int64_t>(input.Points.size() / 3);
  mesh.SetCells(input.Cells.data(), nCells);
  mesh.SetNumberOfPoints(nPoints);
  MERAY_CHECK(mesh.Build(true, 2));
  MERAY_CHECK(nCells > 100);

  // Use-sets: exactly the cells listing each point, each once.
  std::vector<std::vector<std::int32_t>> brute(nPoints);
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    for (int i = 0; i < 4; ++i)
    {
      brute[input.Cells[4 * c + i]].push_back(static_cast<std::int32_t>(c));
    }
  }
  const auto& offsets = mesh.GetUseSetOffsets();
  const auto& cells = mesh.GetUseSetCells();
  MERAY_CHECK(static_cast<std::int64_t>(offsets.size()) == nPoints + 1);
  std::int64_t mismatched = 0, unordered = 0;
  for (std::int64_t p = 0; p < nPoints; ++p)
  {
    // In increasing order (built by two threads, each on its block of cells).
    std::vector<std::int32_t> got(cells.begin() + offsets[p], cells.begin() + offsets[p + 1]);
    unordered += std::is_sorted(got.begin(), got.end()) ? 0 : 1;
    std::sort(got.begin(), got.end());
    mismatched += got == brute[p] ? 0 : 1;
  }
  MERAY_CHECK(mismatched == 0);
  MERAY_CHECK(unordered == 0);

  // Neighbours: a map from sorted face triples to the cells holding them.
  auto faceKey = [&](std::int64_t c, int f)
  {
    std::array<std::int64_t, 3> key;
    for (int k = 0; k < 3; ++k)
    {
      key[k] = input.Cells[4 * c + TetFaceVertices[f][k]];
    }
    std::sort(key.begin(), key.end());
    return key;
  };
  std::map<std::array<std::int64_t, 3>, std::vector<std::int64_t>> faces;
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    for (int f = 0; f < 4; ++f)
    {
      faces[faceKey(c, f)].push_back(c);
    }
  }
  std::int64_t boundary = 0;
  for (const auto& entry : faces)
  {
    MERAY_CHECK(entry.second.size() <= 2);
    if (entry.second.size() == 1)
    {
      ++boundary;
    }
  }
  auto wrongNeighbors = [&]()
  {
    std::int64_t wrong = 0;
    for (std::int64_t c = 0; c < nCells; ++c)
    {
      for (int f = 0; f < 4; ++f)
      {
        const auto& owners = faces[faceKey(c, f)];
        const std::int64_t expected =
          owners.size() == 1 ? -1 : (owners[0] == c ? owners[1] : owners[0]);
        wrong += mesh.GetNeighbor(c, f) == expected ? 0 : 1;
      }
    }
    return wrong;
  };
  MERAY_CHECK(wrongNeighbors() == 0);
  const MeshStatistics stats = mesh.ComputeStatistics();
  MERAY_CHECK(stats.Cells == nCells);
  MERAY_CHECK(stats.BoundaryFaces == boundary);
  MERAY_CHECK(stats.Faces == static_cast<std::int64_t>(faces.size()));
  // Euler characteristic of the boundary surface(s): V - E + F = 2 per closed sphere; a
  // triangulated closed surface has E = 3F/2, so V_b = 2 * components + F_b / 2.
  MERAY_CHECK(stats.BoundaryPoints == 2 * (1 + expectedHoles) + stats.BoundaryFaces / 2);
  std::printf(
    "mesh: %lld points, %lld boundary points, %lld faces, %lld boundary faces, %lld cells\n",
    static_cast<long long>(stats.Points), static_cast<long long>(stats.BoundaryPoints),
    static_cast<long long>(stats.Faces), static_cast<long long>(stats.BoundaryFaces),
    static_cast<long long>(stats.Cells));

  // Use-sets are released unless kept; neighbours survive, packed: `width` bytes per face
  // (+ 3 bytes of padding), and a (slot, neighbour) pair per escaped difference.
  // Not kept, the use-sets list each cell at its two lowest vertices only (where the key
  // pairing gathers its faces): the same neighbours.
  // On 1 and 3 threads (3 blocks of cells, whose cursors the block count's cap allows here).
  MERAY_CHECK(mesh.Build(false, 3));
  MERAY_CHECK(wrongNeighbors() == 0);
  MERAY_CHECK(mesh.Build(false, 1));
  MERAY_CHECK(mesh.GetUseSetBytes() == 0);
  MERAY_CHECK(wrongNeighbors() == 0);
  const int chosen = mesh.GetPackedNeighborWidth();
  MERAY_CHECK(width == 0 || chosen == width);
  MERAY_CHECK(pack || chosen == 4);
  const std::int64_t escaped = mesh.GetNumberOfEscapedNeighbors();
  MERAY_CHECK(escaped * 1000 <= 4 * nCells);
  MERAY_CHECK(
    mesh.GetNeighborBytes() == static_cast<std::size_t>(chosen * 4 * nCells + 3 + 12 * escaped));
  std::printf(
    "neighbours: %d bytes per face, %lld escaped\n", chosen, static_cast<long long>(escaped));
}

// Packed neighbours of every width: a 20^3 grid (40,000 tets) in its own order (2 bytes),
// with 6 cells swapped across 35,000 ids (2 bytes with escapes), randomly permuted (3 bytes:
// over 1/1000 of the differences exceed 2 bytes), and with packing off (4 bytes).
void test_packed_neighbours()
{
  GridMesh g = MakeGrid(20, true);
  const std::int64_t nCells = static_cast<std::int64_t>(g.Cells.size() / 4);
  auto swapCells = [&g](std::int64_t a, std::int64_t b)
  {
    std::swap_ranges(g.Cells.begin() + 4 * a, g.Cells.begin() + 4 * a + 4, g.Cells.begin() + 4 * b);
  };
  CheckAgainstBruteForce(TetGenMesh{ g.Points, g.Cells, {} }, 0, 2);
  for (std::int64_t c : { 10, 2000, 4321 })
  {
    swapCells(c, c + 35000);
  }
  CheckAgainstBruteForce(TetGenMesh{ g.Points, g.Cells, {} }, 0, 2);
  std::uint64_t state = 7;
  for (std::int64_t c = nCells - 1; c > 0; --c)
  {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    swapCells(c, static_cast<std::int64_t>((state >> 33) % static_cast<std::uint64_t>(c + 1)));
  }
  CheckAgainstBruteForce(TetGenMesh{ g.Points, g.Cells, {} }, 0, 3);
  CheckAgainstBruteForce(TetGenMesh{ g.Points, g.Cells, {} }, 0, 4, false);
}
// Boundary keys against their definition: every triangle slot whose face has no neighbour, in
// increasing order (entry lists are merged and searched in that order).
void CheckBoundaryKeys(const CellMesh& m, const char* name)
{
  UnstructuredMesh mesh;
  mesh.SetCells(m.Connectivity.data(), m.Offsets.data(), m.Shapes.data(), m.NumberOfCells());
  mesh.SetNumberOfPoints(static_cast<std::int64_t>(m.Points.size() / 3));
  MERAY_CHECK(mesh.Build(false, 2));
  std::vector<FaceKey> expected;
  for (std::int64_t c = 0; c < m.NumberOfCells(); ++c)
  {
    const ShapeFaces& faces = *GetShapeFaces(m.Shapes[c]);
    for (int t = 0; t < TriangleSlots(faces); ++t)
    {
      int f, part;
      if (SlotTriangle(faces, t, f, part) && mesh.GetNeighbor(c, f) < 0)
      {
        expected.push_back(c * mesh.GetKeyStride() + t);
      }
    }
  }
  const FaceKeyList& got = mesh.GetBoundaryFaces();
  std::vector<FaceKey> listed;
  for (FaceKey key : got)
  {
    listed.push_back(key);
  }
  const bool same = listed == expected;
  MERAY_CHECK(same);
  std::printf(
    "boundary keys of %s: %zu, %s\n", name, expected.size(), same ? "as defined" : "WRONG");
}

// Every shape alone (all faces on the boundary: the further parts of pentagons and hexagons
// come after every face's first two), every prism stacked on a copy of itself (the shared
// polygon's triangles are not listed), and the mixed box.
void test_boundary_keys()
{
  const double identity[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  for (int shape = ShapeTetra; shape <= ShapeHexagonalPrism; ++shape)
  {
    CellMesh m = SingleCell(shape, identity);
    CheckBoundaryKeys(m, "one cell");
    if (shape == ShapeWedge || shape == ShapePentagonalPrism || shape == ShapeHexagonalPrism)
    {
      const std::int64_t half = static_cast<std::int64_t>(m.Points.size() / 6);
      std::vector<std::int64_t> top;
      for (std::int64_t k = half; k < 2 * half; ++k)
      {
        top.push_back(m.AddPoint(m.Points[3 * k], m.Points[3 * k + 1],
          2 * m.Points[3 * k + 2] - m.Points[3 * (k - half) + 2]));
      }
      const std::vector<std::int64_t> bottom(
        m.Connectivity.begin() + half, m.Connectivity.begin() + 2 * half);
      m.Connectivity.insert(m.Connectivity.end(), bottom.begin(), bottom.end());
      m.Connectivity.insert(m.Connectivity.end(), top.begin(), top.end());
      m.Offsets.push_back(static_cast<std::int64_t>(m.Connectivity.size()));
      m.Shapes.push_back(static_cast<std::uint8_t>(shape));
      CheckBoundaryKeys(m, "two prisms");
    }
  }
  CheckBoundaryKeys(MixedBox(3, 0.2, 5), "the mixed box");
  CheckBoundaryKeys(TetrahedralCellMesh(MakeGrid(4, true)), "a tetrahedral grid");
}
// A negative point count is refused before any id is compared with it (the tetrahedral check
// compares unsigned: every id would pass).
void test_negative_point_count()
{
  const GridMesh g = MakeGrid(2, true);
  UnstructuredMesh mesh;
  mesh.SetCells(g.Cells.data(), static_cast<std::int64_t>(g.Cells.size() / 4));
  mesh.SetNumberOfPoints(-1);
  MERAY_CHECK(!mesh.Build());
  MERAY_CHECK(mesh.Error() == "the grid has a negative number of points");
}
} // namespace

int main()
{
#ifdef MERAY_HAVE_TETGEN
  CheckAgainstBruteForce(GenerateBox(false, "pq1.4a0.002Q"), 0);
  CheckAgainstBruteForce(GenerateBox(true, "pq1.4a0.002Q"), 1);
#else
  std::printf("TetGen not found at configure time: the topology test cannot run\n");
  ++meraytest::Failures();
#endif
  // The structured 5- and 6-tet grids, whose counts are known in closed form.
  for (bool five : { true, false })
  {
    const int n = 4;
    GridMesh g = MakeGrid(n, five);
    TetGenMesh m{ g.Points, g.Cells, {} };
    CheckAgainstBruteForce(m, 0);
    UnstructuredMesh mesh;
    mesh.SetCells(g.Cells.data(), g.Cells.size() / 4);
    mesh.SetNumberOfPoints(g.Points.size() / 3);
    MERAY_CHECK(mesh.Build());
    // Each boundary square is split into 2 triangles: 6 n^2 squares.
    MERAY_CHECK(mesh.ComputeStatistics().BoundaryFaces == 12 * n * n);
  }
  test_packed_neighbours();
  test_boundary_keys();
  test_negative_point_count();
  return Finish("TestTopology");
}
