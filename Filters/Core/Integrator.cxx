#include "Integrator.h"

#include <algorithm>
#include <cmath>

namespace meray
{

namespace
{
// QUADPACK's 15-point Kronrod rule and its embedded 7-point Gauss rule on [-1, 1].
constexpr long double KronrodNodes[8] = { 0.991455371120812639206854697526329L,
  0.949107912342758524526189684047851L, 0.864864423359769072789712788640926L,
  0.741531185599394439863864773280788L, 0.586087235467691130294144845693013L,
  0.405845151377397166906606412076961L, 0.207784955007898467600689403773245L, 0.0L };
constexpr long double KronrodWeights[8] = { 0.022935322010529224963732008058970L,
  0.063092092629978553290700663189204L, 0.104790010322250183839876322541518L,
  0.140653259715525918745189590510238L, 0.169004726639267902826583426598550L,
  0.190350578064785409913256402421014L, 0.204432940075298892414161999234649L,
  0.209482141084727828012999174891714L };
// Gauss weights of the nodes KronrodNodes[1], [3], [5], [7].
constexpr long double GaussWeights[4] = { 0.129484966168869693270611432679082L,
  0.279705391489276667901467771423780L, 0.381830050505118944950369775488975L,
  0.417959183673469387755102040816327L };

// The Reference piece's integrand on u in [0, 1]: L c(u) tau(u) exp(-(a u + b u^2)).
struct ReferenceIntegrand
{
  long double Length, C0[3], DC[3], Tau0, DTau, A, B;
  void operator()(long double u, long double out[3]) const
  {
    const long double weight =
      this->Length * (this->Tau0 + this->DTau * u) * std::exp(-(this->A * u + this->B * u * u));
    for (int k = 0; k < 3; ++k)
    {
      out[k] = weight * (this->C0[k] + this->DC[k] * u);
    }
  }
};

// Adaptive Gauss-Kronrod on [lo, hi]: bisects until |K15 - G7| <= tolerance on every channel.
void AdaptiveKronrod(const ReferenceIntegrand& f, long double lo, long double hi,
  long double tolerance, int depth, long double sum[3])
{
  const long double mid = 0.5L * (lo + hi), half = 0.5L * (hi - lo);
  long double kronrod[3] = { 0, 0, 0 }, gauss[3] = { 0, 0, 0 }, v[3], w[3];
  f(mid, v);
  for (int c = 0; c < 3; ++c)
  {
    kronrod[c] = KronrodWeights[7] * v[c];
    gauss[c] = GaussWeights[3] * v[c];
  }
  for (int k = 0; k < 7; ++k)
  {
    f(mid - half * KronrodNodes[k], v);
    f(mid + half * KronrodNodes[k], w);
    for (int c = 0; c < 3; ++c)
    {
      kronrod[c] += KronrodWeights[k] * (v[c] + w[c]);
      if (k % 2 == 1)
      {
        gauss[c] += GaussWeights[k / 2] * (v[c] + w[c]);
      }
    }
  }
  long double error = 0.0L;
  for (int c = 0; c < 3; ++c)
  {
    kronrod[c] *= half;
    gauss[c] *= half;
    error = std::max(error, std::fabs(kronrod[c] - gauss[c]));
  }
  if (error <= tolerance || depth >= 40)
  {
    for (int c = 0; c < 3; ++c)
    {
      sum[c] += kronrod[c];
    }
    return;
  }
  AdaptiveKronrod(f, lo, mid, 0.5L * tolerance, depth + 1, sum);
  AdaptiveKronrod(f, mid, hi, 0.5L * tolerance, depth + 1, sum);
}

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

// One linear piece with the integrator `type` (Linear, PreIntegrated or Reference).
void IntegratePiece(IntegratorType type, const PreIntegrationTable* table, double length,
  const double c0[3], double tau0, const double c1[3], double tau1, double color[3], double& alpha)
{
  if (type == IntegratorType::Reference)
  {
    IntegrateReferencePiece(length, c0, tau0, c1, tau1, color, alpha);
  }
  else if (type == IntegratorType::PreIntegrated && table)
  {
    IntegratePreIntegratedPiece(*table, length, c0, tau0, c1, tau1, color, alpha);
  }
  else
  {
    IntegrateLinearPiece(length, c0, tau0, c1, tau1, color, alpha);
  }
}

// IntegrateSegment's split of a segment from scalar s0 to s1 (s0 != s1) at the breakpoints
// strictly between them, in ray order: part(fromS, toS, fraction, interval) for each part, its
// share of the length and its piece (that of its midpoint).
template <class Part>
void ForEachPiece(const TransferFunction& tf, double s0, double s1, Part part)
{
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
    part(fromS, toS, toF - fromF, tf.FindInterval(0.5 * (fromS + toS)));
    fromS = toS;
    fromF = toF;
  }
}

} // namespace

void IntegrateReferencePiece(double length, const double c0[3], double tau0, const double c1[3],
  double tau1, double color[3], double& alpha)
{
  const long double a = static_cast<long double>(tau0) * length;
  const long double b = 0.5L * (static_cast<long double>(tau1) - tau0) * length;
  if (!(a + b > 0.0L))
  {
    color[0] = color[1] = color[2] = 0.0;
    alpha = 0.0;
    return;
  }
  alpha = static_cast<double>(-std::expm1(-(a + b)));
  ReferenceIntegrand f;
  f.Length = length;
  for (int k = 0; k < 3; ++k)
  {
    f.C0[k] = c0[k];
    f.DC[k] = static_cast<long double>(c1[k]) - c0[k];
  }
  f.Tau0 = tau0;
  f.DTau = static_cast<long double>(tau1) - tau0;
  f.A = a;
  f.B = b;
  long double sum[3] = { 0, 0, 0 };
  // Beyond an optical depth of 45 the remaining emission is below exp(-45) ~ 3e-20 of the
  // colour scale: integrate up to there (the integrand is concentrated near the front).
  long double upper = 1.0L;
  if (a + b > 45.0L)
  {
    // The first root of a u + b u^2 = 45, in the cancellation-free form.
    upper = std::min(1.0L, 90.0L / (a + std::sqrt(std::max(0.0L, a * a + 180.0L * b))));
  }
  AdaptiveKronrod(f, 0.0L, upper, 1e-14L, 0, sum);
  for (int k = 0; k < 3; ++k)
  {
    color[k] = sum[k] > 0.0L ? static_cast<double>(sum[k]) : 0.0;
  }
}

void IntegrateSegment(IntegratorType type, const TransferFunction& tf, double s0, double s1,
  double length, RayAccumulator& acc, const PreIntegrationTable* table)
{
  if (!(length > 0.0))
  {
    return;
  }
  ClosePiece(acc); // the Thesis piece changes acc itself
  double c0[3], c1[3], tau0, tau1;
  if (type == IntegratorType::Thesis)
  {
    // The thesis' update uses the transfer function's values at the two ends only.
    tf.Evaluate(s0, c0, tau0);
    tf.Evaluate(s1, c1, tau1);
    IntegrateThesisPiece(length, c0, tau0, c1, tau1, acc);
    return;
  }
  if (type == IntegratorType::Homogeneous)
  {
    // Constant colour and attenuation: those at the segment's midpoint scalar.
    tf.Evaluate(0.5 * (s0 + s1), c0, tau0);
    const double alpha = 1.0 - ExpNegative(tau0 * length);
    const double color[3] = { c0[0] * alpha, c0[1] * alpha, c0[2] * alpha };
    Composite(acc, color, alpha);
    return;
  }
  if (s0 == s1)
  {
    const int interval = tf.FindInterval(s0);
    tf.EvaluateOn(interval, s0, c0, tau0);
    tf.EvaluateOn(interval, s1, c1, tau1);
    double color[3], alpha;
    IntegratePiece(type, table, length, c0, tau0, c1, tau1, color, alpha);
    Composite(acc, color, alpha);
    return;
  }
  // Split at the breakpoints strictly between s0 and s1, walking in ray order.
  ForEachPiece(tf, s0, s1,
    [&](double fromS, double toS, double fraction, int interval)
    {
      tf.EvaluateOn(interval, fromS, c0, tau0);
      tf.EvaluateOn(interval, toS, c1, tau1);
      double color[3], alpha;
      IntegratePiece(type, table, length * fraction, c0, tau0, c1, tau1, color, alpha);
      Composite(acc, color, alpha);
    });
}

void IntegrateCrossingRegrouped(IntegratorType type, const TransferFunction& tf, double s0,
  double s1, double length, RayAccumulator& acc, const PreIntegrationTable* table)
{
  // IntegrateSegment's split, part for part.
  ForEachPiece(tf, s0, s1,
    [&](double fromS, double toS, double fraction, int interval)
    {
      ScalarSample from, to;
      from.S = fromS;
      from.Interval = interval;
      from.Tau = tf.AttenuationOn(interval, fromS, from.W);
      to.S = toS;
      to.Interval = interval;
      to.Tau = tf.AttenuationOn(interval, toS, to.W);
      const double part = length * fraction;
      if (!IntegrateRegrouped(type, tf, from, to, part, acc, table))
      {
        double c0[3], c1[3], tau0, tau1, color[3], alpha;
        tf.EvaluateOn(interval, fromS, c0, tau0);
        tf.EvaluateOn(interval, toS, c1, tau1);
        IntegratePiece(type, table, part, c0, tau0, c1, tau1, color, alpha);
        Composite(acc, color, alpha);
      }
    });
}

} // namespace meray
