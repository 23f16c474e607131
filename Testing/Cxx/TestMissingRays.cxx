/**
 * The independent count of missing rays (FrameStatistics::MissingRays, MissingRays.h): 0 on
 * whole frames, -1 when not asked for, and, when rays vanish (entry faces dropped through the
 * test hook RenderOptions::DropEntryFaceForTesting, so the walk never starts and nothing is
 * counted lost), exactly the pixels that vanished — in parallel and perspective views, with
 * depth limits in front of and behind the mesh, and for TraceRay. The count tests only the
 * triangles whose pixel bounds hold an unwalked pixel: its summed-area table (UnwalkedPixels)
 * is checked against a brute-force count on every rectangle of small images.
 */
#include "MissingRays.h"
#include "TestHelpers.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace meray;
using namespace meraytest;

namespace
{
constexpr int Size = 48;

struct Scene : MeshRenderer
{
  // The unit cube as n^3 cubes of 5 tetrahedra (4: a boundary triangle covers about 8 of the
  // image's pixels; 16: about one).
  explicit Scene(int n = 4)
    : MeshRenderer(MakeGrid(n, true, 1.0 / n), ConstantAttenuation(0.0, 24.0, 1.0))
  {
  }
};

// An oblique view of the unit cube (three faces visible), parallel or with the eye 3 units
// away; the cube fills about a third of the image or more.
View ObliqueView(Projection type)
{
  View v;
  v.Type = type;
  v.Width = v.Height = Size;
  v.PixelOffset = 0.5;
  const double a = 0.5, b = 0.35;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  // Rotation about y by a, then about x by b, around the cube's centre.
  const double r[3][3] = { { ca, 0, sa }, { sb * sa, cb, -sb * ca }, { -cb * sa, sb, cb * ca } };
  const double depth = type == Projection::Perspective ? 3.0 : 0.0;
  for (int row = 0; row < 3; ++row)
  {
    double shift = 0.0;
    for (int col = 0; col < 3; ++col)
    {
      v.DataToView[4 * row + col] = r[row][col];
      shift -= 0.5 * r[row][col];
    }
    v.DataToView[4 * row + 3] = shift + (row == 2 ? depth : 0.0);
  }
  const double half = type == Projection::Perspective ? 0.35 : 0.9;
  v.X0 = v.Y0 = -half;
  v.DX = v.DY = 2.0 * half / Size;
  return v;
}

struct Frame
{
  std::vector<float> Rgba = std::vector<float>(4 * Size * Size);
  std::vector<float> Length = std::vector<float>(Size * Size);
  FrameStatistics Stats;
};

Frame RenderFrame(Scene& scene, const View& view, const RenderOptions& options)
{
  Frame f;
  MERAY_CHECK(scene.Render.Render(view, options, f.Rgba.data(), f.Length.data()));
  f.Stats = scene.Render.GetLastFrameStatistics();
  return f;
}

// Every third boundary triangle loses its entries.
bool DropEveryThird(meray::FaceKey cellFace)
{
  return cellFace % 3 == 0;
}

void test01_whole_frames_count_zero()
{
  Scene scene;
  for (Projection type : { Projection::Parallel, Projection::Perspective })
  {
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      RenderOptions options;
      options.Mode = mode;
      options.CountMissingRays = true;
      const Frame f = RenderFrame(scene, ObliqueView(type), options);
      int covered = 0;
      for (float l : f.Length)
      {
        covered += l > 0.0f;
      }
      std::printf("%s %s: %d covered, %lld missing, %llu lost\n",
        type == Projection::Parallel ? "parallel" : "perspective",
        mode == TraversalMode::EME ? "EME" : "ME", covered,
        static_cast<long long>(f.Stats.MissingRays),
        static_cast<unsigned long long>(f.Stats.LostRays));
      MERAY_CHECK(covered > Size * Size / 4 && covered < Size * Size);
      MERAY_CHECK(f.Stats.MissingRays == 0);
      MERAY_CHECK(f.Stats.LostRays == 0);
      options.CountMissingRays = false;
      MERAY_CHECK(RenderFrame(scene, ObliqueView(type), options).Stats.MissingRays == -1);
    }
  }
}

void test02_dropped_entries_are_missing()
{
  Scene scene;
  for (Projection type : { Projection::Parallel, Projection::Perspective })
  {
    const View view = ObliqueView(type);
    RenderOptions options;
    options.CountMissingRays = true;
    const Frame whole = RenderFrame(scene, view, options);
    options.DropEntryFaceForTesting = DropEveryThird;
    const Frame dropped = RenderFrame(scene, view, options);
    // In a convex mesh a covered ray enters through one boundary triangle: where it was
    // dropped the pixel is empty, elsewhere the ray walks its whole chord.
    std::int64_t vanished = 0, kept = 0;
    for (int p = 0; p < Size * Size; ++p)
    {
      vanished += whole.Length[p] > 0.0f && dropped.Length[p] == 0.0f;
      kept += dropped.Length[p] > 0.0f;
      MERAY_CHECK(dropped.Length[p] == 0.0f || dropped.Length[p] == whole.Length[p]);
    }
    std::printf("%s, every third entry face dropped: %lld pixels vanished (%lld kept), "
                "missing %lld, lost %llu\n",
      type == Projection::Parallel ? "parallel" : "perspective", static_cast<long long>(vanished),
      static_cast<long long>(kept), static_cast<long long>(dropped.Stats.MissingRays),
      static_cast<unsigned long long>(dropped.Stats.LostRays));
    MERAY_CHECK(vanished > 100 && kept > 100);
    MERAY_CHECK(dropped.Stats.LostRays == 0); // the walk cannot see them
    MERAY_CHECK(dropped.Stats.MissingRays == vanished);

    // Opaque geometry in front of the whole mesh hides every ray: none is missing. Behind
    // the whole mesh it hides nothing.
    for (double limit : { 1e-3, 100.0 })
    {
      const std::vector<double> depth(
        Size * Size, type == Projection::Parallel ? limit - (limit < 1.0 ? 10.0 : 0.0) : limit);
      options.DepthLimit = depth.data();
      const Frame f = RenderFrame(scene, view, options);
      std::printf(
        "  depth limit %g: missing %lld\n", depth[0], static_cast<long long>(f.Stats.MissingRays));
      MERAY_CHECK(f.Stats.MissingRays == (limit < 1.0 ? 0 : vanished));
    }
    options.DepthLimit = nullptr;

    // TraceRay, one pixel that vanished and one that did not.
    int gone = -1, there = -1;
    for (int p = 0; p < Size * Size; ++p)
    {
      if (whole.Length[p] > 0.0f && dropped.Length[p] == 0.0f && gone < 0)
      {
        gone = p;
      }
      if (dropped.Length[p] > 0.0f && there < 0)
      {
        there = p;
      }
    }
    for (int p : { gone, there })
    {
      std::vector<RaySegment> segments;
      double rgba[4], length;
      scene.Render.TraceRay(view, options, p % Size, p / Size, segments, rgba, length);
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == (p == gone ? 1 : 0));
      MERAY_CHECK(segments.empty() == (p == gone));
    }
  }
}

// Triangles of a pixel or two, every third or one in 61 dropped: the count skips the
// triangles whose pixel bounds hold no unwalked pixel, and must keep each of these, which
// hold few (one in 61: often only the pixel it covers).
void test03_small_dropped_triangles_are_counted()
{
  Scene scene(16);
  for (int every : { 3, 61 })
  {
    for (Projection type : { Projection::Parallel, Projection::Perspective })
    {
      const View view = ObliqueView(type);
      RenderOptions options;
      options.CountMissingRays = true;
      const Frame whole = RenderFrame(scene, view, options);
      options.DropEntryFaceForTesting = [every](std::int64_t face) { return face % every == 0; };
      const Frame dropped = RenderFrame(scene, view, options);
      std::int64_t vanished = 0;
      for (int p = 0; p < Size * Size; ++p)
      {
        vanished += whole.Length[p] > 0.0f && dropped.Length[p] == 0.0f;
      }
      std::printf("%s, 16^3 cubes, one entry face in %d dropped: %lld pixels vanished, "
                  "missing %lld\n",
        type == Projection::Parallel ? "parallel" : "perspective", every,
        static_cast<long long>(vanished), static_cast<long long>(dropped.Stats.MissingRays));
      MERAY_CHECK(whole.Stats.MissingRays == 0);
      MERAY_CHECK(vanished > (every == 3 ? 50 : 3));
      MERAY_CHECK(dropped.Stats.MissingRays == vanished);
    }
  }
}

// The table that decides which triangles the count keeps: every rectangle of small images,
// with blocks of rows and columns split unevenly between threads.
void test04_unwalked_pixel_counts()
{
  std::mt19937 random(7);
  std::int64_t rectangles = 0, wrong = 0;
  const std::array<int, 2> sizes[] = { { 1, 1 }, { 7, 5 }, { 5, 7 }, { 13, 2 } };
  for (const std::array<int, 2>& size : sizes)
  {
    const int width = size[0], height = size[1];
    for (double walkedShare : { 0.0, 0.5, 0.95, 1.0 })
    {
      std::vector<std::uint8_t> walked(static_cast<std::size_t>(width) * height);
      std::bernoulli_distribution isWalked(walkedShare);
      for (std::uint8_t& w : walked)
      {
        w = isWalked(random) ? 1 : 0;
      }
      for (int threads : { 1, 3 })
      {
        detail::UnwalkedPixels unwalked;
        unwalked.Build(walked.data(), width, height, threads);
        for (int i0 = 0; i0 < width; ++i0)
        {
          for (int i1 = i0; i1 < width; ++i1)
          {
            for (int j0 = 0; j0 < height; ++j0)
            {
              for (int j1 = j0; j1 < height; ++j1)
              {
                std::uint32_t expected = 0;
                for (int j = j0; j <= j1; ++j)
                {
                  for (int i = i0; i <= i1; ++i)
                  {
                    expected += walked[static_cast<std::size_t>(j) * width + i] == 0;
                  }
                }
                ++rectangles;
                wrong += unwalked.Count(i0, i1, j0, j1) != expected ||
                  unwalked.Any(i0, i1, j0, j1) != (expected > 0);
              }
            }
          }
        }
      }
    }
  }
  std::printf("unwalked pixels: %lld rectangles, %lld wrong counts\n",
    static_cast<long long>(rectangles), static_cast<long long>(wrong));
  MERAY_CHECK(rectangles > 1000);
  MERAY_CHECK(wrong == 0);
}

} // namespace

int main()
{
  test01_whole_frames_count_zero();
  test02_dropped_entries_are_missing();
  test03_small_dropped_triangles_are_counted();
  test04_unwalked_pixel_counts();
  return Finish("TestMissingRays");
}
