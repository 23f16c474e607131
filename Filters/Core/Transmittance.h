/**
 * @file Transmittance.h
 * @brief The transmittance integrals of a piece along which the attenuation is linear: the
 * closed forms both the integrators and the pre-integration table are built on.
 */
#ifndef meray_Transmittance_h
#define meray_Transmittance_h

#include <cmath>

namespace meray
{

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

/// Optical depth of a piece below which ThinTransmittanceIntegral applies: its truncation
/// error there is below ThinDepth^5 / 120 = 2.6e-9 (the 128^2 pre-integration table is off by
/// up to 7.5e-5 in F, TestIntegrator).
constexpr double ThinDepth = 0.05;

/// F(x0, x1) = int_0^1 exp(-x0 u - (x1 - x0) u^2 / 2) du (the pre-integration table's F, or
/// GaussianTransmittanceIntegral(x0, (x1 - x0) / 2)) for front and back optical depths
/// x0, x1 >= 0 with (x0 + x1) / 2 < ThinDepth: the degree-4 Taylor polynomial of exp, integrated
/// term by term. The exponent is x0 p(u) + x1 q(u) with p = u - u^2 / 2, q = u^2 / 2, so
/// F = sum_{i+j<=4} (-1)^(i+j) x0^i x1^j / (i! j!) int_0^1 p^i q^j du; the coefficients are
/// those exact fractions. The exponent is increasing in u (x0 >= 0, x0 + 2b = x1 >= 0), so it
/// stays below the depth (x0 + x1) / 2 and the remainder below depth^5 / 120. No division, no
/// table: the F of most pieces of a fine mesh.
inline double ThinTransmittanceIntegral(double x0, double x1)
{
  const double p0 =
    1.0 + x1 * (-1.0 / 6.0 + x1 * (1.0 / 40.0 + x1 * (-1.0 / 336.0 + x1 * (1.0 / 3456.0))));
  const double p1 = -1.0 / 3.0 + x1 * (3.0 / 40.0 + x1 * (-1.0 / 84.0 + x1 * (5.0 / 3456.0)));
  const double p2 = 1.0 / 15.0 + x1 * (-29.0 / 1680.0 + x1 * (23.0 / 8064.0));
  const double p3 = -1.0 / 105.0 + x1 * (65.0 / 24192.0);
  return p0 + x0 * (p1 + x0 * (p2 + x0 * (p3 + x0 * (1.0 / 945.0))));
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

} // namespace meray

#endif
