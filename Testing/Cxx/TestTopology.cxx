/**
 * Use-sets and neighbours against brute force on TetGen meshes (a box and a box with a cavity),
 * plus mesh statistics: every point's use-set equals the cells that list it, every face's
 * neighbour equals the other cell found by a sorted-face map, boundary counts agree.
 */
#include "TestHelpers.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <map>

#ifdef MERAY_HAVE_TETGEN
#include <tetgen.h>
#endif

using namespace meray;
using namespace meraytest;

namespace
{
struct TetGenMesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Cells;
};

#ifdef MERAY_HAVE_TETGEN
// Tetrahedralises the box [0,2]x[0,1]x[0,1], optionally with a cube cavity in its middle.
TetGenMesh Generate(bool cavity, const char* switches)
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
  for (int k = 0; k < 4 * out.numberoftetrahedra; ++k)
  {
    mesh.Cells.push_back(out.tetrahedronlist[k]);
  }
  return mesh;
}
#endif

void CheckAgainstBruteForce(const TetGenMesh& input, std::int64_t expectedHoles)
{
  TetMesh mesh;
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
  std::int64_t mismatched = 0;
  for (std::int64_t p = 0; p < nPoints; ++p)
  {
    std::vector<std::int32_t> got(cells.begin() + offsets[p], cells.begin() + offsets[p + 1]);
    std::sort(got.begin(), got.end());
    mismatched += got == brute[p] ? 0 : 1;
  }
  MERAY_CHECK(mismatched == 0);

  // Neighbours: a map from sorted face triples to the cells holding them.
  std::map<std::array<std::int64_t, 3>, std::vector<std::int64_t>> faces;
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    for (int f = 0; f < 4; ++f)
    {
      std::array<std::int64_t, 3> key;
      for (int k = 0; k < 3; ++k)
      {
        key[k] = input.Cells[4 * c + TetFaceVertices[f][k]];
      }
      std::sort(key.begin(), key.end());
      faces[key].push_back(c);
    }
  }
  std::int64_t boundary = 0, wrong = 0;
  for (const auto& entry : faces)
  {
    MERAY_CHECK(entry.second.size() <= 2);
    if (entry.second.size() == 1)
    {
      ++boundary;
    }
  }
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    for (int f = 0; f < 4; ++f)
    {
      std::array<std::int64_t, 3> key;
      for (int k = 0; k < 3; ++k)
      {
        key[k] = input.Cells[4 * c + TetFaceVertices[f][k]];
      }
      std::sort(key.begin(), key.end());
      const auto& owners = faces[key];
      const std::int64_t expected = owners.size() == 1 ? -1 : (owners[0] == c ? owners[1] : owners[0]);
      wrong += mesh.GetNeighbor(c, f) == expected ? 0 : 1;
    }
  }
  MERAY_CHECK(wrong == 0);
  const MeshStatistics stats = mesh.ComputeStatistics();
  MERAY_CHECK(stats.Cells == nCells);
  MERAY_CHECK(stats.BoundaryFaces == boundary);
  MERAY_CHECK(stats.Faces == static_cast<std::int64_t>(faces.size()));
  // Euler characteristic of the boundary surface(s): V - E + F = 2 per closed sphere; a
  // triangulated closed surface has E = 3F/2, so V_b = 2 * components + F_b / 2.
  MERAY_CHECK(stats.BoundaryPoints == 2 * (1 + expectedHoles) + stats.BoundaryFaces / 2);
  std::printf("mesh: %lld points, %lld boundary points, %lld faces, %lld boundary faces, %lld cells\n",
    static_cast<long long>(stats.Points), static_cast<long long>(stats.BoundaryPoints),
    static_cast<long long>(stats.Faces), static_cast<long long>(stats.BoundaryFaces),
    static_cast<long long>(stats.Cells));

  // Use-sets are released unless kept; neighbours survive.
  MERAY_CHECK(mesh.Build(false, 1));
  MERAY_CHECK(mesh.GetUseSetBytes() == 0);
  MERAY_CHECK(mesh.GetNeighborBytes() == static_cast<std::size_t>(16 * nCells));
}
} // namespace

int main()
{
#ifdef MERAY_HAVE_TETGEN
  CheckAgainstBruteForce(Generate(false, "pq1.4a0.002Q"), 0);
  CheckAgainstBruteForce(Generate(true, "pq1.4a0.002Q"), 1);
#else
  std::printf("TetGen not found at configure time: the topology test cannot run\n");
  ++meraytest::Failures();
#endif
  // The structured 5- and 6-tet grids, whose counts are known in closed form.
  for (bool five : { true, false })
  {
    const int n = 4;
    GridMesh g = MakeGrid(n, five);
    TetGenMesh m{ g.Points, g.Cells };
    CheckAgainstBruteForce(m, 0);
    TetMesh mesh;
    mesh.SetCells(g.Cells.data(), g.Cells.size() / 4);
    mesh.SetNumberOfPoints(g.Points.size() / 3);
    MERAY_CHECK(mesh.Build());
    // Each boundary square is split into 2 triangles: 6 n^2 squares.
    MERAY_CHECK(mesh.ComputeStatistics().BoundaryFaces == 12 * n * n);
  }
  return Finish("TestTopology");
}
