/**
 * The integrators on single segments with closed forms: constant colour and attenuation,
 * linear attenuation, linear colour, transfer-function kinks, and the thesis update's order;
 * the Reference integrator against the closed forms, every integrator against the Reference,
 * and the pre-integration table's convergence order as its size grows.
 */
#include "TestHelpers.h"

#include "Integrator.h"
#include "PreIntegrationTable.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

using namespace meray;
using namespace meraytest;

namespace
{
// Reference: composite Simpson in long double on a fine grid of the emission-absorption
// integral C = int c(t) tau(t) exp(-int_0^t tau) dt for linear c, tau on [0, L].
void Reference(double length, const double c0[3], double tau0, const double c1[3], double tau1,
  double color[3], double& alpha)
{
  const int n = 200000;
  const long double h = static_cast<long double>(length) / n;
  long double sum[3] = { 0, 0, 0 };
  for (int i = 0; i <= n; ++i)
  {
    const long double t = i * h;
    const long double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    const long double f = t / length;
    const long double tau = tau0 + (tau1 - tau0) * f;
    const long double depth = tau0 * t + 0.5L * (tau1 - tau0) * t * f;
    for (int k = 0; k < 3; ++k)
    {
      const long double c = c0[k] + (c1[k] - c0[k]) * f;
      sum[k] += w * c * tau * std::exp(-depth);
    }
  }
  for (int k = 0; k < 3; ++k)
  {
    color[k] = static_cast<double>(sum[k] * h / 3);
  }
  alpha = 1.0 - std::exp(-0.5 * (tau0 + tau1) * length);
}

void test01_constant()
{
  const double c[3] = { 0.2, 0.5, 1.0 };
  for (double tau : { 0.0, 1e-9, 0.01, 0.7, 3.0, 80.0 })
  {
    for (double length : { 1e-6, 0.1, 1.0, 4.0 })
    {
      double color[3], alpha;
      IntegrateLinearPiece(length, c, tau, c, tau, color, alpha);
      const double expected = 1.0 - std::exp(-tau * length);
      MERAY_CHECK_CLOSE(alpha, expected, 1e-14);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(color[k], c[k] * expected, 1e-12);
      }
    }
  }
}

void test02_linear_against_reference()
{
  const double c0[3] = { 1.0, 0.0, 0.25 }, c1[3] = { 0.0, 1.0, 0.75 };
  const double taus[][2] = { { 0.0, 2.0 }, { 2.0, 0.0 }, { 0.01, 0.05 }, { 5.0, 30.0 },
    { 30.0, 0.5 }, { 1e-4, 0.0 } };
  for (const auto& tau : taus)
  {
    for (double length : { 0.01, 0.3, 1.0, 3.0 })
    {
      double color[3], alpha, refColor[3], refAlpha;
      IntegrateLinearPiece(length, c0, tau[0], c1, tau[1], color, alpha);
      Reference(length, c0, tau[0], c1, tau[1], refColor, refAlpha);
      MERAY_CHECK_CLOSE(alpha, refAlpha, 1e-14);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(color[k], refColor[k], 1e-10);
      }
    }
  }
  // The Gaussian integral itself, across the series / quadrature switch at depth 0.05.
  for (double a : { 0.0, 0.02, 0.049, 0.051, 1.0, 60.0 })
  {
    for (double b : { -0.5 * a, 0.0, 0.01, 2.0 })
    {
      const int n = 400000;
      long double sum = 0;
      for (int i = 0; i <= n; ++i)
      {
        const long double u = static_cast<long double>(i) / n;
        const long double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        sum += w * std::exp(-(a * u + b * u * u));
      }
      MERAY_CHECK_CLOSE(
        GaussianTransmittanceIntegral(a, b), static_cast<double>(sum / (3 * n)), 1e-11);
    }
  }
}

void test03_kinks_split_exactly()
{
  // Opacity peaks at s = 0.5 (a kink), colour changes at 0.25: integrating s from 0 to 1 in
  // one call equals compositing the four linear pieces separately.
  TransferFunction tf;
  tf.SetColor({ 0.0, 0.25, 1.0 }, { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 0.0, 0.5, 1.0 }, { 0.0, 4.0, 0.0 }, true);
  MERAY_CHECK(tf.Build());
  for (bool forward : { true, false })
  {
    const double s0 = forward ? 0.0 : 1.0, s1 = forward ? 1.0 : 0.0;
    const double length = 0.8;
    RayAccumulator whole;
    IntegrateSegment(IntegratorType::Linear, tf, s0, s1, length, whole);
    RayAccumulator pieces;
    const double cuts[] = { s0, forward ? 0.25 : 0.5, forward ? 0.5 : 0.25, s1 };
    for (int k = 0; k < 3; ++k)
    {
      IntegrateSegment(IntegratorType::Linear, tf, cuts[k], cuts[k + 1],
        length * std::fabs(cuts[k + 1] - cuts[k]), pieces);
    }
    MERAY_CHECK_CLOSE(whole.Alpha, pieces.Alpha, 1e-14);
    for (int c = 0; c < 3; ++c)
    {
      MERAY_CHECK_CLOSE(whole.Color[c], pieces.Color[c], 1e-14);
    }
    // Attenuation integral: the triangle's area over the ray, 0.8 * 4 / 2.
    MERAY_CHECK_CLOSE(whole.Alpha, 1.0 - std::exp(-1.6), 1e-14);
  }
}

void test04_thesis_update_order()
{
  // A segment of length L through a fixed scalar gradient (s from 0.3 to 0.3 + L): eqs.
  // (12)-(13) model emission as linear and opacity as additive, so against the exact
  // exponential model their error is O(L^2): halving L divides it by about 4.
  TransferFunction tf;
  tf.SetColor({ 0.0, 1.0 }, { 0.2, 0.4, 1.0, 1.0, 0.6, 0.0 }, true);
  tf.SetAttenuation({ 0.0, 1.0 }, { 0.5, 2.0 }, true);
  MERAY_CHECK(tf.Build());
  double previous = 0.0;
  for (int level = 0; level < 5; ++level)
  {
    const double length = 0.4 / (1 << level);
    RayAccumulator exact, thesis;
    IntegrateSegment(IntegratorType::Linear, tf, 0.3, 0.3 + length, length, exact);
    IntegrateSegment(IntegratorType::Thesis, tf, 0.3, 0.3 + length, length, thesis);
    const double error =
      std::fabs(exact.Alpha - thesis.Alpha) + std::fabs(exact.Color[0] - thesis.Color[0]);
    if (level > 0)
    {
      const double ratio = previous / error;
      std::printf("thesis update: L = %g error %.3e ratio %.3f\n", length, error, ratio);
      if (level >= 2) // asymptotic regime: second order, ratio 4 within +-0.5
      {
        MERAY_CHECK(ratio > 3.5 && ratio < 4.5);
      }
    }
    previous = error;
  }
}

void test05_transfer_function_edges()
{
  TransferFunction tf;
  tf.SetColor({ 0.0, 1.0 }, { 1, 1, 1, 1, 1, 1 }, false);
  tf.SetAttenuation({ 0.0, 1.0 }, { 1.0, 1.0 }, false);
  MERAY_CHECK(tf.Build());
  double rgb[3], tau;
  tf.Evaluate(-0.5, rgb, tau);
  MERAY_CHECK(tau == 0.0 && rgb[0] == 0.0); // no clamping: zero outside
  tf.Evaluate(0.5, rgb, tau);
  MERAY_CHECK(tau == 1.0 && rgb[1] == 1.0);
  TransferFunction bad;
  bad.SetColor({ 0.0, 0.0 }, { 0, 0, 0, 1, 1, 1 }, true);
  bad.SetAttenuation({ 0.0 }, { 1.0 }, true);
  MERAY_CHECK(!bad.Build()); // not increasing
  bad.SetColor({ 0.0 }, { 0, 0, 0 }, true);
  bad.SetAttenuation({ 0.0 }, { -1.0 }, true);
  MERAY_CHECK(!bad.Build()); // negative attenuation
  // Pieces are evaluated with precomputed reciprocal widths, except when one overflows (nodes
  // a denormal apart): then every piece divides, and values stay between the nodes'.
  TransferFunction narrow;
  const double x1 = 0x1p-1070; // 1 / x1 overflows
  narrow.SetColor({ 0.0, x1, 1.0 }, { 0, 0, 0, 1, 1, 1, 0, 0, 0 }, true);
  narrow.SetAttenuation({ 0.0, x1, 1.0 }, { 0.0, 2.0, 0.0 }, true);
  MERAY_CHECK(narrow.Build());
  narrow.Evaluate(x1, rgb, tau);
  MERAY_CHECK(tau == 2.0 && rgb[0] == 1.0);
  narrow.Evaluate(0x1p-1072, rgb, tau);
  MERAY_CHECK_CLOSE(tau, 0.5, 0.0); // exactly a quarter of the way: 2 x 1/4
  narrow.Evaluate(0.5, rgb, tau);
  MERAY_CHECK_CLOSE(tau, 1.0, 1e-15);
  MERAY_CHECK(!narrow.IsTransparentOn(0.0, x1) && narrow.IsTransparentOn(-1.0, 0.0));
}

// Brute force over the transfer function itself (no splitting): composite Simpson in long
// double of C = int c(s(t)) tau(s(t)) exp(-int_0^t tau) dt with s linear from s0 to s1. The
// optical depth is accumulated with the same rule on the same grid. At a kink the integrand's
// derivative jumps: with n = 400000 steps the error is ~1e-11.
void BruteForce(const TransferFunction& tf, double s0, double s1, double length, double rgba[4])
{
  const int n = 400000;
  const long double h = static_cast<long double>(length) / n;
  long double depth = 0, sum[3] = { 0, 0, 0 };
  double cPrev[3], tauPrev;
  tf.Evaluate(s0, cPrev, tauPrev);
  for (int i = 0; i + 2 <= n; i += 2)
  {
    double c[3][3], tau[3];
    for (int k = 0; k < 3; ++k)
    {
      const double s = s0 + (s1 - s0) * (static_cast<double>(i + k) / n);
      tf.Evaluate(s, c[k], tau[k]);
    }
    // Depth at the mid and end node by Simpson-consistent quadratic interpolation.
    const long double dMid = depth + h * (5 * tau[0] + 8 * tau[1] - tau[2]) / 12;
    const long double dEnd = depth + h * (tau[0] + 4 * tau[1] + tau[2]) / 3;
    const long double d[3] = { depth, dMid, dEnd };
    for (int ch = 0; ch < 3; ++ch)
    {
      sum[ch] += h / 3 *
        (c[0][ch] * tau[0] * std::exp(-d[0]) + 4 * c[1][ch] * tau[1] * std::exp(-d[1]) +
          c[2][ch] * tau[2] * std::exp(-d[2]));
    }
    depth = dEnd;
  }
  for (int ch = 0; ch < 3; ++ch)
  {
    rgba[ch] = static_cast<double>(sum[ch]);
  }
  rgba[3] = static_cast<double>(1 - std::exp(-depth));
}

void test06_reference_against_closed_forms()
{
  // The Reference piece's quadrature against the closed forms (requirement: 1e-7; checked at
  // 1e-12, absolute near zero).
  const double c0[3] = { 0.9, 0.3, 0.0 }, c1[3] = { 0.1, 0.6, 1.0 };
  for (double length : { 1e-5, 0.05, 1.0, 7.0 })
  {
    for (double tau : { 0.0, 1e-8, 0.3, 2.0, 60.0 })
    {
      // Constant colour and attenuation: C = c (1 - exp(-tau L)).
      double color[3], alpha;
      IntegrateReferencePiece(length, c0, tau, c0, tau, color, alpha);
      const double expected = -std::expm1(-tau * length);
      MERAY_CHECK_CLOSE(alpha, expected, 1e-15);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(color[k], c0[k] * expected, 1e-12);
      }
      // Linear colour, constant attenuation x = tau L:
      // C = c0 (1 - e^-x) + (c1 - c0) ((1 - e^-x) / x - e^-x).
      IntegrateReferencePiece(length, c0, tau, c1, tau, color, alpha);
      const double x = tau * length;
      for (int k = 0; k < 3; ++k)
      {
        const double ramp = x > 1e-6 ? -std::expm1(-x) / x - std::exp(-x) : 0.5 * x;
        MERAY_CHECK_CLOSE(color[k], c0[k] * expected + (c1[k] - c0[k]) * ramp, 1e-12);
      }
      // Linear attenuation, constant colour: C = c alpha, alpha = 1 - exp(-(tau0 + tau1) L / 2).
      IntegrateReferencePiece(length, c1, tau, c1, 3.0 * tau + 0.5, color, alpha);
      const double linearAlpha = -std::expm1(-(2.0 * tau + 0.25) * length);
      MERAY_CHECK_CLOSE(alpha, linearAlpha, 1e-15);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(color[k], c1[k] * linearAlpha, 1e-12);
      }
      // Linear colour and attenuation: the Gaussian closed form of IntegrateLinearPiece.
      double closed[3], closedAlpha;
      IntegrateReferencePiece(length, c0, tau, c1, 0.5 * tau + 1.0, color, alpha);
      IntegrateLinearPiece(length, c0, tau, c1, 0.5 * tau + 1.0, closed, closedAlpha);
      MERAY_CHECK_CLOSE(alpha, closedAlpha, 1e-14);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(color[k], closed[k], 1e-11);
      }
    }
  }
}

// A transfer function with kinks: colour nodes at 0, 0.25, 1, attenuation peaking at 0.5.
TransferFunction KinkedFunction()
{
  TransferFunction tf;
  tf.SetColor({ 0.0, 0.25, 1.0 }, { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 0.0, 0.5, 1.0 }, { 0.2, 4.0, 0.5 }, true);
  tf.Build();
  return tf;
}

void test07_integrators_against_reference()
{
  // Single segments through KinkedFunction() and the brute force over the transfer function.
  // Stated tolerances (absolute per channel): Reference 1e-9 (brute force's own error ~1e-11),
  // Linear 1e-9 (exact closed form), PreIntegrated with a 1024^2 table 2e-6 (bilinear,
  // O(1/N^2)), and the non-splitting ones on segments inside one linear piece: Homogeneous
  // exact for a constant scalar (cell scalars, 1e-12).
  const TransferFunction tf = KinkedFunction();
  PreIntegrationTable table;
  MERAY_CHECK(table.Build(1024));
  struct Case
  {
    double S0, S1, Length;
  };
  const Case cases[] = {
    { 0.6, 0.6, 0.7 },   // constant scalar: constant colour and attenuation
    { 0.6, 0.9, 0.7 },   // linear attenuation and colour inside one piece
    { 0.3, 0.45, 2.0 },  // linear colour, linear attenuation
    { 0.0, 1.0, 0.8 },   // across every kink
    { 1.0, 0.1, 1.5 },   // across the kinks backwards
    { 0.45, 0.55, 3.0 }, // straddling the attenuation peak only
  };
  for (const Case& c : cases)
  {
    double expected[4];
    BruteForce(tf, c.S0, c.S1, c.Length, expected);
    const struct
    {
      IntegratorType Type;
      double Tolerance;
    } exact[] = { { IntegratorType::Reference, 1e-9 }, { IntegratorType::Linear, 1e-9 },
      { IntegratorType::PreIntegrated, 2e-6 } };
    for (const auto& e : exact)
    {
      RayAccumulator acc;
      IntegrateSegment(e.Type, tf, c.S0, c.S1, c.Length, acc, &table);
      MERAY_CHECK_CLOSE(acc.Alpha, expected[3], e.Tolerance);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(acc.Color[k], expected[k], e.Tolerance);
      }
    }
    if (c.S0 == c.S1)
    {
      ScalarSample sample;
      SampleTransferFunction(tf, c.S0, -1, sample);
      RayAccumulator acc;
      IntegrateSamples(IntegratorType::Homogeneous, tf, sample, sample, c.Length, acc);
      MERAY_CHECK_CLOSE(acc.Alpha, expected[3], 1e-12);
      for (int k = 0; k < 3; ++k)
      {
        MERAY_CHECK_CLOSE(acc.Color[k], expected[k], 1e-12);
      }
    }
  }
}

void test08_homogeneous_order()
{
  // Point scalars: the midpoint's constant colour and attenuation make an O(L^3) error per
  // segment against the Reference (halving L divides it by 8, within +-1.2 once asymptotic).
  const TransferFunction tf = KinkedFunction();
  double previous = 0.0;
  for (int level = 0; level < 8; ++level)
  {
    const double length = 0.8 / (1 << level);
    const double s0 = 0.55, s1 = 0.55 + 0.5 * length;
    RayAccumulator reference, homogeneous;
    IntegrateSegment(IntegratorType::Reference, tf, s0, s1, length, reference);
    IntegrateSegment(IntegratorType::Homogeneous, tf, s0, s1, length, homogeneous);
    double error = std::fabs(reference.Alpha - homogeneous.Alpha);
    for (int k = 0; k < 3; ++k)
    {
      error = std::max(error, std::fabs(reference.Color[k] - homogeneous.Color[k]));
    }
    if (level > 0)
    {
      const double ratio = previous / error;
      std::printf("homogeneous: L = %g error %.3e ratio %.3f\n", length, error, ratio);
      if (level >= 4)
      {
        MERAY_CHECK(ratio > 6.8 && ratio < 9.2);
      }
    }
    previous = error;
  }
}

void test09_preintegration_table_order()
{
  // F looked up in an N x N table against the series/quadrature F, at depths off the grid
  // nodes in [0, 8]: bilinear interpolation, so the largest error falls as 1/N^2 (ratio 4 per
  // doubling, within +-0.6). The table is also checked on a few exact nodes (1e-15).
  double previous = 0.0;
  for (int size : { 16, 32, 64, 128, 256 })
  {
    PreIntegrationTable table;
    MERAY_CHECK(table.Build(size));
    MERAY_CHECK(table.GetSize() == size);
    MERAY_CHECK(table.GetBytes() >= sizeof(double) * size * size);
    double error = 0.0;
    for (int i = 0; i <= 200; ++i)
    {
      for (int j = 0; j <= 200; ++j)
      {
        const double x0 = 8.0 * (i + 0.37) / 200.5, x1 = 8.0 * (j + 0.61) / 200.5;
        error = std::max(error,
          std::fabs(table.Lookup(x0, x1) - GaussianTransmittanceIntegral(x0, 0.5 * (x1 - x0))));
      }
    }
    // Node (i0, i1) = (1, 2): gamma = 1 / (N - 1), 2 / (N - 1).
    const double g0 = 1.0 / (size - 1), g1 = 2.0 / (size - 1);
    const double n0 = g0 / (1.0 - g0), n1 = g1 / (1.0 - g1);
    MERAY_CHECK_CLOSE(
      table.Lookup(n0, n1), GaussianTransmittanceIntegral(n0, 0.5 * (n1 - n0)), 1e-13);
    if (previous > 0.0)
    {
      const double ratio = previous / error;
      std::printf(
        "pre-integration table %d^2: max |F error| %.3e ratio %.3f\n", size, error, ratio);
      MERAY_CHECK(ratio > 3.4 && ratio < 4.6);
    }
    previous = error;
  }
  PreIntegrationTable bad;
  MERAY_CHECK(!bad.Build(1));
  MERAY_CHECK(bad.GetSize() == 0);
}
} // namespace

void test10_overflowing_and_thick_pieces()
{
  // Regression (review): an infinite optical depth made the table index NaN -> INT_MIN (a
  // read 16 GB away), and inf - inf made an overflowing piece transparent.
  PreIntegrationTable table;
  MERAY_CHECK(table.Build(128));
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double x : { inf, nan, 1e308, -1.0 })
  {
    const double f = table.Lookup(x, 1.0), g = table.Lookup(1.0, x);
    MERAY_CHECK(f >= 0.0 && f <= 1.0 && g >= 0.0 && g <= 1.0);
  }
  const double c0[3] = { 1.0, 0.5, 0.25 }, c1[3] = { 0.0, 0.0, 1.0 };
  double color[3], alpha;
  IntegrateLinearPiece(1.0, c0, 1e308, c1, 1e308, color, alpha);
  MERAY_CHECK_CLOSE(alpha, 1.0, 0.0);
  MERAY_CHECK_CLOSE(color[0], 1.0, 0.0);
  IntegratePreIntegratedPiece(table, 1.0, c0, inf, c1, 2.0, color, alpha);
  MERAY_CHECK_CLOSE(alpha, 1.0, 0.0);
  MERAY_CHECK(std::isfinite(color[0]) && std::isfinite(color[2]));
  // A thick piece (opacity ramping from 0 to depth 500): the table's F is worst there
  // (~0.03 at 128^2); the pre-integrated piece now matches the exact linear one.
  double exact[3], exactAlpha;
  IntegrateLinearPiece(1.0, c0, 0.0, c1, 500.0, exact, exactAlpha);
  IntegratePreIntegratedPiece(table, 1.0, c0, 0.0, c1, 500.0, color, alpha);
  for (int k = 0; k < 3; ++k)
  {
    MERAY_CHECK_CLOSE(color[k], exact[k], 1e-9);
  }
  MERAY_CHECK_CLOSE(alpha, exactAlpha, 1e-12);
}

void test11_thin_series()
{
  // ThinTransmittanceIntegral against the series/quadrature F below ThinDepth, where its stated
  // bound is depth^5 / 120 (checked with 1e-15 of slack), in both directions of the slope and
  // at its ends: one depth zero, the depth at the limit.
  double worst = 0.0;
  for (int i = 0; i <= 60; ++i)
  {
    for (int j = 0; j <= 60; ++j)
    {
      const double x0 = 2.0 * ThinDepth * i / 60.0, x1 = 2.0 * ThinDepth * j / 60.0;
      const double depth = 0.5 * (x0 + x1);
      if (!(depth < ThinDepth))
      {
        continue;
      }
      // Simpson in long double: its error (~h^4 depth / 180) is far below the bound.
      const int n = 2000;
      long double sum = 0;
      for (int k = 0; k <= n; ++k)
      {
        const long double u = static_cast<long double>(k) / n;
        const long double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
        sum += w * std::exp(-(x0 * u + 0.5L * (x1 - x0) * u * u));
      }
      const double exact = static_cast<double>(sum / (3 * n));
      const double error = std::fabs(ThinTransmittanceIntegral(x0, x1) - exact);
      MERAY_CHECK(error <= std::pow(depth, 5) / 120.0 + 1e-15);
      worst = std::max(worst, error);
    }
  }
  MERAY_CHECK_CLOSE(ThinTransmittanceIntegral(0.0, 0.0), 1.0, 0.0);
  std::printf("thin series: max |F error| %.3e below depth %.3g\n", worst, ThinDepth);
}

// A walk's chain of segments integrated as IntegrateLinearScalar does (regrouped where that
// applies) and composited one by one with IntegrateSamples; `jumps` moves the scalar between
// some segments without integrating (zero-length cells).
void Chain(IntegratorType type, const TransferFunction& tf, const PreIntegrationTable* table,
  double length, bool jumps, RayAccumulator& regrouped, RayAccumulator& composited, int& pieces)
{
  ScalarSample a, b;
  SampleTransferFunction(tf, 0.0, -1, a);
  b = a;
  pieces = 0;
  std::uint32_t seed = 12345;
  auto next = [&seed]()
  {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) / 16777216.0;
  };
  double s = 0.0;
  for (int k = 0; k < 400; ++k)
  {
    s = std::min(1.0, std::max(0.0, s + 0.04 * (next() - 0.45)));
    if (jumps && k % 7 == 3)
    {
      SampleTransferFunction(tf, s, a.Interval, a);
      SampleTransferFunction(tf, s, b.Interval, b);
      continue;
    }
    const double piece = length * (0.2 + next());
    ScalarSample end;
    SampleAttenuation(tf, s, a.Interval, end); // as IntegrateLinearScalar: no colour
    if (IntegrateRegrouped(type, tf, a, end, piece, regrouped, table))
    {
      ++pieces;
    }
    else
    {
      IntegrateSamples(type, tf, a, end, piece, regrouped, table);
    }
    a = end;
    SampleTransferFunction(tf, s, b.Interval, end);
    IntegrateSamples(type, tf, b, end, piece, composited, table);
    b = end;
  }
  ClosePiece(regrouped);
}

void test12_regrouped_by_parts()
{
  // Integration by parts over each transfer-function piece is an identity: the regrouped walk
  // gives the composited one's alpha bit for bit (the same per-step update) and its colour to
  // round-off, across piece changes, jumps of the scalar and thick segments. PreIntegrated's
  // thin segments take F from the series, so its colour is Linear's within the series' bound
  // where all are thin, within the table's error otherwise; regrouped or not, the same F.
  TransferFunction tf;
  tf.SetColor({ 0.0, 0.3, 0.6, 1.0 }, { 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0 }, true);
  tf.SetAttenuation({ 0.0, 0.45, 1.0 }, { 0.0, 6.0, 1.0 }, true);
  MERAY_CHECK(tf.Build());
  PreIntegrationTable table;
  MERAY_CHECK(table.Build(128));
  for (double length : { 0.001, 0.01, 0.2 })
  {
    for (bool jumps : { false, true })
    {
      RayAccumulator regrouped, composited;
      int pieces = 0;
      Chain(IntegratorType::Linear, tf, nullptr, length, jumps, regrouped, composited, pieces);
      MERAY_CHECK(pieces > 200);
      MERAY_CHECK(regrouped.Alpha == composited.Alpha);
      for (int c = 0; c < 3; ++c)
      {
        MERAY_CHECK_CLOSE(regrouped.Color[c], composited.Color[c], 1e-13);
      }
      RayAccumulator pre, preComposited;
      Chain(IntegratorType::PreIntegrated, tf, &table, length, jumps, pre, preComposited, pieces);
      MERAY_CHECK(pre.Alpha == preComposited.Alpha);
      for (int c = 0; c < 3; ++c)
      {
        // Against the exact Linear chain: the series' bound where all segments are thin, the
        // table's error (~1e-5 of the colour range per ray here) otherwise.
        MERAY_CHECK_CLOSE(pre.Color[c], regrouped.Color[c], length < 0.005 ? 1e-8 : 1e-4);
        MERAY_CHECK_CLOSE(pre.Color[c], preComposited.Color[c], 1e-13);
      }
    }
  }
  // Other integrators are not regrouped.
  ScalarSample a, b;
  SampleTransferFunction(tf, 0.5, -1, a);
  SampleTransferFunction(tf, 0.52, a.Interval, b);
  RayAccumulator acc;
  MERAY_CHECK(!IntegrateRegrouped(IntegratorType::Thesis, tf, a, b, 0.1, acc, &table));
  MERAY_CHECK(!IntegrateRegrouped(IntegratorType::PreIntegrated, tf, a, b, 0.1, acc, nullptr));
  MERAY_CHECK(!IntegrateRegrouped(IntegratorType::Linear, tf, a, b, 0.0, acc, nullptr));
  MERAY_CHECK(acc.Piece < 0 && acc.Alpha == 0.0);
}

int main()
{
  test01_constant();
  test02_linear_against_reference();
  test03_kinks_split_exactly();
  test04_thesis_update_order();
  test05_transfer_function_edges();
  test06_reference_against_closed_forms();
  test07_integrators_against_reference();
  test08_homogeneous_order();
  test09_preintegration_table_order();
  test10_overflowing_and_thick_pieces();
  test11_thin_series();
  test12_regrouped_by_parts();
  return Finish("TestIntegrator");
}
