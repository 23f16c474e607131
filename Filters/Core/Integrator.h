/**
 * @file Integrator.h
 * @brief Emission-absorption integration of one ray segment, front to back.
 *
 * Both integrators take a segment of length L along which the scalar varies linearly from s0
 * to s1, look colour and attenuation up in a TransferFunction and update a premultiplied
 * RGBA accumulator.
 *
 * - Linear: splits the segment at every transfer-function breakpoint it crosses; on each
 *   piece colour c and attenuation tau are linear along the ray and the piece is integrated
 *   exactly: alpha = 1 - exp(-L (tau0 + tau1) / 2) and, integrating by parts,
 *   C = c0 - c1 T(L) + (c1 - c0) F with F = (1/L) int_0^L T(t) dt (a Gaussian integral,
 *   evaluated by series or Gauss-Legendre to ~1e-12). This is the model of VTK's
 *   vtkUnstructuredGridLinearRayIntegrator, without its skipped opacity breakpoints.
 * - Thesis: Pina 2005 eqs. (12)-(13), with opacity accumulated additively (O += (o0+o1)L/2)
 *   and colour C += (1-O) (e0+e1)L/2 - (L^2/24)(3 e0 o0 + 5 e1 o0 + e0 o1 + 3 e1 o1), where
 *   e = colour * attenuation is the emission density. Endpoint values only, no splitting.
 * - PreIntegrated: partial pre-integration (Moreland & Angel 2004): the same optical model and
 *   splitting as Linear, with F looked up (bilinearly) in a transfer-function-independent table
 *   over the front and back optical depths (PreIntegrationTable.h); error O(1/N^2) for an
 *   N x N table; pieces thicker than optical depth 4 take the exact integral.
 * - Homogeneous: colour and attenuation taken constant on the segment, at the scalar of its
 *   midpoint: alpha = 1 - exp(-tau L), C = c alpha. Exact for cell scalars (constant per
 *   cell), an O(L^2)-per-segment approximation for point scalars. No splitting.
 * - Reference: for measurement. Splits at the breakpoints like Linear, then integrates each
 *   piece by adaptive Gauss-Kronrod (7-15) quadrature in long double to ~1e-13 absolute per
 *   channel, with the optical depth and alpha in closed form. Slow.
 */
#ifndef meray_Integrator_h
#define meray_Integrator_h

#include "PreIntegrationTable.h"
#include "TransferFunction.h"

#include <cmath>

namespace meray
{

enum class IntegratorType
{
  Linear = 0,
  Thesis = 1,
  PreIntegrated = 2,
  Homogeneous = 3,
  Reference = 4
};

/// Premultiplied colour and opacity accumulated along a ray.
struct RayAccumulator
{
  double Color[3] = { 0.0, 0.0, 0.0 };
  double Alpha = 0.0;
};

/// F(A, B) = int_0^1 exp(-A u - B u^2) du for A >= 0, A + 2B >= 0, by composite Gauss-Legendre
/// (used beyond the series' range; exposed for tests).
double GaussianTransmittanceQuadrature(double a, double b);

/// F(A, B) = int_0^1 exp(-A u - B u^2) du for A >= 0, A + 2B >= 0, to ~1e-12.
inline double GaussianTransmittanceIntegral(double a, double b)
{
  const double depth = a + b; // optical depth of the whole piece
  if (depth > 0.05)
  {
    return GaussianTransmittanceQuadrature(a, b);
  }
  // exp(-phi) = sum (-phi)^k / k! with phi = a u + b u^2; the moments m_k = int_0^1 phi^k du
  // are polynomials in a and b. Truncation error < depth^6 / 720 < 2e-11 (depth^4 / 24 < 3e-12
  // when only three terms are kept, below depth 0.003).
  const double a2 = a * a, b2 = b * b, ab = a * b;
  const double m1 = a * 0.5 + b * (1.0 / 3.0);
  const double m2 = a2 * (1.0 / 3.0) + ab * 0.5 + b2 * 0.2;
  const double m3 = a2 * a * 0.25 + a2 * b * 0.6 + a * b2 * 0.5 + b2 * b * (1.0 / 7.0);
  if (depth < 0.003)
  {
    return 1.0 - m1 + m2 * 0.5 - m3 * (1.0 / 6.0);
  }
  const double m4 = a2 * a2 * 0.2 + a2 * ab * (2.0 / 3.0) + a2 * b2 * (6.0 / 7.0) + ab * b2 * 0.5 +
    b2 * b2 * (1.0 / 9.0);
  const double m5 = a2 * a2 * a * (1.0 / 6.0) + a2 * a2 * b * (5.0 / 7.0) + a2 * a * b2 * 1.25 +
    a2 * b2 * b * (10.0 / 9.0) + a * b2 * b2 * 0.5 + b2 * b2 * b * (1.0 / 11.0);
  return 1.0 - m1 + m2 * 0.5 - m3 * (1.0 / 6.0) + m4 * (1.0 / 24.0) - m5 * (1.0 / 120.0);
}

/// exp(-x) for 0 <= x: a Taylor polynomial below 0.05 (error < x^8 / 40320 < 1e-15), the
/// library's exp above. Most segments of a fine mesh are optically thin.
inline double ExpNegative(double x)
{
  if (x < 0.05)
  {
    return 1.0 -
      x *
      (1.0 -
        x *
          (0.5 -
            x *
              (1.0 / 6.0 -
                x * (1.0 / 24.0 - x * (1.0 / 120.0 - x * (1.0 / 720.0 - x * (1.0 / 5040.0)))))));
  }
  return std::exp(-x);
}

/// Integrates a linear piece with end colours/attenuations exactly; returns the piece's own
/// premultiplied colour and alpha (to be composited by the caller).
inline void IntegrateLinearPiece(double length, const double c0[3], double tau0, const double c1[3],
  double tau1, double color[3], double& alpha)
{
  const double a = tau0 * length;
  const double b = 0.5 * (tau1 - tau0) * length;
  if (!(a + b < 1e300) && (a > 1e300 || tau1 * length > 1e300))
  {
    // An overflowing optical depth (inf - inf is NaN): opaque at once, the front colour.
    color[0] = c0[0];
    color[1] = c0[1];
    color[2] = c0[2];
    alpha = 1.0;
    return;
  }
  if (!(a + b > 0.0))
  {
    color[0] = color[1] = color[2] = 0.0;
    alpha = 0.0;
    return;
  }
  const double transmittance = ExpNegative(a + b);
  alpha = 1.0 - transmittance;
  const double f = GaussianTransmittanceIntegral(a, b);
  for (int k = 0; k < 3; ++k)
  {
    // int_0^L c tau T dt = c0 - c1 T(L) + (c1 - c0) F, clamped against round-off.
    const double c = c0[k] - c1[k] * transmittance + (c1[k] - c0[k]) * f;
    color[k] = c > 0.0 ? c : 0.0;
  }
}

/// The Reference piece: colour and attenuation linear along the piece, the colour integral
/// by adaptive Gauss-Kronrod quadrature in long double (absolute error ~1e-13 per channel).
void IntegrateReferencePiece(double length, const double c0[3], double tau0, const double c1[3],
  double tau1, double color[3], double& alpha);

/// The PreIntegrated piece: IntegrateLinearPiece with F looked up in `table`.
inline void IntegratePreIntegratedPiece(const PreIntegrationTable& table, double length,
  const double c0[3], double tau0, const double c1[3], double tau1, double color[3], double& alpha)
{
  const double x0 = tau0 * length, x1 = tau1 * length;
  if (!(x0 + x1 > 0.0))
  {
    color[0] = color[1] = color[2] = 0.0;
    alpha = 0.0;
    return;
  }
  const double transmittance = ExpNegative(0.5 * (x0 + x1));
  alpha = 1.0 - transmittance;
  // The table's F behaves like sqrt(1 - gamma) towards infinite depth, where bilinear
  // interpolation is poor (an error of ~0.03 in F at depth 500 with 128^2): thick pieces, whose
  // exp() dominates the cost anyway, take the exact integral.
  // (A NaN depth is not <= 4 either: it takes the integral, whose result is NaN, not a read
  // outside the table.)
  const double f = x0 <= 4.0 && x1 <= 4.0 ? table.LookupModerate(x0, x1)
                                          : GaussianTransmittanceIntegral(x0, 0.5 * (x1 - x0));
  for (int k = 0; k < 3; ++k)
  {
    const double c = c0[k] - c1[k] * transmittance + (c1[k] - c0[k]) * f;
    color[k] = c > 0.0 ? c : 0.0;
  }
}

/// Integrates a segment from scalar s0 to s1 over `length` into `acc`. PreIntegrated needs
/// `table` (without one it integrates as Linear).
void IntegrateSegment(IntegratorType type, const TransferFunction& tf, double s0, double s1,
  double length, RayAccumulator& acc, const PreIntegrationTable* table = nullptr);

/// A transfer-function lookup kept along a ray, so each scalar is looked up once.
struct ScalarSample
{
  double S = 0.0;
  int Interval = -1;
  double Rgb[3] = { 0.0, 0.0, 0.0 };
  double Tau = 0.0;
};

inline void SampleTransferFunction(
  const TransferFunction& tf, double s, int hint, ScalarSample& out)
{
  out.S = s;
  out.Interval = tf.FindInterval(s, hint);
  tf.EvaluateOn(out.Interval, s, out.Rgb, out.Tau);
}

inline void Composite(RayAccumulator& acc, const double color[3], double alpha)
{
  const double transparency = 1.0 - acc.Alpha;
  acc.Color[0] += transparency * color[0];
  acc.Color[1] += transparency * color[1];
  acc.Color[2] += transparency * color[2];
  acc.Alpha += transparency * alpha;
}

/// IntegrateSegment between two samples: one exact piece when both lie on the same linear
/// piece of the transfer function (the common case), otherwise split at the breakpoints.
inline void IntegrateSamples(IntegratorType type, const TransferFunction& tf,
  const ScalarSample& from, const ScalarSample& to, double length, RayAccumulator& acc,
  const PreIntegrationTable* table = nullptr)
{
  if (type == IntegratorType::Linear && from.Interval == to.Interval && length > 0.0)
  {
    double color[3], alpha;
    IntegrateLinearPiece(length, from.Rgb, from.Tau, to.Rgb, to.Tau, color, alpha);
    Composite(acc, color, alpha);
    return;
  }
  if (type == IntegratorType::PreIntegrated && table && from.Interval == to.Interval &&
    length > 0.0)
  {
    double color[3], alpha;
    IntegratePreIntegratedPiece(*table, length, from.Rgb, from.Tau, to.Rgb, to.Tau, color, alpha);
    Composite(acc, color, alpha);
    return;
  }
  if (type == IntegratorType::Homogeneous && from.S == to.S && length > 0.0)
  {
    // Cell scalars: the sample already holds the cell's colour and attenuation.
    const double alpha = 1.0 - ExpNegative(from.Tau * length);
    const double color[3] = { from.Rgb[0] * alpha, from.Rgb[1] * alpha, from.Rgb[2] * alpha };
    Composite(acc, color, alpha);
    return;
  }
  IntegrateSegment(type, tf, from.S, to.S, length, acc, table);
}

} // namespace meray

#endif
