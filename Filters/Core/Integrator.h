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
 *   N x N table; optically thin pieces (depth < ThinDepth) take F from a series instead, pieces
 *   thicker than optical depth 4 the exact integral (PreIntegratedFactor).
 * - Homogeneous: colour and attenuation taken constant on the segment, at the scalar of its
 *   midpoint: alpha = 1 - exp(-tau L), C = c alpha. Exact for cell scalars (constant per
 *   cell), an O(L^2)-per-segment approximation for point scalars. No splitting.
 * - Reference: for measurement. Splits at the breakpoints like Linear, then integrates each
 *   piece by adaptive Gauss-Kronrod (7-15) quadrature in long double to ~1e-13 absolute per
 *   channel, with the optical depth and alpha in closed form. Slow.
 *
 * A walk integrates Linear and PreIntegrated regrouped by parts (IntegrateRegrouped): per
 * segment only the optical depth, its transmittance and F; the colour once per
 * transfer-function piece, which RayAccumulator holds open until ClosePiece.
 */
#ifndef meray_Integrator_h
#define meray_Integrator_h

#include "CompilerHints.h"
#include "PreIntegrationTable.h"
#include "RoundOff.h"
#include "TransferFunction.h"
#include "Transmittance.h"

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

/// Premultiplied colour and opacity accumulated along a ray. Alpha is always current; Color
/// lacks the open piece of the regrouped integration (IntegrateRegrouped) until ClosePiece()
/// adds it: whoever reads Color once a ray is done calls ClosePiece() first.
struct RayAccumulator
{
  double Color[3] = { 0.0, 0.0, 0.0 };
  double Alpha = 0.0;
  // The open piece: the transfer-function interval (-1: none) and its ends (PieceEnds), the
  // piece parameter w and the transmittance T = 1 - Alpha where it opened (W0, T0), w where
  // its last segment ended (W), and Sum = sum over its segments of T_i dw_i F_i.
  int Piece = -1;
  const double* PieceEnds = nullptr;
  double PieceW0 = 0.0, PieceT0 = 1.0, PieceW = 0.0, PieceSum = 0.0;
};

/// Adds the open piece's colour to acc.Color (see IntegrateRegrouped): with c(w) = a + (b - a) w
/// and T_k = 1 - Alpha now, C = T0 c(W0) - T_k c(W) + (b - a) Sum, clamped at 0 against
/// round-off (the exact value is not negative). Nothing else changes Alpha while a piece is
/// open (Composite closes it first), so T_k is the transmittance where the piece ended.
inline void ClosePiece(RayAccumulator& acc)
{
  if (acc.Piece < 0)
  {
    return;
  }
  const double* a = acc.PieceEnds;
  const double* b = a + 4;
  const double t0 = acc.PieceT0, tk = 1.0 - acc.Alpha;
  for (int k = 0; k < 3; ++k)
  {
    const double slope = b[k] - a[k];
    const double c =
      t0 * (a[k] + slope * acc.PieceW0) - tk * (a[k] + slope * acc.PieceW) + slope * acc.PieceSum;
    acc.Color[k] += c > 0.0 ? c : 0.0;
  }
  acc.Piece = -1;
}

/// Integrates a linear piece with end colours/attenuations exactly; returns the piece's own
/// premultiplied colour and alpha (to be composited by the caller).
inline void IntegrateLinearPiece(double length, const double c0[3], double tau0, const double c1[3],
  double tau1, double color[3], double& alpha)
{
  const double a = tau0 * length;
  const double b = 0.5 * (tau1 - tau0) * length;
  if (!(a + b < OverflowDepth) && (a > OverflowDepth || tau1 * length > OverflowDepth))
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

/// PreIntegrated's F(x0, x1) for a piece of optical depth `depth` = (x0 + x1) / 2 > 0 (or NaN):
/// thin pieces (most of a fine mesh) from the series, exact to 2.6e-9 and without the table's
/// divisions; moderate ones from the table. The table's F behaves like sqrt(1 - gamma) towards
/// infinite depth, where bilinear interpolation is poor (an error of ~0.03 in F at depth 500
/// with 128^2): thick pieces, whose exp() dominates the cost anyway, take the exact integral.
/// (A NaN depth is neither thin nor <= 4: it takes the integral, whose result is NaN, not a
/// read outside the table.)
MERAY_ALWAYS_INLINE double PreIntegratedFactor(
  const PreIntegrationTable& table, double x0, double x1, double depth)
{
  if (depth < ThinDepth)
  {
    return ThinTransmittanceIntegral(x0, x1);
  }
  return x0 <= 4.0 && x1 <= 4.0 ? table.LookupModerate(x0, x1)
                                : GaussianTransmittanceIntegral(x0, 0.5 * (x1 - x0));
}

/// The PreIntegrated piece: IntegrateLinearPiece with F from PreIntegratedFactor.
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
  const double depth = 0.5 * (x0 + x1);
  const double transmittance = ExpNegative(depth);
  alpha = 1.0 - transmittance;
  const double f = PreIntegratedFactor(table, x0, x1, depth);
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
  double W = 0.0; // where S lies on its piece (TransferFunction::EvaluateOn)
  // Rgb holds the colour at S; false after SampleAttenuation (the regrouped walk needs none).
  bool HasRgb = false;
};

/// Looks the transfer function up at `s` (`hint`: the interval of a nearby scalar, or -1).
/// Always inlined: it runs at every step of every ray.
MERAY_ALWAYS_INLINE void SampleTransferFunction(
  const TransferFunction& tf, double s, int hint, ScalarSample& out)
{
  out.S = s;
  out.Interval = tf.FindInterval(s, hint);
  tf.EvaluateOn(out.Interval, s, out.Rgb, out.Tau, out.W);
  out.HasRgb = true;
}

/// SampleTransferFunction without the colour (HasRgb false): the step of the regrouped walk.
MERAY_ALWAYS_INLINE void SampleAttenuation(
  const TransferFunction& tf, double s, int hint, ScalarSample& out)
{
  out.S = s;
  out.Interval = tf.FindInterval(s, hint);
  out.Tau = tf.AttenuationOn(out.Interval, s, out.W);
  out.HasRgb = false;
}

inline void Composite(RayAccumulator& acc, const double color[3], double alpha)
{
  ClosePiece(acc);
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
  if (MERAY_UNLIKELY(!from.HasRgb || !to.HasRgb))
  {
    ScalarSample a = from, b = to;
    tf.EvaluateOn(a.Interval, a.S, a.Rgb, a.Tau, a.W);
    tf.EvaluateOn(b.Interval, b.S, b.Rgb, b.Tau, b.W);
    a.HasRgb = b.HasRgb = true;
    IntegrateSamples(type, tf, a, b, length, acc, table);
    return;
  }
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

/// The step of a walk for Linear and PreIntegrated, regrouped by parts: integrates the segment
/// from `from` to `to` (one piece of the transfer function, length > 0) into acc's open piece.
/// Returns false, doing nothing, where it does not apply (another integrator, PreIntegrated
/// without a table, the samples on different pieces, an overflowing depth): the caller then
/// integrates with IntegrateSamples.
///
/// Why it is exact. On one piece the colour is linear in the scalar, c(w) = a + (b - a) w
/// (w: TransferFunction::EvaluateOn), and so along a segment i. Segment i, entered with
/// transmittance T_i = 1 - Alpha, adds T_i C_i with C_i = c_i0 - c_i1 t_i + (c_i1 - c_i0) F_i
/// (IntegrateLinearPiece: t_i its transmittance, F_i = int_0^1 T(u) du its mean, the
/// per-segment factor of both integrators: closed form in Linear, the table's in
/// PreIntegrated). With T_i+1 = T_i t_i the sum over the piece's k segments is
///   sum (T_i c_i0 - T_i+1 c_i1) + (b - a) sum T_i dw_i F_i,
/// and where each segment starts at the scalar the previous one ended (c_i+1,0 = c_i1) the
/// first sum telescopes to T_0 c(w_0) - T_k c(w_k): the piece adds
///   C = T_0 c(w_0) - T_k c(w_k) + (b - a) Sum,  Sum = sum T_i dw_i F_i,
/// the same expression, term for term, as the segments composited one by one; the identity is
/// exact, so the image changes by round-off only. A jump of the scalar between segments
/// (zero-length cells, JumpToScalar) breaks c_i+1,0 = c_i1 by (b - a)(w_i+1,0 - w_i1), which
/// enters the sum at the transmittance of the jump: Sum += T (w_i+1,0 - w_i1), exactly 0
/// without a jump. Per step: the optical depth, one exp, F and Sum; the colour only when
/// the piece closes (ClosePiece: on the next piece, at any other compositing, at the ray's end).
/// Alpha is updated per step as Composite does, bit for bit, so rays stop where they did.
///
/// Where round-off enters: Sum adds k terms T_i dw_i F_i of either sign, each at most |dw_i|,
/// so it is off by ~k eps sum |dw_i|; (b - a) times that, and the two end terms of C (each at
/// most the colour scale), leave C off by ~k eps of the colour scale times the scalar's travel
/// across the piece: far below the integrators' own error (the 128^2 table: up to 7.5e-5 in F;
/// the thin series: 2.6e-9). The old clamp of each C_i at 0 is now one clamp of C: they differ
/// only where round-off made a C_i negative.
///
/// F is the integrator's own: PreIntegratedFactor (thin segments from the series, no table and
/// no division), Linear's closed form.
MERAY_ALWAYS_INLINE bool IntegrateRegrouped(IntegratorType type, const TransferFunction& tf,
  const ScalarSample& from, const ScalarSample& to, double length, RayAccumulator& acc,
  const PreIntegrationTable* table)
{
  const bool preintegrated = type == IntegratorType::PreIntegrated && table;
  if (!(preintegrated || type == IntegratorType::Linear) || from.Interval != to.Interval ||
    !(length > 0.0))
  {
    return false;
  }
  // The depths exactly as IntegrateLinearPiece / IntegratePreIntegratedPiece form them, so
  // alpha and F are theirs bit for bit.
  double x0, x1, depth;
  if (preintegrated)
  {
    x0 = from.Tau * length;
    x1 = to.Tau * length;
    depth = 0.5 * (x0 + x1);
  }
  else
  {
    x0 = from.Tau * length;
    x1 = 0.5 * (to.Tau - from.Tau) * length; // b of F(a, b)
    depth = x0 + x1;
  }
  if (!(depth < OverflowDepth))
  {
    return false;
  }
  if (acc.Piece != from.Interval)
  {
    ClosePiece(acc);
    acc.Piece = from.Interval;
    acc.PieceEnds = tf.PieceEnds(from.Interval);
    acc.PieceW0 = acc.PieceW = from.W;
    acc.PieceT0 = 1.0 - acc.Alpha;
    acc.PieceSum = 0.0;
  }
  double transmittance = 1.0, f = 1.0; // a transparent segment: t = F = 1
  if (depth > 0.0)
  {
    transmittance = ExpNegative(depth);
    f = preintegrated ? PreIntegratedFactor(*table, x0, x1, depth)
                      : GaussianTransmittanceIntegral(x0, x1);
  }
  const double transparency = 1.0 - acc.Alpha;
  acc.PieceSum += transparency * ((from.W - acc.PieceW) + (to.W - from.W) * f);
  acc.PieceW = to.W;
  acc.Alpha += transparency * (1.0 - transmittance);
  return true;
}

/// IntegrateRegrouped for a segment whose scalar crosses breakpoints of the transfer function
/// (from.Interval != to.Interval): split there as IntegrateSegment splits it, each part
/// integrated regrouped on its own piece (a part IntegrateRegrouped refuses, composited as
/// IntegrateSegment does). The walk's crossing: its pieces stay open, so the step after it goes
/// on in the piece it entered. Out of line: a ray crosses a few breakpoints only.
void IntegrateCrossingRegrouped(IntegratorType type, const TransferFunction& tf, double s0,
  double s1, double length, RayAccumulator& acc, const PreIntegrationTable* table);

} // namespace meray

#endif
