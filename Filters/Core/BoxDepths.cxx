#include "BoxDepths.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meray
{
namespace
{
// The inverse of the upper-left 3x3 block of a row-major 4x4 matrix; false when singular.
bool Invert3x3(const double m[16], double inv[9])
{
  const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9],
               k = m[10];
  const double c00 = e * k - f * h, c01 = f * g - d * k, c02 = d * h - e * g;
  const double det = a * c00 + b * c01 + c * c02;
  if (!(std::abs(det) > 0.0) || !std::isfinite(det))
  {
    return false;
  }
  const double s = 1.0 / det;
  inv[0] = c00 * s;
  inv[1] = (c * h - b * k) * s;
  inv[2] = (b * f - c * e) * s;
  inv[3] = c01 * s;
  inv[4] = (a * k - c * g) * s;
  inv[5] = (c * d - a * f) * s;
  inv[6] = c02 * s;
  inv[7] = (b * g - a * h) * s;
  inv[8] = (a * e - b * d) * s;
  return true;
}
}

bool ComputeBoxDepths(const View& view, const double bounds[6], double* start, double* limit)
{
  double inv[9];
  if (!Invert3x3(view.DataToView, inv))
  {
    return false;
  }
  const double* m = view.DataToView;
  const double translation[3] = { m[3], m[7], m[11] };
  const double infinity = std::numeric_limits<double>::infinity();
  const bool perspective = view.Type == Projection::Perspective;
  for (int j = 0; j < view.Height; ++j)
  {
    const double v = view.Y0 + (j + view.PixelOffset) * view.DY;
    for (int i = 0; i < view.Width; ++i)
    {
      const double u = view.X0 + (i + view.PixelOffset) * view.DX;
      // The ray in view space, o + t d; in data space c + t e.
      const double o[3] = { perspective ? 0.0 : u, perspective ? 0.0 : v, 0.0 };
      const double d[3] = { perspective ? u : 0.0, perspective ? v : 0.0, 1.0 };
      double t0 = -infinity, t1 = infinity;
      for (int k = 0; k < 3 && t0 <= t1; ++k)
      {
        const double* row = inv + 3 * k;
        const double c = row[0] * (o[0] - translation[0]) + row[1] * (o[1] - translation[1]) +
          row[2] * (o[2] - translation[2]);
        const double e = row[0] * d[0] + row[1] * d[1] + row[2] * d[2];
        const double lo = bounds[2 * k], hi = bounds[2 * k + 1];
        if (e == 0.0)
        {
          // Half-open, [lo, hi): a ray in a face shared by two boxes belongs to one of them.
          if (c < lo || c >= hi)
          {
            t0 = infinity;
            t1 = -infinity;
          }
          continue;
        }
        // Each face's depth from its own plane alone: the neighbouring box computes the same.
        const double ta = (lo - c) / e, tb = (hi - c) / e;
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      const std::int64_t pixel = static_cast<std::int64_t>(j) * view.Width + i;
      if (!(t0 < t1))
      {
        start[pixel] = infinity;
        limit[pixel] = -infinity;
        continue;
      }
      start[pixel] = t0;
      limit[pixel] = std::min(limit[pixel], t1);
    }
  }
  return true;
}

} // namespace meray
