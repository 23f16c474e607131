/**
 * @file PrismFunctions.h
 * @brief The interpolation functions of the pentagonal and hexagonal prisms: Wachspress
 * coordinates on a regular polygon, linear between the two caps.
 *
 * The parametric polygons are VTK's (vtkPentagonalPrism / vtkHexagonalPrism::GetParametric
 * Coords): the vertices of a regular pentagon or hexagon inscribed in the circle of radius 1/2
 * around (1/2, 1/2), counter-clockwise. Wachspress coordinates are positive inside a convex
 * polygon, reproduce linear functions and are linear on its edges, so a prism's quadrilateral
 * sides interpolate bilinearly, as a hexahedron's do, and a neighbour across one agrees.
 * VTK's pentagonal prism uses these functions too (to the six digits its constants carry);
 * VTK's hexagonal prism uses cubic polynomials instead, which go negative inside the cell.
 */
#ifndef meray_PrismFunctions_h
#define meray_PrismFunctions_h

#include <cmath>

namespace meray
{
namespace detail
{

/// Vertex k of the parametric regular n-gon (n = 5 or 6), in VTK's order.
inline void PolygonVertex(int n, int k, double v[2])
{
  const double pi = 3.14159265358979323846;
  // VTK's first vertex: at 72 degrees for the pentagon, at 270 for the hexagon.
  const double angle = n == 5 ? 2.0 * pi * (k + 1) / 5.0 : 1.5 * pi + 2.0 * pi * k / 6.0;
  v[0] = 0.5 + 0.5 * std::cos(angle);
  v[1] = 0.5 + 0.5 * std::sin(angle);
}

/// Wachspress coordinates of point (x, y) in the parametric n-gon, and their x and y
/// derivatives when `dx`/`dy` are given. In the product form (every weight multiplied by all
/// the edge areas) there is no division by an area that vanishes on the boundary.
inline void WachspressWeights(int n, double x, double y, double* w, double* dx, double* dy)
{
  double v[6][2];
  for (int k = 0; k < n; ++k)
  {
    PolygonVertex(n, k, v[k]);
  }
  // a[k]: twice the area of (x, v_k, v_k+1), affine in (x, y), positive inside.
  double a[6], ax[6], ay[6];
  for (int k = 0; k < n; ++k)
  {
    const double* p = v[k];
    const double* q = v[(k + 1) % n];
    a[k] = (p[0] - x) * (q[1] - y) - (q[0] - x) * (p[1] - y);
    ax[k] = p[1] - q[1];
    ay[k] = q[0] - p[0];
  }
  double sum = 0.0, sumX = 0.0, sumY = 0.0;
  double raw[6], rawX[6], rawY[6];
  for (int i = 0; i < n; ++i)
  {
    const double* p = v[(i + n - 1) % n];
    const double* q = v[i];
    const double* r = v[(i + 1) % n];
    const double corner = (q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1]);
    // Product of the areas of the edges not at vertex i, and its gradient.
    double product = corner, gx = 0.0, gy = 0.0;
    for (int k = 0; k < n; ++k)
    {
      if (k == i || k == (i + n - 1) % n)
      {
        continue;
      }
      gx = gx * a[k] + product * ax[k];
      gy = gy * a[k] + product * ay[k];
      product *= a[k];
    }
    raw[i] = product;
    rawX[i] = gx;
    rawY[i] = gy;
    sum += product;
    sumX += gx;
    sumY += gy;
  }
  for (int i = 0; i < n; ++i)
  {
    w[i] = raw[i] / sum;
    if (dx)
    {
      dx[i] = (rawX[i] - w[i] * sumX) / sum;
      dy[i] = (rawY[i] - w[i] * sumY) / sum;
    }
  }
}

/// A prism over the parametric n-gon: weights of its 2n vertices (cap 0 first) at r and, when
/// `derivatives` is given, their derivatives (3 per function).
inline void PrismFunctions(int n, const double r[3], double* weights, double* derivatives)
{
  double w[6], dx[6], dy[6];
  WachspressWeights(n, r[0], r[1], w, derivatives ? dx : nullptr, derivatives ? dy : nullptr);
  const double z = r[2];
  for (int k = 0; k < n; ++k)
  {
    weights[k] = w[k] * (1.0 - z);
    weights[k + n] = w[k] * z;
    if (derivatives)
    {
      derivatives[3 * k] = dx[k] * (1.0 - z);
      derivatives[3 * k + 1] = dy[k] * (1.0 - z);
      derivatives[3 * k + 2] = -w[k];
      derivatives[3 * (k + n)] = dx[k] * z;
      derivatives[3 * (k + n) + 1] = dy[k] * z;
      derivatives[3 * (k + n) + 2] = w[k];
    }
  }
}

} // namespace detail
} // namespace meray

#endif
