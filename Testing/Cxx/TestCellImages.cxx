/**
 * @file TestCellImages.cxx
 * @brief What cells other than tetrahedra render to: overlapping hex and tet parts (media add
 * up, colour in true depth order), native interpolation of a hexahedron against its trilinear
 * field, whole images of the mixed box (ME = EME, 1 thread = 2), ME's face records updated on a
 * view change. (Their path lengths: TestCells.)
 */
#include "CellScenes.h"

#include <algorithm>
#include <map>
#include <random>

using namespace meray;
using namespace meraytest;

namespace
{
void test05_overlapping_hex_and_tet()
{
  // A hex block (red) and a tetrahedral block (blue) overlapping in space in one mesh,
  // unconnected: media add up, so alpha = 1 - exp(-(s1 L1 + s2 L2)) whatever their depth
  // order, and the colour is the closed form of the piecewise-constant medium along the ray
  // (front part, overlap, back part), which depends on the true depth order.
  CellMesh m;
  const double sigma[2] = { 0.7, 0.3 };
  // Part 1: 2 x 2 x 2 hexahedra over [0, 2]^3 with warped interior point.
  std::map<std::array<int, 3>, std::int64_t> ids;
  for (int k = 0; k <= 2; ++k)
  {
    for (int j = 0; j <= 2; ++j)
    {
      for (int i = 0; i <= 2; ++i)
      {
        const bool centre = i == 1 && j == 1 && k == 1;
        ids[{ i, j, k }] = m.AddPoint(i + (centre ? 0.2 : 0.0), j - (centre ? 0.1 : 0.0), k);
      }
    }
  }
  for (int k = 0; k < 2; ++k)
  {
    for (int j = 0; j < 2; ++j)
    {
      for (int i = 0; i < 2; ++i)
      {
        auto P = [&](int a, int b, int c) { return ids[{ i + a, j + b, k + c }]; };
        m.AddCell(ShapeHexahedron,
          { P(0, 0, 0), P(1, 0, 0), P(1, 1, 0), P(0, 1, 0), P(0, 0, 1), P(1, 0, 1), P(1, 1, 1),
            P(0, 1, 1) });
      }
    }
  }
  const std::int64_t hexCells = m.NumberOfCells();
  // Part 2: a tetrahedralised grid over [1, 2.5] x [0.5, 2] x [0.75, 2.25], its own points.
  const GridMesh g = MakeGrid(3, true, 0.5, 0.0);
  const std::int64_t base = static_cast<std::int64_t>(m.Points.size() / 3);
  for (std::size_t k = 0; k < g.Points.size(); k += 3)
  {
    m.AddPoint(g.Points[k] + 1.0, g.Points[k + 1] + 0.5, g.Points[k + 2] + 0.75);
  }
  for (std::size_t k = 0; k < g.Cells.size(); k += 4)
  {
    m.AddCell(ShapeTetra,
      { base + g.Cells[k], base + g.Cells[k + 1], base + g.Cells[k + 2], base + g.Cells[k + 3] });
  }
  std::vector<double> cellScalars(m.NumberOfCells(), 2.0);
  std::fill(cellScalars.begin(), cellScalars.begin() + hexCells, 1.0);
  TransferFunction tf;
  tf.SetColor({ 1.0, 2.0 }, { 1, 0, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 1.0, 2.0 }, { sigma[0], sigma[1] }, true);
  MERAY_CHECK(tf.Build());
  CellRenderer cr(std::move(m), tf, cellScalars);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.05, 2.45);
  double worst = 0.0;
  int overlapping = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    View view;
    double r[9];
    Rotation(0.3 * trial, 0.2 + 0.01 * trial, r);
    SetRotation(view, r);
    const double centre[3] = { u(rng), u(rng), u(rng) };
    const double p[3] = { centre[0] - 10 * r[6], centre[1] - 10 * r[7], centre[2] - 10 * r[8] };
    const double d[3] = { r[6], r[7], r[8] };
    const double lo1[3] = { 0, 0, 0 }, hi1[3] = { 2, 2, 2 };
    const double lo2[3] = { 1, 0.5, 0.75 }, hi2[3] = { 2.5, 2, 2.25 };
    const double l1 = BoxChord(lo1, hi1, p, d), l2 = BoxChord(lo2, hi2, p, d);
    View one = view;
    AimParallelPixel(one, centre);
    std::vector<RaySegment> segments;
    double rgba[4], length = 0.0;
    for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
    {
      MERAY_CHECK(cr.Render.TraceRay(one, Options(mode), 0, 0, segments, rgba, length));
      const double expected = 1.0 - std::exp(-(sigma[0] * l1 + sigma[1] * l2));
      MERAY_CHECK_CLOSE(rgba[3], expected, 1e-9);
      MERAY_CHECK_CLOSE(length, l1 + l2, 1e-12);
      // Front to back over the sub-intervals between the two boxes' entry and exit depths.
      double a1, b1, a2, b2;
      const bool in1 = BoxInterval(lo1, hi1, p, d, a1, b1),
                 in2 = BoxInterval(lo2, hi2, p, d, a2, b2);
      std::vector<double> cuts;
      for (double t : { a1, b1, a2, b2 })
      {
        cuts.push_back(t);
      }
      std::sort(cuts.begin(), cuts.end());
      double red = 0.0, blue = 0.0, transmittance = 1.0;
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
      {
        const double mid = 0.5 * (cuts[k] + cuts[k + 1]), span = cuts[k + 1] - cuts[k];
        const double s1 = in1 && mid > a1 && mid < b1 ? sigma[0] : 0.0;
        const double s2 = in2 && mid > a2 && mid < b2 ? sigma[1] : 0.0;
        if (s1 + s2 <= 0.0 || span <= 0.0)
        {
          continue;
        }
        const double absorbed = transmittance * (1.0 - std::exp(-(s1 + s2) * span));
        red += absorbed * s1 / (s1 + s2);
        blue += absorbed * s2 / (s1 + s2);
        transmittance *= std::exp(-(s1 + s2) * span);
      }
      MERAY_CHECK_CLOSE(rgba[0], red, 1e-9);
      MERAY_CHECK_CLOSE(rgba[2], blue, 1e-9);
      MERAY_CHECK_CLOSE(rgba[1], 0.0, 1e-12);
      worst = std::max(worst, std::max(std::fabs(rgba[0] - red), std::fabs(rgba[2] - blue)));
      worst = std::max(worst, std::fabs(rgba[3] - expected));
    }
    overlapping += l1 > 0 && l2 > 0 ? 1 : 0;
  }
  MERAY_CHECK(overlapping > 100);
  std::printf(
    "test05: 300 rays, %d through both parts, worst |rgba error| %.3g\n", overlapping, worst);
}

void test06_native_interpolation()
{
  // One hexahedron (a unit cube seen obliquely) with the trilinear scalar s = x y z + x on its
  // corners, colour c = s and a constant attenuation tau: the native mode must integrate
  // C = int tau s(t) exp(-tau (t - t0)) dt for the cubic s(t) (reference: composite Simpson
  // with 20,000 intervals), the face mode the straight line between its entry and exit values.
  const double identity[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  CellMesh m = SingleCell(ShapeHexahedron, identity);
  for (int k = 0; k < 8; ++k)
  {
    const double* p = &m.Points[3 * k];
    m.Scalars[k] = p[0] * p[1] * p[2] + p[0];
  }
  const double tau = 0.5;
  TransferFunction tf;
  tf.SetColor({ 0.0, 2.0 }, { 0, 0, 0, 2, 2, 2 }, true);
  tf.SetAttenuation({ 0.0, 2.0 }, { tau, tau }, true);
  MERAY_CHECK(tf.Build());
  CellRenderer cr(std::move(m), tf);
  double r[9];
  Rotation(0.5, 0.6, r);
  View view;
  SetRotation(view, r);
  const double centre[3] = { 0.55, 0.45, 0.5 };
  AimParallelPixel(view, centre);
  // The ray in data space and its chord through the cube.
  const double d[3] = { r[6], r[7], r[8] };
  const double p[3] = { centre[0] - 5 * d[0], centre[1] - 5 * d[1], centre[2] - 5 * d[2] };
  double t0 = -1e300, t1 = 1e300;
  for (int a = 0; a < 3; ++a)
  {
    double ta = -p[a] / d[a], tb = (1 - p[a]) / d[a];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  auto field = [&](double t)
  {
    const double x = p[0] + t * d[0], y = p[1] + t * d[1], z = p[2] + t * d[2];
    return x * y * z + x;
  };
  const double length = t1 - t0;
  // Emission-absorption of a scalar profile f along the chord, by composite Simpson.
  auto integrate = [&](auto f)
  {
    const int intervals = 20000;
    const double h = length / intervals;
    double sum = 0.0;
    for (int k = 0; k <= intervals; ++k)
    {
      const double t = t0 + k * h;
      const double weight = k == 0 || k == intervals ? 1.0 : (k % 2 ? 4.0 : 2.0);
      sum += weight * tau * f(t) * std::exp(-tau * (t - t0));
    }
    return sum * h / 3.0;
  };
  const double exact = integrate(field);
  const double chord =
    integrate([&](double t) { return field(t0) + (field(t1) - field(t0)) * (t - t0) / length; });
  MERAY_CHECK(std::fabs(exact - chord) > 1e-3 * std::fabs(exact)); // the test can tell them apart
  RenderOptions native = Options(TraversalMode::EME);
  native.Interpolation = CellInterpolation::Native;
  native.CellTolerance = 1e-9;
  native.CellMaxDepth = 6;
  RenderOptions faces = Options(TraversalMode::EME);
  std::vector<RaySegment> segments;
  double rgba[4], traced = 0.0;
  MERAY_CHECK(cr.Render.TraceRay(view, native, 0, 0, segments, rgba, traced));
  MERAY_CHECK_CLOSE(traced, length, 1e-12);
  MERAY_CHECK(segments.size() == 1);
  if (segments.size() == 1)
  {
    // End values are the trilinear field at the entry and exit points.
    MERAY_CHECK_CLOSE(segments[0].S0, field(t0), 1e-10);
    MERAY_CHECK_CLOSE(segments[0].S1, field(t1), 1e-10);
  }
  // Up to 2187 linear pieces: chord errors of about 1e-8 relative.
  MERAY_CHECK_CLOSE(rgba[0], exact, 1e-7);
  const double nativeError = std::fabs(rgba[0] - exact);
  MERAY_CHECK(cr.Render.TraceRay(view, faces, 0, 0, segments, rgba, traced));
  MERAY_CHECK(segments.size() == 1);
  if (segments.size() == 1)
  {
    const double s0 = segments[0].S0, s1 = segments[0].S1;
    MERAY_CHECK_CLOSE(
      rgba[0], integrate([&](double t) { return s0 + (s1 - s0) * (t - t0) / length; }), 1e-9);
  }
  std::printf("test06: native |error| %.3g, faces |error| %.3g (the integral is %.6g)\n",
    nativeError, std::fabs(rgba[0] - exact), exact);
}

// Rotates `view` by (yaw, pitch) about the centre of MixedBox(3, ...), which it puts `depth`
// in front of the eye (0: at the view origin, for a parallel view).
void AimAtMixedBox(View& view, double yaw, double pitch, double depth)
{
  double r[9];
  Rotation(yaw, pitch, r);
  SetRotation(view, r);
  double c[3];
  const double centre[3] = { 2.5, 1.5, 1.5 };
  ToView(view, centre, c);
  view.DataToView[3] = -c[0];
  view.DataToView[7] = -c[1];
  view.DataToView[11] = depth - c[2];
}

void test07_images_modes_threads()
{
  // An oblique perspective image of the curvilinear mixed box: every pixel's path length is
  // its ray's chord through the box, and ME (2 threads) = EME (1 thread).
  const int n = 3;
  CellRenderer cr(MixedBox(n, 0.3, 9), ConstantAttenuation(0.0, 30.0, 0.05));
  View view;
  view.Type = Projection::Perspective;
  view.Width = 64;
  view.Height = 48;
  AimAtMixedBox(view, 0.7, 0.35, 12.0);
  view.X0 = -0.4;
  view.DX = 0.8 / 64;
  view.Y0 = -0.3;
  view.DY = 0.6 / 48;
  const std::size_t pixels = 64 * 48;
  std::vector<float> a(4 * pixels), b(4 * pixels), la(pixels), lb(pixels);
  for (CellInterpolation interpolation : { CellInterpolation::Faces, CellInterpolation::Native })
  {
    RenderOptions o = Options(TraversalMode::EME);
    o.Interpolation = interpolation;
    MERAY_CHECK(cr.Render.Render(view, o, a.data(), la.data()));
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().MissingRays == 0);
    o.Mode = TraversalMode::ME;
    o.NumberOfThreads = 2;
    MERAY_CHECK(cr.Render.Render(view, o, b.data(), lb.data()));
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().LostRays == 0);
    MERAY_CHECK(cr.Render.GetLastFrameStatistics().MissingRays == 0);
    double rgbaDiff = 0.0, lengthDiff = 0.0, chordDiff = 0.0;
    int covered = 0, expectedCovered = 0;
    for (std::size_t k = 0; k < pixels; ++k)
    {
      // The pixel's ray in data coordinates and its chord through the box.
      const double u = view.X0 + (k % 64 + 0.5) * view.DX, v = view.Y0 + (k / 64 + 0.5) * view.DY;
      const double* m = view.DataToView;
      const double norm = std::sqrt(u * u + v * v + 1.0);
      double p[3], d[3];
      for (int ax = 0; ax < 3; ++ax)
      {
        p[ax] = -(m[ax] * m[3] + m[4 + ax] * m[7] + m[8 + ax] * m[11]);
        d[ax] = (m[ax] * u + m[4 + ax] * v + m[8 + ax]) / norm;
      }
      const double lo[3] = { 0, 0, 0 }, hi[3] = { 5, double(n), double(n) };
      const double chord = BoxChord(lo, hi, p, d);
      expectedCovered += chord > 0 ? 1 : 0;
      chordDiff = std::max(chordDiff, std::fabs(la[k] - chord) / std::max(1.0, chord));
      lengthDiff = std::max(lengthDiff, double(std::fabs(la[k] - lb[k])));
      covered += la[k] > 0 ? 1 : 0;
      for (int ch = 0; ch < 4; ++ch)
      {
        rgbaDiff = std::max(rgbaDiff, double(std::fabs(a[4 * k + ch] - b[4 * k + ch])));
      }
    }
    // ME takes exit depths from its face records, EME from barycentric weights: equal to
    // rounding (float images).
    MERAY_CHECK(rgbaDiff <= 1e-6);
    MERAY_CHECK(lengthDiff <= 1e-5);
    MERAY_CHECK(covered == expectedCovered);
    MERAY_CHECK(chordDiff <= 1e-6); // float path lengths
    std::printf("test07 (%s): %d covered pixels (box: %d), worst relative |length - chord| "
                "%.3g, ME vs EME max |rgba| %.3g, |length| %.3g\n",
      interpolation == CellInterpolation::Faces ? "faces" : "native", covered, expectedCovered,
      chordDiff, rgbaDiff, lengthDiff);
  }
}
} // namespace

// ME's face records (moved from TestRenderer, whose tetrahedral grids have ME's cell records
// instead): a frame creates them, a new view updates them in place and the image equals a
// fresh renderer's; the same view again re-projects nothing.
namespace
{
View FaceCacheView(double yaw)
{
  View view;
  view.Width = view.Height = 32;
  AimAtMixedBox(view, yaw, 0.2, 0.0);
  view.X0 = view.Y0 = -3.5;
  view.DX = view.DY = 7.0 / 32;
  return view;
}
} // namespace

void test16_face_cache_updates()
{
  const int n = 3;
  CellRenderer cr(MixedBox(n, 0.3, 9), ConstantAttenuation(0.0, 30.0, 0.05));
  const RenderOptions options = Options(TraversalMode::ME);
  std::vector<float> a(4 * 32 * 32), b(4 * 32 * 32), c(4 * 32 * 32);
  MERAY_CHECK(cr.Render.Render(FaceCacheView(0.3), options, a.data(), nullptr));
  const std::int64_t cached = cr.Render.GetCachedFaceCount();
  MERAY_CHECK(cached > 0);
  MERAY_CHECK(cr.Render.GetFaceCacheBytes() > 0);
  MERAY_CHECK(cr.Render.Render(FaceCacheView(0.6), options, b.data(), nullptr));
  MERAY_CHECK(cr.Render.GetLastFrameStatistics().UpdatedFaceCache);
  MERAY_CHECK(cr.Render.GetCachedFaceCount() >= cached);
  CellRenderer fresh(MixedBox(n, 0.3, 9), ConstantAttenuation(0.0, 30.0, 0.05));
  MERAY_CHECK(fresh.Render.Render(FaceCacheView(0.6), options, c.data(), nullptr));
  MERAY_CHECK(b == c);
  MERAY_CHECK(cr.Render.Render(FaceCacheView(0.6), options, b.data(), nullptr));
  MERAY_CHECK(!cr.Render.GetLastFrameStatistics().TransformedPoints);
  std::printf("test16: %lld cached faces after the first frame, %lld after the second\n",
    static_cast<long long>(cached), static_cast<long long>(cr.Render.GetCachedFaceCount()));
}

int main()
{
  test05_overlapping_hex_and_tet();
  test06_native_interpolation();
  test07_images_modes_threads();
  test16_face_cache_updates();
  return Finish("TestCellImages");
}
