/**
 * Rays through several pieces of mesh: two disjoint cubes along the ray (re-entry at the next
 * entry face), two unconnected cubes overlapping in depth (thesis section 3.1.4: media add up
 * in true depth order), and a TetGen box with a cavity (a mesh with a hole). Results are
 * compared with closed forms of piecewise-constant media. The tiles' entry lists, several a
 * pixel here, are sorted by counting into pixels: against std::sort on random lists.
 */
#include "TestHelpers.h"
#include "TileRendering.h"

#include <algorithm>
#include <cmath>
#include <random>

using namespace meray;
using namespace meraytest;

namespace
{
// Appends a unit cube split into 6 tets, shifted by dz along z, with cell scalar `scalar`.
void AppendCube(GridMesh& g, std::vector<double>& cellScalars, double dz, double scalar)
{
  const GridMesh cube = MakeGrid(1, false, 1.0, 0.0);
  const std::int64_t base = static_cast<std::int64_t>(g.Points.size() / 3);
  for (std::size_t k = 0; k < cube.Points.size(); k += 3)
  {
    g.Points.insert(
      g.Points.end(), { cube.Points[k], cube.Points[k + 1], cube.Points[k + 2] + dz });
    g.Scalars.push_back(scalar);
  }
  for (std::int64_t id : cube.Cells)
  {
    g.Cells.push_back(base + id);
  }
  cellScalars.insert(cellScalars.end(), cube.Cells.size() / 4, scalar);
}

struct Result
{
  double Rgba[4];
  double Length;
  bool Ok;
};

Result TraceAt(const GridMesh& g, const std::vector<double>& cellScalars,
  const TransferFunction& tf, double x, double y, bool cells, TraversalMode mode)
{
  MeshRenderer scene(g, tf, cells ? cellScalars : std::vector<double>());
  RenderOptions options;
  options.Mode = mode;
  std::vector<RaySegment> segments;
  Result r;
  r.Ok = scene.Render.TraceRay(OrthoRayAt(x, y), options, 0, 0, segments, r.Rgba, r.Length);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
  return r;
}

// Front-to-back compositing of constant media (colour c, attenuation sigma, length L).
struct Medium
{
  double C[3], Sigma, L;
};

void Composite(const std::vector<Medium>& media, double out[4])
{
  out[0] = out[1] = out[2] = out[3] = 0.0;
  for (const Medium& m : media)
  {
    const double alpha = 1.0 - std::exp(-m.Sigma * m.L);
    for (int k = 0; k < 3; ++k)
    {
      out[k] += (1.0 - out[3]) * m.C[k] * alpha;
    }
    out[3] += (1.0 - out[3]) * alpha;
  }
}

TransferFunction RedBlue(double sigmaRed, double sigmaBlue)
{
  TransferFunction tf;
  tf.SetColor({ 0.0, 1.0 }, { 1, 0, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 0.0, 1.0 }, { sigmaRed, sigmaBlue }, true);
  MERAY_CHECK(tf.Build());
  return tf;
}

void test01_reentry_disjoint_cubes()
{
  GridMesh g;
  std::vector<double> cells;
  AppendCube(g, cells, 0.0, 0.0);
  AppendCube(g, cells, 2.0, 1.0);
  const TransferFunction tf = RedBlue(0.7, 1.3);
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    const Result r = TraceAt(g, cells, tf, 0.3, 0.6, true, mode);
    MERAY_CHECK(r.Ok);
    MERAY_CHECK_CLOSE(r.Length, 2.0, 1e-12);
    double expected[4];
    Composite({ { { 1, 0, 0 }, 0.7, 1.0 }, { { 0, 0, 1 }, 1.3, 1.0 } }, expected);
    for (int k = 0; k < 4; ++k)
    {
      MERAY_CHECK_CLOSE(r.Rgba[k], expected[k], 1e-12);
    }
  }
}

void test02_overlapping_cubes()
{
  // Red cube on z in [0, 1], blue cube on z in [0.5, 1.5], not connected: on [0.5, 1] both
  // media are present, attenuations add and colours mix by attenuation.
  GridMesh g;
  std::vector<double> cells;
  AppendCube(g, cells, 0.0, 0.0);
  AppendCube(g, cells, 0.5, 1.0);
  const double sr = 0.9, sb = 2.1;
  const TransferFunction tf = RedBlue(sr, sb);
  double expected[4];
  const double mix = sr + sb;
  Composite(
    { { { 1, 0, 0 }, sr, 0.5 }, { { sr / mix, 0, sb / mix }, mix, 0.5 }, { { 0, 0, 1 }, sb, 0.5 } },
    expected);
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    const Result r = TraceAt(g, cells, tf, 0.3, 0.6, true, mode);
    MERAY_CHECK(r.Ok);
    MERAY_CHECK_CLOSE(r.Length, 2.0, 1e-12); // 1 in each medium
    for (int k = 0; k < 4; ++k)
    {
      // Constant media are integrated exactly on every sub-interval.
      MERAY_CHECK_CLOSE(r.Rgba[k], expected[k], 1e-12);
    }
  }
  // The same scene in the other order along the ray (blue in front).
  GridMesh h;
  std::vector<double> cells2;
  AppendCube(h, cells2, 0.5, 1.0);
  AppendCube(h, cells2, 0.0, 0.0);
  const Result r = TraceAt(h, cells2, tf, 0.3, 0.6, true, TraversalMode::EME);
  for (int k = 0; k < 4; ++k)
  {
    MERAY_CHECK_CLOSE(r.Rgba[k], expected[k], 1e-12); // cell order in memory does not matter
  }
}

void test03_box_with_cavity()
{
#ifdef MERAY_HAVE_TETGEN
  const TetGenMesh box = GenerateBox(true, "pq1.4a0.002Q");
  GridMesh g{ box.Points, box.Cells, box.Scalars };
  std::vector<double> none;
  const TransferFunction tf = ConstantAttenuation(-10, 10, 0.5);
  // Through the cavity [0.75,1.25]x[0.25,0.75]x[0.25,0.75]: inside z in [0,.25] and [.75,1].
  const Result through =
    TraceAt(g, none, tf, 1.0 + 1.0 / 64, 0.5 + 1.0 / 128, false, TraversalMode::EME);
  MERAY_CHECK(through.Ok);
  MERAY_CHECK_CLOSE(through.Length, 0.5, 1e-12);
  MERAY_CHECK_CLOSE(through.Rgba[3], 1.0 - std::exp(-0.25), 1e-12);
  const Result beside = TraceAt(g, none, tf, 0.3, 0.5 + 1.0 / 128, false, TraversalMode::ME);
  MERAY_CHECK_CLOSE(beside.Length, 1.0, 1e-12);
#else
  std::printf("TetGen not found at configure time: the cavity test cannot run\n");
  ++meraytest::Failures();
#endif
}
} // namespace

void test04_eye_inside_overlapping_parts()
{
  // Regression (review): a perspective eye inside two unconnected, overlapping parts (a 4^3
  // grid of 5-tet cubes and a copy shifted by (0.37, 0.21, 0.5), the eye at (2.1, 2.2, 2.3)):
  // only the part of the first eye cell found was drawn. Every ray must travel the sum of
  // its lengths in the parts rendered alone.
  const GridMesh part = MakeGrid(4, true);
  const double shift[3] = { 0.37, 0.21, 0.5 };
  GridMesh both = part;
  const std::int64_t base = static_cast<std::int64_t>(part.Points.size() / 3);
  for (std::size_t k = 0; k < part.Points.size(); ++k)
  {
    both.Points.push_back(part.Points[k] + shift[k % 3]);
  }
  both.Scalars.insert(both.Scalars.end(), part.Scalars.begin(), part.Scalars.end());
  for (std::int64_t id : part.Cells)
  {
    both.Cells.push_back(base + id);
  }
  GridMesh second = part;
  for (std::size_t k = 0; k < second.Points.size(); ++k)
  {
    second.Points[k] += shift[k % 3];
  }
  View v;
  v.Type = Projection::Perspective;
  v.Width = v.Height = 24;
  v.X0 = v.Y0 = -1.0;
  v.DX = v.DY = 2.0 / 24;
  v.DataToView[3] = -2.1;
  v.DataToView[7] = -2.2;
  v.DataToView[11] = -2.3;
  const TransferFunction tf = ConstantAttenuation(0.0, 30.0, 0.2);
  std::vector<float> lengths[3], rgba(4 * 24 * 24);
  const GridMesh* meshes[3] = { &part, &second, &both };
  for (int m = 0; m < 3; ++m)
  {
    MeshRenderer scene(*meshes[m], tf);
    lengths[m].resize(24 * 24);
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      RenderOptions options;
      options.Mode = mode;
      MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), lengths[m].data()));
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().EyeCell >= 0);
    }
  }
  int wrong = 0;
  for (int p = 0; p < 24 * 24; ++p)
  {
    const double expected = lengths[0][p] + lengths[1][p];
    wrong += std::fabs(lengths[2][p] - expected) <= 1e-5 * expected ? 0 : 1;
  }
  std::printf("eye inside two overlapping parts: %d of %d rays wrong\n", wrong, 24 * 24);
  MERAY_CHECK(wrong == 0);
}

// SortEntries against std::sort with EntryLess: tiles of 1 to 256 pixels, 0 to 4 entries a
// pixel on average, depths with ties (decided by the face key), pixels left without one.
void test05_entry_sort_is_std_sort()
{
  std::mt19937 random(11);
  std::vector<std::int32_t> starts;
  std::vector<detail::Entry> sorted;
  int lists = 0, wrong = 0;
  for (int pixels : { 1, 7, 256 })
  {
    for (int perPixel : { 0, 1, 4 })
    {
      for (int round = 0; round < 20; ++round)
      {
        std::uniform_int_distribution<int> pixel(0, pixels - 1), depth(0, 3);
        std::uniform_int_distribution<std::int64_t> face(0, 1000);
        std::vector<detail::Entry> entries(static_cast<std::size_t>(pixels * perPixel));
        for (detail::Entry& e : entries)
        {
          e.Pixel = pixel(random);
          e.Sigma = 1;
          e.T = 0.25 * depth(random);
          e.S = 0.0;
          e.CellFace = face(random);
        }
        detail::SortEntries(entries, pixels, starts, sorted);
        std::sort(entries.begin(), entries.end(), detail::EntryLess);
        ++lists;
        wrong += !std::equal(entries.begin(), entries.end(), sorted.begin(), sorted.end(),
          [](const detail::Entry& a, const detail::Entry& b)
          { return a.Pixel == b.Pixel && a.T == b.T && a.CellFace == b.CellFace; });
      }
    }
  }
  std::printf("entry sort: %d lists, %d out of std::sort's order\n", lists, wrong);
  MERAY_CHECK(wrong == 0);
}

int main()
{
  test01_reentry_disjoint_cubes();
  test02_overlapping_cubes();
  test03_box_with_cavity();
  test04_eye_inside_overlapping_parts();
  test05_entry_sort_is_std_sort();
  return Finish("TestOverlap");
}
