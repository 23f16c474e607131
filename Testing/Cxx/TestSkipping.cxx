/**
 * Empty-space skipping: the transfer function's zero test on scalar ranges, the visible cells
 * the renderer finds (counted here by brute force), and images with skipping equal to images
 * without it — rays through vertices and edges of visible/skipped interfaces (a checkerboard
 * of cells), flat layers, eyes inside visible and inside skipped cells, ME and EME, 1 and 2
 * threads — with no ray lost; what each frame rebuilds; the walk's cells are exactly the
 * visible ones of the walk without skipping.
 */
#include "RobustnessScenes.h"
#include "TestHelpers.h"

#include <algorithm>
#include <cmath>

using namespace meray;
using namespace meraytest;

namespace
{
// Attenuation 0 outside the open bands (a, b), a tent peaking at sigma in each; colour ramps
// over [0, top].
TransferFunction Bands(
  const std::vector<std::pair<double, double>>& bands, double top, double sigma)
{
  std::vector<double> x = { 0.0 }, tau = { 0.0 };
  for (const auto& band : bands)
  {
    x.insert(x.end(), { band.first, 0.5 * (band.first + band.second), band.second });
    tau.insert(tau.end(), { 0.0, sigma, 0.0 });
  }
  x.push_back(top);
  tau.push_back(0.0);
  TransferFunction tf;
  tf.SetColor({ 0.0, top }, { 1, 0.2, 0, 0, 0.4, 1 }, true);
  tf.SetAttenuation(x, tau, true);
  MERAY_CHECK(tf.Build());
  return tf;
}

TransferFunction Band(double a, double b, double top, double sigma)
{
  return Bands({ { a, b } }, top, sigma);
}

void test01_transparent_ranges()
{
  const TransferFunction tf = Band(2.0, 4.0, 10.0, 1.0);
  // Inside a zero piece, touching the band's feet (zero there), and beyond the nodes (clamped).
  MERAY_CHECK(tf.IsTransparentOn(0.0, 2.0));
  MERAY_CHECK(tf.IsTransparentOn(4.0, 10.0));
  MERAY_CHECK(tf.IsTransparentOn(-5.0, 1.0));
  MERAY_CHECK(tf.IsTransparentOn(11.0, 12.0));
  MERAY_CHECK(tf.IsTransparentOn(2.0, 2.0));
  MERAY_CHECK(tf.IsTransparentOn(4.0, 4.0));
  // Any overlap of the open band (a, b) is visible.
  MERAY_CHECK(!tf.IsTransparentOn(0.0, 2.0 + 1e-12));
  MERAY_CHECK(!tf.IsTransparentOn(4.0 - 1e-12, 5.0));
  MERAY_CHECK(!tf.IsTransparentOn(3.0, 3.0));
  MERAY_CHECK(!tf.IsTransparentOn(-1.0, 11.0));
  MERAY_CHECK(!tf.IsTransparentOn(2.5, 2.6));
  // NaN and reversed ranges are never skipped.
  MERAY_CHECK(!tf.IsTransparentOn(std::nan(""), 1.0));
  MERAY_CHECK(!tf.IsTransparentOn(1.0, 0.5));
  // Against the function itself: a piecewise-linear attenuation is zero on [lo, hi] exactly
  // when it is zero at lo, hi and on both sides of the breakpoints in between (unclamped and
  // clamped ends, several bands, random ranges including ones that end on breakpoints).
  TransferFunction open;
  open.SetColor({ 0.0, 10.0 }, { 1, 1, 1, 1, 1, 1 }, true);
  open.SetAttenuation({ 2.0, 3.0, 5.0 }, { 1.0, 0.0, 1.0 }, false);
  MERAY_CHECK(open.Build());
  {
    // Regression: unclamped, the attenuation is zero outside [2, 5] (it used to ramp from the
    // colour nodes at 0 and 10 to the end nodes' values: 0.5 at 1, 0.8 at 6).
    double rgb[3], tau;
    open.Evaluate(1.0, rgb, tau);
    MERAY_CHECK(tau == 0.0);
    open.Evaluate(6.0, rgb, tau);
    MERAY_CHECK(tau == 0.0);
    open.Evaluate(4.0, rgb, tau);
    MERAY_CHECK_CLOSE(tau, 0.5, 1e-15);
    // At the end of the node range an unclamped function has its node value (as
    // vtkPiecewiseFunction): review regression, the top node read 0, so a cell scalar equal
    // to the range's maximum (the usual set-up) was drawn transparent.
    TransferFunction top;
    top.SetColor({ 0.0, 10.0 }, { 1, 1, 1, 1, 1, 1 }, true);
    top.SetAttenuation({ 2.0, 10.0 }, { 1.0, 3.0 }, false);
    MERAY_CHECK(top.Build());
    top.Evaluate(10.0, rgb, tau);
    MERAY_CHECK(tau == 3.0);
    top.Evaluate(2.0, rgb, tau);
    MERAY_CHECK(tau == 1.0);
    top.Evaluate(10.5, rgb, tau);
    MERAY_CHECK(tau == 0.0);
    MERAY_CHECK(top.FindInterval(10.0, top.Size()) == top.FindInterval(10.0));
    MERAY_CHECK(!top.IsTransparentOn(10.0, 10.0) && top.IsTransparentOn(10.5, 11.0));
    // The same at an unclamped opacity's last node inside the colour range (at 5 here).
    open.Evaluate(5.0, rgb, tau);
    MERAY_CHECK(tau == 1.0);
    open.Evaluate(5.0 + 1e-12, rgb, tau);
    MERAY_CHECK(tau == 0.0);
    MERAY_CHECK(open.FindInterval(5.0, open.FindInterval(5.0)) == open.FindInterval(5.0));
    MERAY_CHECK(open.FindInterval(5.0, open.FindInterval(5.0) + 1) == open.FindInterval(5.0));
    MERAY_CHECK(!open.IsTransparentOn(5.0, 10.0) && open.IsTransparentOn(5.5, 10.0));
    MERAY_CHECK(open.IsTransparentOn(0.0, 1.9) && !open.IsTransparentOn(0.0, 2.0));
    MERAY_CHECK(!open.IsTransparentOn(4.9, 5.0));
  }
  const TransferFunction two = Bands({ { 1.0, 2.0 }, { 6.0, 6.5 } }, 10.0, 2.0);
  std::uint64_t state = 12345;
  auto uniform = [&state]()
  {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  int disagreements = 0, transparent = 0;
  const TransferFunction* functions[] = { &tf, &open, &two };
  for (const TransferFunction* f : functions)
  {
    const std::vector<double>& nodes = f->GetBreakpoints();
    for (int r = 0; r < 4000; ++r)
    {
      auto pick = [&]()
      {
        // Half of the ends on breakpoints, the others anywhere in [-1, 11].
        return uniform() < 0.5 ? nodes[static_cast<std::size_t>(uniform() * nodes.size())]
                               : -1.0 + 12.0 * uniform();
      };
      double lo = pick(), hi = pick();
      if (lo > hi)
      {
        std::swap(lo, hi);
      }
      std::vector<double> samples = { lo, hi };
      for (double x : nodes)
      {
        if (x > lo && x < hi)
        {
          samples.push_back(x);
        }
      }
      bool zero = true;
      for (double x : samples)
      {
        // The value at x, and the left limit where x is a breakpoint past lo (unclamped
        // functions step down to zero at their end nodes).
        double rgb[3], tau;
        const int piece = f->FindInterval(x);
        f->EvaluateOn(piece, x, rgb, tau);
        zero = zero && !(tau > 0.0);
        if (x > lo && piece > 0 && nodes[piece - 1] == x)
        {
          f->EvaluateOn(piece - 1, x, rgb, tau);
          zero = zero && !(tau > 0.0);
        }
      }
      transparent += zero ? 1 : 0;
      disagreements += f->IsTransparentOn(lo, hi) == zero ? 0 : 1;
    }
  }
  std::printf("transfer functions: 12000 ranges, %d transparent, %d disagreements\n", transparent,
    disagreements);
  MERAY_CHECK(disagreements == 0 && transparent > 1000);
  // Every rebuild is a new version.
  TransferFunction copy = tf;
  const std::uint64_t version = copy.GetVersion();
  MERAY_CHECK(copy.Build());
  MERAY_CHECK(copy.GetVersion() != version && copy.GetVersion() != 0);
}

// Parallel views with pixel corners on the grid's vertex lattice (rays through vertices,
// edges and faces of the unit grid), rotated ones, and perspective views from outside, from
// inside a visible cell and from inside a skipped one (set by the caller's eye position).
std::vector<View> Views(int size)
{
  std::vector<View> views;
  View axis;
  axis.Width = axis.Height = size;
  axis.X0 = axis.Y0 = -0.25;
  axis.DX = axis.DY = 1.5 / size;
  axis.PixelOffset = 0.0;
  views.push_back(axis);
  for (double angle : { 0.3, 0.785398 })
  {
    View v = axis;
    v.PixelOffset = 0.5;
    const double c = std::cos(angle), s = std::sin(angle), s2 = std::sin(0.4), c2 = std::cos(0.4);
    // Rotation about y, then about x, around the cube's centre.
    const double r[9] = { c, 0, s, s2 * s, c2, -s2 * c, -c2 * s, s2, c2 * c };
    for (int i = 0; i < 3; ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        v.DataToView[4 * i + k] = r[3 * i + k];
      }
      v.DataToView[4 * i + 3] = 0.5 - 0.5 * (r[3 * i] + r[3 * i + 1] + r[3 * i + 2]);
    }
    views.push_back(v);
  }
  View persp = axis;
  persp.Type = Projection::Perspective;
  persp.X0 = persp.Y0 = -0.6;
  persp.DX = persp.DY = 1.2 / size;
  persp.DataToView[3] = persp.DataToView[7] = -0.5;
  persp.DataToView[11] = 2.0; // eye at z = -2, outside
  views.push_back(persp);
  return views;
}

// Renders with and without skipping (ME and EME, 1 and 2 threads) and checks equal images,
// no lost ray, fewer steps; returns the visible-cell count reported.
std::int64_t CompareSkipping(MeshRenderer& scene, const View& view, const char* what)
{
  const std::size_t pixels = static_cast<std::size_t>(view.Width) * view.Height;
  std::vector<float> plain(4 * pixels), skipped(4 * pixels);
  RenderOptions options;
  options.SkipEmptyCells = false;
  MERAY_CHECK(scene.Render.Render(view, options, plain.data(), nullptr));
  const FrameStatistics before = scene.Render.GetLastFrameStatistics();
  MERAY_CHECK(before.LostRays == 0 && before.VisibleCells == -1);
  MERAY_CHECK(before.MissingRays == 0);
  std::int64_t visible = -1;
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    for (int threads : { 1, 2 })
    {
      options.SkipEmptyCells = true;
      options.Mode = mode;
      options.NumberOfThreads = threads;
      MERAY_CHECK(scene.Render.Render(view, options, skipped.data(), nullptr));
      const FrameStatistics& after = scene.Render.GetLastFrameStatistics();
      MERAY_CHECK(after.LostRays == 0);
      MERAY_CHECK(after.MissingRays == 0);
      MERAY_CHECK(after.Steps <= before.Steps);
      visible = after.VisibleCells;
      double worst = 0.0;
      for (std::size_t k = 0; k < 4 * pixels; ++k)
      {
        worst = std::max(worst, static_cast<double>(std::fabs(plain[k] - skipped[k])));
      }
      if (!(worst <= 1e-6))
      {
        std::printf("%s: %s, %d threads: skipping changes a pixel by %.3g\n", what,
          mode == TraversalMode::ME ? "ME" : "EME", threads, worst);
      }
      MERAY_CHECK(worst <= 1e-6);
    }
  }
  return visible;
}

void test02_band_of_point_scalars()
{
  // Scalars i + 2j + 3k on the vertices of a 6^3 grid (integers: cell ranges often end
  // exactly at the band's feet). Visible: cells whose range meets the open band (7, 11).
  const int n = 6;
  for (bool five : { true, false })
  {
    MeshRenderer scene(MakeGrid(n, five, 1.0 / n), Band(7.0, 11.0, 6.0 * n, 6.0));
    std::int64_t expected = 0;
    const std::int64_t cells = static_cast<std::int64_t>(scene.Grid.Cells.size() / 4);
    for (std::int64_t c = 0; c < cells; ++c)
    {
      double lo = 1e300, hi = -1e300;
      for (int k = 0; k < 4; ++k)
      {
        const double s = scene.Grid.Scalars[scene.Grid.Cells[4 * c + k]];
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
      expected += (hi > 7.0 && lo < 11.0) ? 1 : 0;
    }
    MERAY_CHECK(expected > 0 && expected < cells / 2);
    for (const View& view : Views(48))
    {
      MERAY_CHECK(CompareSkipping(scene, view, "band") == expected);
    }
  }
}

void test03_checkerboard_and_flat_layer()
{
  // Cell scalars 0 (attenuation 0) or 1 in a checkerboard of tetrahedra: every face is an
  // interface between walked and skipped cells, and axis rays run along them.
  TransferFunction tf;
  tf.SetColor({ 0.0, 1.0 }, { 0, 0, 1, 1, 1, 0 }, true);
  tf.SetAttenuation({ 0.0, 1.0 }, { 0.0, 3.0 }, true);
  MERAY_CHECK(tf.Build());
  for (int pattern = 0; pattern < 3; ++pattern)
  {
    // 0: tets alternate; 1: cubes alternate; 2: a flat (zero-volume) layer in a visible grid.
    GridMesh grid = pattern == 2 ? MakeSquashedGrid(5, true, 3, 0.0, 0, 0.0) : MakeGrid(5, true);
    for (double& x : grid.Points)
    {
      x /= 5.0;
    }
    const std::int64_t cells = static_cast<std::int64_t>(grid.Cells.size() / 4);
    std::vector<double> values(cells);
    std::int64_t expected = 0;
    for (std::int64_t c = 0; c < cells; ++c)
    {
      values[c] = pattern == 0 ? (c % 2) : (pattern == 1 ? ((c / 5) % 2) : 1.0);
      expected += values[c] > 0.0 ? 1 : 0;
    }
    if (pattern == 2)
    {
      expected -= 5 * 5 * 5; // the layer's 25 cubes of 5 flat tets: no volume, skipped
    }
    MeshRenderer scene(std::move(grid), tf, values);
    for (const View& view : Views(40))
    {
      MERAY_CHECK(CompareSkipping(scene, view, "checkerboard") == expected);
    }
  }
}

void test04_eye_in_visible_and_skipped_cells()
{
  // A perspective eye inside the grid, in a skipped cell and in a visible one.
  const int n = 6;
  MeshRenderer scene(MakeGrid(n, true, 1.0 / n), Band(7.0, 11.0, 6.0 * n, 6.0));
  View v;
  v.Type = Projection::Perspective;
  v.Width = v.Height = 40;
  v.X0 = v.Y0 = -1.0;
  v.DX = v.DY = 2.0 / 40;
  // Scalars i + 2j + 3k at (x, y, z) = (i, j, k) / n: 3.6 at the first eye (its cube's
  // vertices have 0 to 6: skipped), 9 at the second (inside the band).
  const double eyes[2][3] = { { 0.1, 0.1, 0.1 }, { 0.25, 0.25, 0.25 } };
  for (int e = 0; e < 2; ++e)
  {
    const double* eye = eyes[e];
    v.DataToView[3] = -eye[0];
    v.DataToView[7] = -eye[1];
    v.DataToView[11] = -eye[2];
    const std::int64_t visible = CompareSkipping(scene, v, "eye inside");
    // An eye in a skipped cell suspends skipping for the frame (every cell walked: -1).
    MERAY_CHECK(e == 1 ? visible > 0 : visible == -1);
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().EyeCell >= 0);
  }
  // Regression (review): the eye exactly on a vertex shared by visible and skipped cells of a
  // checkerboard (cell scalars (i + j + k) % 2 on a 2^3 grid of cubes, 5 tets each, the eye at
  // the central vertex (1, 1, 1), looking along (1.3, 0.7, 1.1), 80 degrees). The perturbed
  // eye lies in one cell for every ray; when that cell was skipped, the rays reached no
  // visible cell (faces through the eye are never entries) and 1,673 of 1,681 pixels came out
  // transparent with no ray counted as lost.
  {
    GridMesh grid = MakeGrid(2, true);
    std::vector<double> values(grid.Cells.size() / 4);
    for (std::size_t c = 0; c < values.size(); ++c)
    {
      const int cube = static_cast<int>(c / 5), i = cube % 2, j = (cube / 2) % 2, k = cube / 4;
      values[c] = (i + j + k) % 2;
    }
    TransferFunction tf;
    tf.SetColor({ 0.0, 1.0 }, { 1, 1, 1, 1, 0.5, 0 }, true);
    tf.SetAttenuation({ 0.0, 0.5, 1.0 }, { 0.0, 0.0, 1.0 }, true);
    MERAY_CHECK(tf.Build());
    MeshRenderer board(std::move(grid), tf, values);
    View w;
    w.Type = Projection::Perspective;
    w.Width = w.Height = 41;
    const double half = std::tan(40.0 * 3.14159265358979323846 / 180.0);
    w.X0 = w.Y0 = -half;
    w.DX = w.DY = 2.0 * half / 41;
    // Rows of the rotation taking the view direction (1.3, 0.7, 1.1) to +z, then the eye at
    // the vertex (1, 1, 1) moved to the origin.
    const double d[3] = { 1.3, 0.7, 1.1 };
    const double ln = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double z[3] = { d[0] / ln, d[1] / ln, d[2] / ln };
    double x[3] = { z[2], 0.0, -z[0] };
    const double lx = std::sqrt(x[0] * x[0] + x[2] * x[2]);
    x[0] /= lx;
    x[2] /= lx;
    const double y[3] = { z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2],
      z[0] * x[1] - z[1] * x[0] };
    const double* rows[3] = { x, y, z };
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        w.DataToView[4 * r + c] = rows[r][c];
      }
      w.DataToView[4 * r + 3] = -(rows[r][0] + rows[r][1] + rows[r][2]);
    }
    CompareSkipping(board, w, "eye on a vertex of visible and skipped cells");
    std::vector<float> rgba(4 * 41 * 41);
    RenderOptions options;
    options.SkipEmptyCells = true;
    MERAY_CHECK(board.Render.Render(w, options, rgba.data(), nullptr));
    int opaque = 0;
    for (int p = 0; p < 41 * 41; ++p)
    {
      opaque += rgba[4 * p + 3] > 0.1f ? 1 : 0;
    }
    std::printf(
      "eye on a checkerboard vertex: %d of %d pixels with alpha > 0.1\n", opaque, 41 * 41);
    MERAY_CHECK(opaque > 41 * 41 / 2);
  }
}

void test05_walk_visits_the_visible_cells()
{
  // TraceRay with skipping lists exactly the visible segments of the walk without it, with
  // the same depths (the re-entry depth from the entry test agrees to rounding).
  // Two bands: rays enter and leave the visible cells several times.
  const int n = 6;
  MeshRenderer scene(
    MakeGrid(n, true, 1.0 / n), Bands({ { 4.0, 7.0 }, { 14.0, 17.0 } }, 6.0 * n, 6.0));
  const View view = Views(48)[1];
  RenderOptions options;
  int rays = 0, reentering = 0;
  for (int j = 0; j < 48; j += 3)
  {
    for (int i = 0; i < 48; i += 3)
    {
      std::vector<RaySegment> all, visible;
      double rgbaAll[4], rgbaVisible[4], lengthAll, lengthVisible;
      options.SkipEmptyCells = false;
      MERAY_CHECK(scene.Render.TraceRay(view, options, i, j, all, rgbaAll, lengthAll));
      options.SkipEmptyCells = true;
      MERAY_CHECK(scene.Render.TraceRay(view, options, i, j, visible, rgbaVisible, lengthVisible));
      std::vector<RaySegment> expected;
      for (const RaySegment& s : all)
      {
        const std::int64_t* cp = scene.Grid.Cells.data() + 4 * s.Cell;
        double lo = 1e300, hi = -1e300;
        for (int k = 0; k < 4; ++k)
        {
          lo = std::min(lo, scene.Grid.Scalars[cp[k]]);
          hi = std::max(hi, scene.Grid.Scalars[cp[k]]);
        }
        if ((hi > 4.0 && lo < 7.0) || (hi > 14.0 && lo < 17.0))
        {
          expected.push_back(s);
        }
      }
      MERAY_CHECK(visible.size() == expected.size());
      const std::size_t m = std::min(visible.size(), expected.size());
      for (std::size_t k = 0; k < m; ++k)
      {
        MERAY_CHECK(visible[k].Cell == expected[k].Cell);
        MERAY_CHECK_CLOSE(visible[k].T0, expected[k].T0, 1e-12);
        MERAY_CHECK_CLOSE(visible[k].T1, expected[k].T1, 1e-12);
        MERAY_CHECK_CLOSE(visible[k].S0, expected[k].S0, 1e-9);
      }
      for (int c = 0; c < 4; ++c)
      {
        MERAY_CHECK_CLOSE(rgbaVisible[c], rgbaAll[c], 1e-12);
      }
      ++rays;
      reentering += scene.Render.GetLastFrameStatistics().Reentries > 0 ? 1 : 0;
    }
  }
  std::printf("traced %d rays, %d re-entering the visible cells\n", rays, reentering);
  MERAY_CHECK(reentering > 10);
}

void test06_what_each_frame_rebuilds()
{
  const int n = 4;
  MeshRenderer scene(MakeGrid(n, true, 1.0 / n), Band(3.0, 6.0, 6.0 * n, 2.0));
  View view = Views(16)[0];
  std::vector<float> rgba(4 * 16 * 16);
  RenderOptions options;
  options.SkipEmptyCells = true;
  MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), nullptr));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().RebuiltVisibility);
  const std::int64_t first = scene.Render.GetLastFrameStatistics().VisibleCells;
  const std::size_t bytes = scene.Render.GetVisibilityBytes();
  MERAY_CHECK(first > 0 && bytes > 0);
  // A camera move keeps them.
  view.X0 += 0.01;
  MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), nullptr));
  MERAY_CHECK(!scene.Render.GetLastFrameStatistics().RebuiltVisibility);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().VisibleCells == first);
  // A transfer function rebuilt in place with a wider band: recomputed, more cells.
  scene.Function = Band(3.0, 9.0, 6.0 * n, 2.0);
  MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), nullptr));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().RebuiltVisibility);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().VisibleCells > first);
  // Scalars changed in place: recomputed.
  for (double& s : scene.Grid.Scalars)
  {
    s = 100.0; // beyond the colour ramp, zero attenuation
  }
  scene.Render.ScalarsModified();
  MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), nullptr));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().RebuiltVisibility);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().VisibleCells == 0);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().Rays == 0);
  MERAY_CHECK(*std::max_element(rgba.begin(), rgba.end()) == 0.0f);
  // Path lengths asked for: every cell is walked (they are geometric).
  std::vector<float> lengths(16 * 16);
  MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), lengths.data()));
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().VisibleCells == -1);
  MERAY_CHECK(*std::max_element(lengths.begin(), lengths.end()) > 0.9f);
}

// Flat tetrahedra follow the points: a layer squashed in place is skipped after
// PointsModified, also under a new function, and walked again once restored.
void test07_flat_cells_follow_the_points()
{
  const int n = 4;
  // Every cell visible: skipping keeps a mask only for the flat ones.
  MeshRenderer scene(MakeGrid(n, true, 1.0 / n), ConstantAttenuation(-1e3, 1e3, 1.0));
  std::vector<float> rgba(4 * 16 * 16);
  auto visible = [&]
  {
    RenderOptions options;
    options.SkipEmptyCells = true;
    MERAY_CHECK(scene.Render.Render(Views(16)[0], options, rgba.data(), nullptr));
    return scene.Render.GetLastFrameStatistics().VisibleCells;
  };
  const std::int64_t cells = static_cast<std::int64_t>(scene.Grid.Cells.size() / 4);
  MERAY_CHECK(visible() == cells);
  // The cubes between z = 1/4 and z = 1/2 squashed onto z = 1/4: their 5 n^2 tetrahedra flat.
  const std::vector<double> original = scene.Grid.Points;
  for (std::size_t k = 2; k < scene.Grid.Points.size(); k += 3)
  {
    if (scene.Grid.Points[k] == 0.5)
    {
      scene.Grid.Points[k] = 0.25;
    }
  }
  scene.Render.PointsModified();
  MERAY_CHECK(visible() == cells - 5 * n * n);
  scene.Function = ConstantAttenuation(-1e3, 1e3, 2.0); // a new function
  MERAY_CHECK(visible() == cells - 5 * n * n);
  MERAY_CHECK(scene.Render.GetLastFrameStatistics().RebuiltVisibility);
  std::copy(original.begin(), original.end(), scene.Grid.Points.begin()); // in place
  scene.Render.PointsModified();
  MERAY_CHECK(visible() == cells);
}
} // namespace

int main()
{
  test01_transparent_ranges();
  test02_band_of_point_scalars();
  test03_checkerboard_and_flat_layer();
  test04_eye_in_visible_and_skipped_cells();
  test05_walk_visits_the_visible_cells();
  test06_what_each_frame_rebuilds();
  test07_flat_cells_follow_the_points();
  return Finish("TestSkipping");
}
