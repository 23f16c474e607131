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
 */
#ifndef meray_Integrator_h
#define meray_Integrator_h

#include "TransferFunction.h"

namespace meray
{

enum class IntegratorType
{
  Linear = 0,
  Thesis = 1
};

/// Premultiplied colour and opacity accumulated along a ray.
struct RayAccumulator
{
  double Color[3] = { 0.0, 0.0, 0.0 };
  double Alpha = 0.0;
};

/// Integrates a linear piece with end colours/attenuations exactly; returns the piece's own
/// premultiplied colour and alpha (to be composited by the caller).
void IntegrateLinearPiece(double length, const double c0[3], double tau0, const double c1[3],
  double tau1, double color[3], double& alpha);

/// F(A, B) = int_0^1 exp(-A u - B u^2) du for A >= 0, A + 2B >= 0 (exposed for tests).
double GaussianTransmittanceIntegral(double a, double b);

/// Integrates a segment from scalar s0 to s1 over `length` into `acc`.
void IntegrateSegment(IntegratorType type, const TransferFunction& tf, double s0, double s1,
  double length, RayAccumulator& acc);

} // namespace meray

#endif
