/**
 * Whole images from the core: covered-pixel counts on a grid viewed along an axis with pixel
 * centres on vertices and edges, determinism across thread counts (bit-identical), ME = EME,
 * depth limits (opaque geometry), ME's cell records in tetrahedral meshes (its images EME's bit
 * for bit, within 64 B a tetrahedron), and every integrator through the renderer against the
 * Reference.
 */
#include "AvailableMemory.h"
#include "TestHelpers.h"
#include "VectorWalk.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#if defined(__linux__)
#include <unistd.h>
#endif

using namespace meray;
using namespace meraytest;

namespace
{
// Red to blue, attenuation sigma to 2 sigma over the grid's scalar range.
TransferFunction RedBlueRamp(int n, double sigma)
{
  TransferFunction tf;
  tf.SetColor({ 0.0, 6.0 * n }, { 1, 0, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 0.0, 6.0 * n }, { sigma, 2 * sigma }, true);
  MERAY_CHECK(tf.Build());
  return tf;
}

struct Scene : MeshRenderer
{
  Scene(int n, bool five, double sigma)
    : MeshRenderer(MakeGrid(n, five, 1.0 / n), RedBlueRamp(n, sigma))
  {
  }
};

// A 32 x 32 parallel view of [-0.5, 1.5]^2 looking along +z, optionally rotated.
View AxisView(double offset, double angle)
{
  View v;
  v.Width = v.Height = 32;
  v.X0 = -0.5;
  v.Y0 = -0.5;
  v.DX = v.DY = 2.0 / 32;
  v.PixelOffset = offset;
  const double c = std::cos(angle), s = std::sin(angle);
  // Rotation about the y axis through the cube's centre (0.5, 0.5, 0.5).
  const double m[16] = { c, 0, s, 0.5 - 0.5 * c - 0.5 * s, 0, 1, 0, 0, -s, 0, c,
    0.5 + 0.5 * s - 0.5 * c, 0, 0, 0, 1 };
  std::copy(m, m + 16, v.DataToView);
  return v;
}

void test01_covered_pixels_axis_aligned()
{
  Scene scene(4, true, 1.0);
  for (double offset : { 0.5, 0.0 })
  {
    const View v = AxisView(offset, 0.0);
    std::vector<float> rgba(4 * 32 * 32), lengths(32 * 32);
    RenderOptions options;
    MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), lengths.data()));
    // The unit square covers pixels 8..23 in each direction (16 x 16), centres or corners.
    int covered = 0, exact = 0;
    for (int p = 0; p < 32 * 32; ++p)
    {
      covered += lengths[p] > 0.0f;
      exact += std::fabs(lengths[p] - 1.0f) <= 1e-6f;
    }
    std::printf("offset %.1f: %d covered pixels, %d with length 1\n", offset, covered, exact);
    MERAY_CHECK(covered == 256);
    MERAY_CHECK(exact == 256);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().Rays == 256);
  }
}

void test02_threads_and_modes()
{
  Scene scene(6, false, 2.0);
  for (Projection type : { Projection::Parallel, Projection::Perspective })
  {
    View v = AxisView(0.5, 0.3);
    if (type == Projection::Perspective)
    {
      // Eye 3 units in front of the cube, 32 x 32 rays over u, v in [-0.4, 0.4].
      v.Type = Projection::Perspective;
      v.X0 = v.Y0 = -0.4;
      v.DX = v.DY = 0.8 / 32;
      v.DataToView[3] -= 0.5;
      v.DataToView[7] -= 0.5;
      v.DataToView[11] += 2.5;
    }
    std::vector<std::vector<float>> images;
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      for (int threads : { 1, 2, 3 })
      {
        RenderOptions options;
        options.Mode = mode;
        options.NumberOfThreads = threads;
        options.TileSize = 8;
        std::vector<float> rgba(4 * 32 * 32);
        MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), nullptr));
        MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
        MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
        images.push_back(rgba);
      }
    }
    double maxModeDifference = 0.0, maxAlpha = 0.0;
    for (std::size_t k = 0; k < images[0].size(); ++k)
    {
      maxModeDifference =
        std::max(maxModeDifference, std::fabs(double(images[0][k]) - images[3][k]));
      maxAlpha = std::max(maxAlpha, double(images[0][k]));
    }
    MERAY_CHECK(images[0] == images[1] && images[1] == images[2]); // EME: bit-identical
    MERAY_CHECK(images[3] == images[4] && images[4] == images[5]); // ME: bit-identical
    MERAY_CHECK(maxModeDifference <= 1e-6);                        // ME = EME within 1e-6
    MERAY_CHECK(maxAlpha > 0.5);
    std::printf(
      "projection %d: ME-EME max difference %.3g\n", static_cast<int>(type), maxModeDifference);
  }
}

void test03_depth_limit()
{
  Scene scene(3, false, 1.0);
  const View v = AxisView(0.5, 0.0);
  std::vector<double> limit(32 * 32, 1e300);
  limit[16 * 32 + 16] = 0.375; // opaque geometry at depth 0.375 in the middle pixel
  limit[16 * 32 + 17] = -1.0;  // in front of the volume: nothing to integrate
  RenderOptions options;
  options.DepthLimit = limit.data();
  std::vector<float> rgba(4 * 32 * 32), lengths(32 * 32);
  MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), lengths.data()));
  MERAY_CHECK_CLOSE(lengths[16 * 32 + 16], 0.375, 1e-6);
  MERAY_CHECK(lengths[16 * 32 + 17] == 0.0f && rgba[4 * (16 * 32 + 17) + 3] == 0.0f);
  MERAY_CHECK_CLOSE(lengths[16 * 32 + 15], 1.0, 1e-6);
}

// ME in a tetrahedral mesh: cell records (point ids and neighbours, 32 B a cell) made once and
// point records (view point and scalar, 32 B a point) made for each view, no face records, so
// a new view has no face record to update; the image equals a fresh renderer's.
// (ME's face records are tested on other cells: TestCellImages test16.)
void test04_tetra_cell_records()
{
  Scene scene(5, true, 1.0);
  RenderOptions options;
  options.Mode = TraversalMode::ME;
  std::vector<float> a(4 * 32 * 32), b(4 * 32 * 32), c(4 * 32 * 32);
  MERAY_CHECK(scene.Render.Render(AxisView(0.5, 0.2), options, a.data(), nullptr));
  const std::size_t cells = static_cast<std::size_t>(scene.Mesh.GetNumberOfCells());
  const std::size_t points = static_cast<std::size_t>(scene.Mesh.GetNumberOfPoints());
  MERAY_CHECK(scene.Render.GetCachedFaceCount() == 0);
  MERAY_CHECK(scene.Render.GetFaceCacheBytes() == 32 * (cells + points));
  MERAY_CHECK(scene.Render.Render(AxisView(0.5, 0.5), options, b.data(), nullptr));
  MERAY_CHECK(!scene.Render.GetLastFrameStatistics().UpdatedFaceCache);
  MERAY_CHECK(scene.Render.GetFaceCacheBytes() == 32 * (cells + points));
  Scene fresh(5, true, 1.0);
  MERAY_CHECK(fresh.Render.Render(AxisView(0.5, 0.5), options, c.data(), nullptr));
  MERAY_CHECK(b == c);
  // Same view again: nothing re-projected.
  MERAY_CHECK(scene.Render.Render(AxisView(0.5, 0.5), options, b.data(), nullptr));
  MERAY_CHECK(!scene.Render.GetLastFrameStatistics().TransformedPoints);
  // New scalars: ME's point records (view points and scalars) follow them; ME = EME.
  std::vector<double> scalars = scene.Grid.Scalars;
  for (double& s : scalars)
  {
    s = 30.0 - s;
  }
  scene.Render.SetScalars(scalars.data(), false);
  MERAY_CHECK(scene.Render.Render(AxisView(0.5, 0.5), options, b.data(), nullptr));
  options.Mode = TraversalMode::EME;
  MERAY_CHECK(scene.Render.Render(AxisView(0.5, 0.5), options, c.data(), nullptr));
  MERAY_CHECK(b == c && b != a);
}
void test05_eye_inside()
{
  // The eye at the centre of the unit grid: every ray starts inside and must travel 0.5 to
  // 0.5 * sqrt(3) (to the boundary), whatever its direction.
  Scene scene(4, false, 1.0);
  View v;
  v.Type = Projection::Perspective;
  v.Width = v.Height = 32;
  v.X0 = v.Y0 = -1.0;
  v.DX = v.DY = 2.0 / 32;
  v.DataToView[3] = v.DataToView[7] = v.DataToView[11] = -0.5;
  std::vector<float> rgba(4 * 32 * 32), lengths(32 * 32);
  RenderOptions options;
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    options.Mode = mode;
    MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), lengths.data()));
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().EyeCell >= 0);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().Rays == 32 * 32);
    int wrong = 0;
    for (int j = 0; j < 32; ++j)
    {
      for (int i = 0; i < 32; ++i)
      {
        const double d[3] = { v.X0 + (i + 0.5) * v.DX, v.Y0 + (j + 0.5) * v.DY, 1.0 };
        const double m = std::max(std::fabs(d[0]), std::max(std::fabs(d[1]), 1.0));
        const double expected = 0.5 / m * std::sqrt(d[0] * d[0] + d[1] * d[1] + 1.0);
        wrong += std::fabs(lengths[j * 32 + i] - expected) <= 1e-6 * expected ? 0 : 1;
      }
    }
    MERAY_CHECK(wrong == 0);
  }
}
// Renders `pts`/`cells` (point scalars 1, constant attenuation 0.5) seen by `view`; returns the
// path-length image and checks that no ray was lost.
std::vector<float> PathLengths(
  const std::vector<double>& pts, const std::vector<std::int64_t>& cells, const View& view)
{
  GridMesh g;
  g.Points = pts;
  g.Cells = cells;
  g.Scalars.assign(pts.size() / 3, 1.0);
  MeshRenderer scene(std::move(g), ConstantAttenuation(0.0, 2.0, 0.5));
  RenderOptions options;
  options.NumberOfThreads = 1;
  std::vector<float> rgba(4 * view.Width * view.Height), lengths(view.Width * view.Height);
  MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), lengths.data()));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
  return lengths;
}

void test06_eye_on_boundary_regressions()
{
  // Review findings, literal scenes. (1) The eye exactly on a corner of cube A, cube B in front
  // along +x: rays whose line misses A were reported lost and B vanished (0 of 90 pixels).
  {
    const GridMesh a = MakeGrid(1, false), b = MakeGrid(1, false);
    std::vector<double> pts = a.Points;
    for (std::size_t k = 1; k < pts.size(); k += 3)
    {
      pts[k] -= 1.0; // A: y in [-1, 0]
    }
    std::vector<std::int64_t> cells = a.Cells;
    const std::int64_t base = static_cast<std::int64_t>(a.Points.size() / 3);
    for (std::size_t k = 0; k < b.Points.size(); k += 3)
    {
      pts.insert(pts.end(), { b.Points[k] + 3.0, b.Points[k + 1] + 0.5, b.Points[k + 2] - 0.5 });
    }
    for (std::int64_t c : b.Cells)
    {
      cells.push_back(c + base);
    }
    std::vector<int> shown;
    for (double shift : { 0.0, 1e-9 })
    {
      View v;
      v.Type = Projection::Perspective;
      v.Width = v.Height = 32;
      const double m[16] = { 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, shift, 0, 0, 0, 1 };
      std::copy(m, m + 16, v.DataToView); // looking along data +x from the origin
      v.X0 = v.Y0 = -0.5;
      v.DX = v.DY = 1.0 / 32;
      const std::vector<float> lengths = PathLengths(pts, cells, v);
      int pixels = 0;
      for (int p = 0; p < 32 * 32; ++p)
      {
        pixels += (p % 32) >= 16 && lengths[p] > 0.5; // u > 0: only B is there
      }
      shown.push_back(pixels);
    }
    MERAY_CHECK(shown[0] == 90 && shown[1] == 90);
  }
  // (2) One tet whose face ABC lies in the plane x = z through the eye: the medium was counted
  // twice on 1216 of 4096 pixels. (3) The eye 1e-16 outside that face: 313 pixels went black.
  const std::vector<double> pts = { -0.7, 0.3, -0.7, 1.3, -1.1, 1.3, 0.9, 1.7, 0.9, -1.3, 0.1,
    3.1 };
  const std::vector<std::int64_t> cells = { 0, 1, 2, 3 };
  std::vector<float> reference;
  for (double dx : { 1e-9, 0.0, -1e-9, -1e-16, -5e-17 })
  {
    View v;
    v.Type = Projection::Perspective;
    v.Width = v.Height = 64;
    v.X0 = v.Y0 = -0.3;
    v.DX = v.DY = 0.6 / 64;
    v.DataToView[3] = dx;
    const std::vector<float> lengths = PathLengths(pts, cells, v);
    if (reference.empty())
    {
      reference = lengths;
      continue;
    }
    int differing = 0;
    for (std::size_t p = 0; p < lengths.size(); ++p)
    {
      differing += std::fabs(lengths[p] - reference[p]) > 1e-6f ? 1 : 0;
    }
    std::printf("eye %g from the face plane: %d pixels differ\n", dx, differing);
    MERAY_CHECK(differing == 0);
  }
}
void test07_coordinate_range()
{
  // Offset by 1e6 and scaled by 1e-6: differences lose 12 of 16 digits, the exact path decides
  // many signs, and every ray must still cross the full (rounded) grid.
  const int n = 3;
  const TransferFunction tf = ConstantAttenuation(-1e3, 1e3, 1.0);
  MeshRenderer scene(MakeGrid(n, true, 1e-6, 1e6), tf);
  const GridMesh& g = scene.Grid;
  Renderer& r = scene.Render;
  View v;
  v.Width = v.Height = 32;
  v.X0 = v.Y0 = 1e6 - 1e-6;
  v.DX = v.DY = 5e-6 / 32;
  std::vector<float> rgba(4 * 32 * 32), lengths(32 * 32);
  RenderOptions options;
  MERAY_CHECK(r.Render(v, options, rgba.data(), lengths.data()));
  MERAY_CHECK(r.GetLastFrameStatistics().LostRays == 0);
  MERAY_CHECK(r.GetLastFrameStatistics().MissingRays == 0);
  const double lo = g.Points[0], hi = g.Points[3 * n]; // rounded x of the grid's ends
  const double chord = g.Points[3 * (n + 1) * (n + 1) * n + 2] - g.Points[2];
  int expected = 0, wrong = 0;
  for (int j = 0; j < 32; ++j)
  {
    for (int i = 0; i < 32; ++i)
    {
      const double x = v.X0 + (i + 0.5) * v.DX, y = v.Y0 + (j + 0.5) * v.DY;
      const bool inside = x >= lo && x < hi && y >= lo && y < hi;
      expected += inside ? 1 : 0;
      wrong += std::fabs(lengths[j * 32 + i] - (inside ? chord : 0.0)) <= 1e-4 * chord ? 0 : 1;
    }
  }
  std::printf("offset 1e6, scale 1e-6: %d covered pixels, %d wrong, %llu exact sign decisions\n",
    expected, wrong,
    static_cast<unsigned long long>(r.GetLastFrameStatistics().Predicates.ExactCalls));
  MERAY_CHECK(expected > 300);
  MERAY_CHECK(wrong == 0);
  // Beyond the range where products of three coordinates stay normal: a clear error.
  MeshRenderer tiny(MakeGrid(1, false, 1e-70, 0.0), tf);
  Renderer& rt = tiny.Render;
  View tv;
  tv.Width = tv.Height = 4;
  tv.DX = tv.DY = 1e-70;
  MERAY_CHECK(!rt.Render(tv, options, rgba.data(), lengths.data()));
  MERAY_CHECK(rt.Error().find("rescale") != std::string::npos);
  // A NaN coordinate, which std::max passed by: rejected by the core itself, not only by the
  // glue (the core is also called without it). One point of the 2^3 grid, then an infinity.
  for (const double bad : { std::nan(""), std::numeric_limits<double>::infinity(),
         -std::numeric_limits<double>::infinity() })
  {
    MeshRenderer broken(MakeGrid(1, false, 1.0, 0.0), tf);
    broken.Grid.Points[4] = bad;
    broken.Render.SetPoints(broken.Grid.Points.data());
    View nv;
    nv.Width = nv.Height = 4;
    nv.X0 = nv.Y0 = 0.0;
    nv.DX = nv.DY = 0.25;
    MERAY_CHECK(!broken.Render.Render(nv, options, rgba.data(), lengths.data()));
    MERAY_CHECK(broken.Render.Error() == "the mesh's points include NaN or infinite coordinates");
  }
}

void test08_integrators()
{
  // Every integrator through the renderer: PreIntegrated without a table is a clear error;
  // against the Reference, Linear agrees to 1e-6 (float output) and PreIntegrated with a 256^2
  // table to 1e-4; the non-thesis integrators walk the same rays (identical path lengths).
  Scene scene(4, true, 1.5);
  const View v = AxisView(0.5, 0.3);
  std::vector<float> reference(4 * 32 * 32), referenceLengths(32 * 32);
  RenderOptions options;
  options.Integrator = IntegratorType::Reference;
  MERAY_CHECK(scene.Render.Render(v, options, reference.data(), referenceLengths.data()));
  float maxAlpha = 0.0f;
  for (int p = 0; p < 32 * 32; ++p)
  {
    maxAlpha = std::max(maxAlpha, reference[4 * p + 3]);
  }
  MERAY_CHECK(maxAlpha > 0.5f); // a real, partly opaque picture

  options.Integrator = IntegratorType::PreIntegrated;
  std::vector<float> rgba(4 * 32 * 32), lengths(32 * 32);
  MERAY_CHECK(!scene.Render.Render(v, options, rgba.data(), lengths.data()));
  MERAY_CHECK(scene.Render.Error().find("pre-integration table") != std::string::npos);
  PreIntegrationTable table;
  MERAY_CHECK(table.Build(256));
  options.PreIntegration = &table;

  const struct
  {
    IntegratorType Type;
    double Tolerance;
  } cases[] = { { IntegratorType::Linear, 1e-6 }, { IntegratorType::PreIntegrated, 1e-4 },
    { IntegratorType::Homogeneous, -1.0 } };
  for (const auto& c : cases)
  {
    options.Integrator = c.Type;
    MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), lengths.data()));
    double error = 0.0;
    bool sameLengths = true;
    for (int p = 0; p < 32 * 32; ++p)
    {
      for (int k = 0; k < 4; ++k)
      {
        error = std::max(error, std::fabs(double(rgba[4 * p + k]) - reference[4 * p + k]));
      }
      sameLengths = sameLengths && lengths[p] == referenceLengths[p];
    }
    std::printf("integrator %d: max error against the Reference %.3e\n", int(c.Type), error);
    MERAY_CHECK(sameLengths);
    if (c.Tolerance > 0.0)
    {
      MERAY_CHECK(error <= c.Tolerance);
    }
  }
}
// AxisView(offset, angle) over size x size pixels covering [-1, 1]^2, or its perspective version:
// the eye 2 units back, a 0.8-wide window.
View SquareView(double offset, double angle, int size, bool perspective)
{
  View v = AxisView(offset, angle);
  v.Width = v.Height = size;
  v.DX = v.DY = 2.0 / size;
  if (perspective)
  {
    v.Type = Projection::Perspective;
    v.X0 = v.Y0 = -0.4;
    v.DX = v.DY = 0.8 / size;
    v.DataToView[3] -= 0.5;
    v.DataToView[7] -= 0.5;
    v.DataToView[11] += 2.0;
  }
  return v;
}

// The walk a frame asks for: 0 scalar, 1 four lanes (AVX2), 2 the widest the CPU runs.
RenderOptions WalkOptions(int walk)
{
  RenderOptions options;
  options.Vectorized = walk > 0;
  options.WideVectors = walk == 2;
  return options;
}

// The walk that frame runs where the CPU has what it takes.
WalkPath ExpectedWalk(int walk)
{
  if (walk == 0 || !detail::VectorWalkSupported())
  {
    return WalkPath::Scalar;
  }
  return walk == 2 && detail::WideVectorWalkSupported() ? WalkPath::AVX512 : WalkPath::AVX2;
}

} // namespace

// Both vectorised walks (four and eight lanes) against the scalar walk, bit for bit, with
// depth limits (z-buffer) in many pixels: rays handed back to the scalar walk at their limit,
// others stopped at opacity.
void test09_vector_walk_equals_scalar()
{
  Scene scene(6, true, 3.0);
  for (int perspective = 0; perspective < 2; ++perspective)
  {
    const View v = SquareView(0.5, 0.4, 48, perspective != 0);
    std::vector<double> limit(48 * 48);
    for (std::size_t k = 0; k < limit.size(); ++k)
    {
      // Deterministic depths across the grid's (view) depth range, some beyond it.
      limit[k] = (perspective ? 2.0 : 0.0) + 1.6 * static_cast<double>((k * 7919) % 97) / 97.0;
    }
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      for (double opacity : { 1.0, 0.7 })
      {
        std::vector<float> image[3], lengths[3];
        FrameStatistics stats[3];
        for (int walk = 0; walk < 3; ++walk)
        {
          RenderOptions options = WalkOptions(walk);
          options.Mode = mode;
          options.MaxOpacity = opacity;
          options.NumberOfThreads = 2;
          options.DepthLimit = limit.data();
          image[walk].resize(4 * 48 * 48);
          lengths[walk].resize(48 * 48);
          MERAY_CHECK(scene.Render.Render(v, options, image[walk].data(), lengths[walk].data()));
          stats[walk] = scene.Render.GetLastFrameStatistics();
          MERAY_CHECK(stats[walk].LostRays == 0);
          MERAY_CHECK(stats[walk].Walk == ExpectedWalk(walk));
        }
        MERAY_CHECK(stats[0].ScalarReason == ScalarWalkReason::Off);
        for (int walk = 1; walk < 3; ++walk)
        {
          MERAY_CHECK(std::memcmp(image[0].data(), image[walk].data(), 4 * image[0].size()) == 0);
          MERAY_CHECK(
            std::memcmp(lengths[0].data(), lengths[walk].data(), 4 * lengths[0].size()) == 0);
          MERAY_CHECK(stats[0].Steps == stats[walk].Steps);
          MERAY_CHECK(stats[0].Predicates.Evaluations == stats[walk].Predicates.Evaluations);
          if (detail::VectorWalkSupported())
          {
            MERAY_CHECK(stats[walk].Vector.Steps > stats[walk].Steps / 2);
            MERAY_CHECK(stats[walk].Vector.DepthLimit > 0);
            MERAY_CHECK(opacity == 1.0 || stats[walk].Vector.Opaque > 0);
          }
          else
          {
            MERAY_CHECK(stats[walk].ScalarReason == ScalarWalkReason::Unsupported);
          }
        }
      }
    }
  }
}

// ME in a tetrahedral mesh walks its cell records with EME's arithmetic: the same image and
// path lengths bit for bit, on the scalar and the vectorised walk, parallel and perspective,
// with and without empty-space skipping; the same steps. Its per-cell auxiliary bytes
// (neighbours, view points, cell records, visibility) stay within 64 a tetrahedron; the entry
// lists, per pixel, are left out (a tiny mesh has many pixels a cell).
void test10_me_equals_eme_tetrahedra()
{
  // A renderer per mode, so that EME's byte counts hold no ME records.
  Scene eme(8, false, 3.0), me(8, false, 3.0);
  Scene* scenes[2] = { &eme, &me };
  const double cells = static_cast<double>(me.Mesh.GetNumberOfCells());
  for (int perspective = 0; perspective < 2; ++perspective)
  {
    const View v = SquareView(0.5, 0.35, 64, perspective != 0);
    for (int skip = 0; skip < 2; ++skip)
    {
      for (int walk = 0; walk < 3; ++walk)
      {
        std::vector<float> image[2], lengths[2];
        FrameStatistics stats[2];
        double bytes[2] = { 0.0, 0.0 };
        std::size_t records[2] = { 0, 0 };
        for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
        {
          const int m = mode == TraversalMode::ME ? 1 : 0;
          Scene& scene = *scenes[m];
          RenderOptions options = WalkOptions(walk);
          options.Mode = mode;
          options.NumberOfThreads = 2;
          options.SkipEmptyCells = skip == 1;
          image[m].resize(4 * 64 * 64);
          lengths[m].resize(64 * 64);
          // Skipping is off where path lengths are asked for: render the image alone then.
          MERAY_CHECK(
            scene.Render.Render(v, options, image[m].data(), skip ? nullptr : lengths[m].data()));
          stats[m] = scene.Render.GetLastFrameStatistics();
          MERAY_CHECK(stats[m].LostRays == 0);
          MERAY_CHECK(stats[m].MissingRays == 0);
          bytes[m] = static_cast<double>(scene.Mesh.GetNeighborBytes() +
                       scene.Mesh.GetBoundaryFaceBytes() + scene.Render.GetViewPointBytes() +
                       scene.Render.GetFaceCacheBytes() + scene.Render.GetVisibilityBytes()) /
            cells;
          records[m] = scene.Render.GetFaceCacheBytes();
        }
        MERAY_CHECK(std::memcmp(image[0].data(), image[1].data(), 4 * image[0].size()) == 0);
        MERAY_CHECK(std::memcmp(lengths[0].data(), lengths[1].data(), 4 * lengths[0].size()) == 0);
        MERAY_CHECK(stats[0].Steps == stats[1].Steps);
        MERAY_CHECK(stats[0].Walk == stats[1].Walk);
        MERAY_CHECK(stats[1].Walk == ExpectedWalk(walk));
        MERAY_CHECK(stats[1].Rays > 1000);
        MERAY_CHECK(me.Render.GetCachedFaceCount() == 0);
        MERAY_CHECK(bytes[1] <= 64.0);
        MERAY_CHECK(records[0] == 0 &&
          records[1] == 32 * (me.Mesh.GetNumberOfCells() + me.Mesh.GetNumberOfPoints()));
        std::printf("projection %d, skip %d, walk %s: %llu rays, %llu steps; auxiliary "
                    "bytes/tet EME %.2f, ME %.2f\n",
          perspective, skip, WalkPathName(stats[1].Walk),
          static_cast<unsigned long long>(stats[1].Rays),
          static_cast<unsigned long long>(stats[1].Steps), bytes[0], bytes[1]);
      }
    }
  }
}

// ME's records declined by RecordMemoryLimit (a mesh too large for them): the walk reads the
// mesh's own arrays, with the records' image bit for bit, on all three walks, and the statistics
// say what the records would have taken. The limit is inclusive; a new limit decides again.
void test11_record_memory_limit()
{
  Scene scene(6, false, 2.0);
  const std::int64_t records =
    32 * (scene.Mesh.GetNumberOfCells() + scene.Mesh.GetNumberOfPoints());
  for (bool perspective : { false, true })
  {
    const View v = SquareView(0.5, 0.35, 48, perspective);
    for (int walk = 0; walk < 3; ++walk)
    {
      RenderOptions options = WalkOptions(walk);
      options.Mode = TraversalMode::ME;
      options.NumberOfThreads = 2;
      std::vector<float> built(4 * 48 * 48), declined(4 * 48 * 48), exact(4 * 48 * 48);
      for (std::int64_t limit : { std::int64_t(-1), records })
      {
        options.RecordMemoryLimit = limit;
        MERAY_CHECK(scene.Render.Render(v, options, built.data(), nullptr));
        MERAY_CHECK(scene.Render.GetLastFrameStatistics().DeclinedRecordBytes == 0);
        MERAY_CHECK(scene.Render.GetFaceCacheBytes() == static_cast<std::size_t>(records));
      }
      for (std::int64_t limit : { records - 1, std::int64_t(0) })
      {
        options.RecordMemoryLimit = limit;
        MERAY_CHECK(scene.Render.Render(v, options, declined.data(), nullptr));
        const FrameStatistics& stats = scene.Render.GetLastFrameStatistics();
        MERAY_CHECK(stats.DeclinedRecordBytes == records);
        MERAY_CHECK(stats.LostRays == 0 && stats.MissingRays == 0 && stats.Rays > 500);
        MERAY_CHECK(stats.Walk == ExpectedWalk(walk));
        MERAY_CHECK(scene.Render.GetFaceCacheBytes() == 0);
        MERAY_CHECK(std::memcmp(built.data(), declined.data(), 4 * built.size()) == 0);
      }
      // Declined, a second frame keeps the decision; EME's image is the same again.
      MERAY_CHECK(scene.Render.Render(v, options, declined.data(), nullptr));
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().DeclinedRecordBytes == records);
      options.Mode = TraversalMode::EME;
      MERAY_CHECK(scene.Render.Render(v, options, exact.data(), nullptr));
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().DeclinedRecordBytes == 0);
      MERAY_CHECK(std::memcmp(built.data(), exact.data(), 4 * built.size()) == 0);
    }
  }
  // Cell scalars have no point records: the cells' records alone fit a limit of their size.
  // Back to point scalars, the point records would pass it: the records are declined then.
  const std::int64_t cellRecords = 32 * scene.Mesh.GetNumberOfCells();
  std::vector<double> cellScalars(static_cast<std::size_t>(scene.Mesh.GetNumberOfCells()), 3.0);
  scene.Render.SetScalars(cellScalars.data(), true);
  RenderOptions options;
  options.Mode = TraversalMode::ME;
  options.RecordMemoryLimit = cellRecords;
  std::vector<float> rgba(4 * 48 * 48);
  const View v = SquareView(0.5, 0.35, 48, false);
  MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), nullptr));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().DeclinedRecordBytes == 0);
  MERAY_CHECK(scene.Render.GetFaceCacheBytes() == static_cast<std::size_t>(cellRecords));
  scene.Render.SetScalars(scene.Grid.Scalars.data(), false);
  MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), nullptr));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().DeclinedRecordBytes == records);
  MERAY_CHECK(scene.Render.GetFaceCacheBytes() == 0);
  scene.Render.SetScalars(cellScalars.data(), true);
  MERAY_CHECK(scene.Render.Render(v, options, rgba.data(), nullptr));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().DeclinedRecordBytes == 0);
#if defined(__linux__)
  // What the automatic limit reads: known on Linux, and no more than the machine has.
  const std::int64_t available = AvailableMemoryBytes();
  const std::int64_t physical =
    static_cast<std::int64_t>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGESIZE);
  MERAY_CHECK(available > 0 && available <= physical);
#endif
}

int main()
{
  test01_covered_pixels_axis_aligned();
  test02_threads_and_modes();
  test03_depth_limit();
  test04_tetra_cell_records();
  test05_eye_inside();
  test06_eye_on_boundary_regressions();
  test07_coordinate_range();
  test08_integrators();
  test09_vector_walk_equals_scalar();
  test10_me_equals_eme_tetrahedra();
  test11_record_memory_limit();
  return Finish("TestRenderer");
}
