/**
 * The integrators on single segments with closed forms: constant colour and attenuation,
 * linear attenuation, linear colour, transfer-function kinks, and the thesis update's order.
 */
#include "TestHelpers.h"

#include "Integrator.h"

#include <cmath>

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
}
} // namespace

int main()
{
  test01_constant();
  test02_linear_against_reference();
  test03_kinks_split_exactly();
  test04_thesis_update_order();
  test05_transfer_function_edges();
  return Finish("TestIntegrator");
}
