/**
 * The exact oracle as a tool for scripts/defects.py, and its self-test.
 *
 * Tool: `TestDefectOracle --scene SCENE --out OUT [--threads N]` reads a scene written by
 * defects.py and writes, per pixel of its view (row-major from the bottom row), three doubles:
 * the exact inside length of the pixel's ray for perturbation 0 and the smallest and largest
 * over all perturbations (they differ only for rays within boundary face planes), from the
 * boundary-face crossings (ExactOracle.h), in the units of the renderer's path lengths; NaN
 * for a ray whose boundary crossings do not balance (counted as unbalanced).
 *
 * SCENE (little-endian): "MRSC", int32 version (1: tetrahedra, 2: any linear cells), int32
 * type (0 parallel, 1 perspective), int32 width, int32 height, float64 X0 DX Y0 DY
 * PixelOffset, float64 DataToView[16], int64 points, int64 cells, float64 xyz[3 * points]
 * (data coordinates), then version 1: int64 ids[4 * cells]; version 2: int64 connectivity
 * size, int64 ids[size], int64 offsets[cells + 1], uint8 VTK cell types[cells] (boundary
 * quads are split as meray splits them, ExactOracle.h).
 * OUT: "MROR", int32 version 1, int32 width, int32 height, int64 unbalanced rays,
 * float64 [height][width][3].
 *
 * Self-test (no arguments): writes a scene of a 4^3 grid seen along z with pixel corners on
 * the vertex lattice, runs the tool on it in-process and checks the lengths against the
 * exact chords (4 inside the square, 0 outside, {0, 4} on its border).
 */
#ifdef MERAY_HAVE_CGAL
#include "ExactOracle.h"
#include "TestHelpers.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <thread>

using namespace meraytest;

namespace
{
template <typename T>
bool ReadPod(std::ifstream& in, T& value)
{
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&value), sizeof(T)));
}
template <typename T>
void WritePod(std::ofstream& out, const T& value)
{
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

struct SceneFile
{
  meray::View View;
  std::vector<double> Points;
  std::vector<std::int64_t> Cells;   ///< tetrahedra (4 ids each), or the connectivity
  std::vector<std::int64_t> Offsets; ///< version 2 only: cells + 1 offsets into Cells
  std::vector<std::uint8_t> Shapes;  ///< version 2 only: VTK cell types (empty: tetrahedra)
};

bool ReadScene(const std::string& path, SceneFile& s)
{
  std::ifstream in(path, std::ios::binary);
  char magic[4];
  std::int32_t version, type, width, height;
  if (!in.read(magic, 4) || std::memcmp(magic, "MRSC", 4) != 0 || !ReadPod(in, version) ||
    (version != 1 && version != 2) || !ReadPod(in, type) || !ReadPod(in, width) ||
    !ReadPod(in, height))
  {
    return false;
  }
  s.View.Type = type == 1 ? meray::Projection::Perspective : meray::Projection::Parallel;
  s.View.Width = width;
  s.View.Height = height;
  ReadPod(in, s.View.X0);
  ReadPod(in, s.View.DX);
  ReadPod(in, s.View.Y0);
  ReadPod(in, s.View.DY);
  ReadPod(in, s.View.PixelOffset);
  for (double& m : s.View.DataToView)
  {
    ReadPod(in, m);
  }
  std::int64_t np, nc;
  if (!ReadPod(in, np) || !ReadPod(in, nc) || np < 0 || nc < 0)
  {
    return false;
  }
  s.Points.resize(3 * np);
  in.read(reinterpret_cast<char*>(s.Points.data()), 8 * s.Points.size());
  std::int64_t size = 4 * nc;
  if (version == 2 && (!ReadPod(in, size) || size < 0))
  {
    return false;
  }
  s.Cells.resize(size);
  in.read(reinterpret_cast<char*>(s.Cells.data()), 8 * s.Cells.size());
  if (version == 2)
  {
    s.Offsets.resize(nc + 1);
    s.Shapes.resize(nc);
    in.read(reinterpret_cast<char*>(s.Offsets.data()), 8 * s.Offsets.size());
    in.read(reinterpret_cast<char*>(s.Shapes.data()), s.Shapes.size());
  }
  return static_cast<bool>(in);
}

void WriteScene(const std::string& path, const SceneFile& s)
{
  std::ofstream out(path, std::ios::binary);
  out.write("MRSC", 4);
  const bool mixed = !s.Shapes.empty();
  WritePod(out, std::int32_t(mixed ? 2 : 1));
  WritePod(out, std::int32_t(s.View.Type == meray::Projection::Perspective ? 1 : 0));
  WritePod(out, std::int32_t(s.View.Width));
  WritePod(out, std::int32_t(s.View.Height));
  for (double v : { s.View.X0, s.View.DX, s.View.Y0, s.View.DY, s.View.PixelOffset })
  {
    WritePod(out, v);
  }
  for (double m : s.View.DataToView)
  {
    WritePod(out, m);
  }
  WritePod(out, std::int64_t(s.Points.size() / 3));
  WritePod(out, std::int64_t(mixed ? s.Shapes.size() : s.Cells.size() / 4));
  out.write(reinterpret_cast<const char*>(s.Points.data()), 8 * s.Points.size());
  if (mixed)
  {
    WritePod(out, std::int64_t(s.Cells.size()));
  }
  out.write(reinterpret_cast<const char*>(s.Cells.data()), 8 * s.Cells.size());
  if (mixed)
  {
    out.write(reinterpret_cast<const char*>(s.Offsets.data()), 8 * s.Offsets.size());
    out.write(reinterpret_cast<const char*>(s.Shapes.data()), s.Shapes.size());
  }
}

std::int64_t NumberOfCells(const SceneFile& s)
{
  return static_cast<std::int64_t>(s.Shapes.empty() ? s.Cells.size() / 4 : s.Shapes.size());
}

// Exact lengths for every pixel (3 doubles each); returns the number of unbalanced rays.
long long Solve(const SceneFile& s, std::vector<double>& result, int threads)
{
  const std::vector<double> viewPoints = oracle::ToViewFrame(s.Points, s.View);
  const oracle::Scene scene = s.Shapes.empty()
    ? oracle::Scene(viewPoints, s.Cells, false)
    : oracle::Scene(viewPoints, s.Cells, s.Offsets, s.Shapes);
  const int w = s.View.Width, h = s.View.Height;
  result.assign(3 * static_cast<std::size_t>(w) * h, 0.0);
  std::atomic<int> nextRow(0);
  std::atomic<long long> unbalanced(0);
  auto work = [&]()
  {
    for (int j = nextRow++; j < h; j = nextRow++)
    {
      for (int i = 0; i < w; ++i)
      {
        const oracle::Ray ray = oracle::PixelRay(s.View, i, j);
        bool closed = true;
        double* r = &result[3 * (static_cast<std::size_t>(j) * w + i)];
        r[0] = scene.BoundaryLength(ray, 0, &closed);
        if (scene.LastRayHadTies())
        {
          bool all = true;
          scene.BoundaryLengthRange(ray, r[1], r[2], &all);
          closed = closed && all;
        }
        else
        {
          r[1] = r[2] = r[0];
        }
        if (!closed)
        {
          // Entries and exits do not pair up (a mesh that overlaps itself or is open): there
          // is no exact inside length. NaN marks the pixel; defects.py leaves it out.
          r[0] = r[1] = r[2] = std::numeric_limits<double>::quiet_NaN();
          ++unbalanced;
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t)
  {
    pool.emplace_back(work);
  }
  for (std::thread& t : pool)
  {
    t.join();
  }
  return unbalanced;
}

int Tool(const std::string& scenePath, const std::string& outPath, int threads)
{
  SceneFile s;
  if (!ReadScene(scenePath, s))
  {
    std::fprintf(stderr, "cannot read scene %s\n", scenePath.c_str());
    return 2;
  }
  std::vector<double> result;
  const long long unbalanced = Solve(s, result, threads);
  std::ofstream out(outPath, std::ios::binary);
  out.write("MROR", 4);
  WritePod(out, std::int32_t(1));
  WritePod(out, std::int32_t(s.View.Width));
  WritePod(out, std::int32_t(s.View.Height));
  WritePod(out, std::int64_t(unbalanced));
  out.write(reinterpret_cast<const char*>(result.data()), 8 * result.size());
  std::printf("oracle: %d x %d rays, %lld cells, %lld unbalanced\n", s.View.Width, s.View.Height,
    static_cast<long long>(NumberOfCells(s)), unbalanced);
  return out ? 0 : 2;
}

void test01_round_trip()
{
  // The 5- and 6-tet grids (version 1) and a hexahedral grid with a warped interior and the
  // same planar boundary (version 2).
  const int n = 4;
  for (int kind = 0; kind < 3; ++kind)
  {
    SceneFile s;
    if (kind < 2)
    {
      const GridMesh g = MakeGrid(n, kind == 0);
      s.Points = g.Points;
      s.Cells = g.Cells;
    }
    else
    {
      const CellMesh h = WarpedHexGrid(n, 0.3, 7);
      s.Points = h.Points;
      s.Cells = h.Connectivity;
      s.Offsets = h.Offsets;
      s.Shapes = h.Shapes;
    }
    s.View.Width = s.View.Height = 4 * n + 5;
    s.View.X0 = s.View.Y0 = -0.5;
    s.View.DX = s.View.DY = 0.25;
    s.View.PixelOffset = 0.0;
    const std::string path = std::string(MERAY_TEST_OUTPUT_DIR) + "/oracle_scene.bin";
    WriteScene(path, s);
    SceneFile back;
    MERAY_CHECK(ReadScene(path, back));
    MERAY_CHECK(back.Points == s.Points && back.Cells == s.Cells && back.Offsets == s.Offsets &&
      back.Shapes == s.Shapes);
    std::vector<double> r;
    MERAY_CHECK(Solve(back, r, 2) == 0);
    long long bad = 0;
    for (int j = 0; j < s.View.Height; ++j)
    {
      for (int i = 0; i < s.View.Width; ++i)
      {
        const double x = -0.5 + 0.25 * i, y = -0.5 + 0.25 * j;
        const double* v = &r[3 * (j * s.View.Width + i)];
        const bool inside = x > 0 && x < n && y > 0 && y < n;
        const bool border = !inside && x >= 0 && x <= n && y >= 0 && y <= n;
        // Exact: lengths are integers here, compared with tolerance 0.
        bad += inside ? (v[0] != n || v[1] != n || v[2] != n)
          : border    ? (v[1] != 0 || v[2] != n)
                      : (v[0] != 0 || v[2] != 0);
      }
    }
    const char* names[3] = { "5-tet grid", "6-tet grid", "warped hexahedral grid" };
    std::printf("oracle tool on the %s: %lld wrong pixels\n", names[kind], bad);
    MERAY_CHECK(bad == 0);
  }
}
} // namespace

int main(int argc, char** argv)
{
  std::string scene, out;
  int threads = 2;
  for (int a = 1; a + 1 < argc; a += 2)
  {
    if (std::strcmp(argv[a], "--scene") == 0)
    {
      scene = argv[a + 1];
    }
    else if (std::strcmp(argv[a], "--out") == 0)
    {
      out = argv[a + 1];
    }
    else if (std::strcmp(argv[a], "--threads") == 0)
    {
      threads = std::atoi(argv[a + 1]);
    }
  }
  if (!scene.empty() && !out.empty())
  {
    return Tool(scene, out, threads);
  }
  test01_round_trip();
  return Finish("TestDefectOracle");
}
#else
#include <cstdio>
int main()
{
  std::printf("CGAL not found at configure time: no exact oracle\n");
  return 1;
}
#endif
