#include "Integrator.h"

#include <algorithm>
#include <cmath>

namespace meray
{

namespace
{
// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr double GLNodes[4] = { 0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
  0.9602898564975363 };
constexpr double GLWeights[4] = { 0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
  0.1012285362903763 };
} // namespace

double GaussianTransmittanceQuadrature(double a, double b)
{
  const double depth = a + b;
  // Beyond an optical depth of 40 the integrand is below 4e-18: stop there.
  double upper = 1.0;
  if (depth > 40.0)
  {
    upper = 80.0 / (a + std::sqrt(std::max(0.0, a * a + 160.0 * b)));
  }
  // Composite 8-point Gauss-Legendre, about one unit of optical depth per panel.
  const int panels = std::max(1, static_cast<int>(std::ceil(std::min(depth, 40.0))));
  const double h = upper / panels;
  double sum = 0.0;
  for (int p = 0; p < panels; ++p)
  {
    const double mid = (p + 0.5) * h;
    for (int k = 0; k < 4; ++k)
    {
      for (double side : { -1.0, 1.0 })
      {
        const double u = mid + side * 0.5 * h * GLNodes[k];
        sum += GLWeights[k] * std::exp(-(a * u + b * u * u));
      }
    }
  }
  return sum * 0.5 * h;
}

namespace
{
void IntegrateThesisPiece(double length, const double c0[3], double tau0, const double c1[3],
  double tau1, RayAccumulator& acc)
{
  const double transparency = 1.0 - acc.Alpha;
  for (int k = 0; k < 3; ++k)
  {
    const double e0 = c0[k] * tau0, e1 = c1[k] * tau1;
    const double first = transparency * 0.5 * (e0 + e1) * length;
    const double second =
      (length * length / 24.0) * (3.0 * e0 * tau0 + 5.0 * e1 * tau0 + e0 * tau1 + 3.0 * e1 * tau1);
    acc.Color[k] += std::max(0.0, first - second);
  }
  acc.Alpha = std::min(1.0, acc.Alpha + 0.5 * (tau0 + tau1) * length);
}

} // namespace

void IntegrateSegment(IntegratorType type, const TransferFunction& tf, double s0, double s1,
  double length, RayAccumulator& acc)
{
  if (!(length > 0.0))
  {
    return;
  }
  double c0[3], c1[3], tau0, tau1;
  if (type == IntegratorType::Thesis)
  {
    // The thesis' update uses the transfer function's values at the two ends only.
    tf.Evaluate(s0, c0, tau0);
    tf.Evaluate(s1, c1, tau1);
    IntegrateThesisPiece(length, c0, tau0, c1, tau1, acc);
    return;
  }
  if (s0 == s1)
  {
    const int interval = tf.FindInterval(s0);
    tf.EvaluateOn(interval, s0, c0, tau0);
    tf.EvaluateOn(interval, s1, c1, tau1);
    double color[3], alpha;
    IntegrateLinearPiece(length, c0, tau0, c1, tau1, color, alpha);
    Composite(acc, color, alpha);
    return;
  }
  // Split at the breakpoints strictly between s0 and s1, walking in ray order.
  const std::vector<double>& breaks = tf.GetBreakpoints();
  const bool increasing = s1 > s0;
  const double lo = increasing ? s0 : s1, hi = increasing ? s1 : s0;
  auto first = std::upper_bound(breaks.begin(), breaks.end(), lo);
  auto last = std::lower_bound(breaks.begin(), breaks.end(), hi);
  const std::ptrdiff_t count = last - first;
  double fromS = s0, fromF = 0.0;
  for (std::ptrdiff_t k = 0; k <= count; ++k)
  {
    double toS, toF;
    if (k < count)
    {
      toS = increasing ? first[k] : first[count - 1 - k];
      toF = (toS - s0) / (s1 - s0);
    }
    else
    {
      toS = s1;
      toF = 1.0;
    }
    const int interval = tf.FindInterval(0.5 * (fromS + toS));
    tf.EvaluateOn(interval, fromS, c0, tau0);
    tf.EvaluateOn(interval, toS, c1, tau1);
    double color[3], alpha;
    IntegrateLinearPiece(length * (toF - fromF), c0, tau0, c1, tau1, color, alpha);
    Composite(acc, color, alpha);
    fromS = toS;
    fromF = toF;
  }
}

} // namespace meray
