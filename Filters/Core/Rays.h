/**
 * @file Rays.h
 * @brief The two kinds of ray (parallel and perspective) in the view frame: their points,
 * length scale and edge-side tests, and the ray of a pixel (internal to the renderer).
 */
#ifndef meray_Rays_h
#define meray_Rays_h

#include "ExactPredicates.h"
#include "View.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace meray
{
namespace detail
{

constexpr double Infinity = std::numeric_limits<double>::infinity();

// A parallel ray: the line x = Ox, y = Oy travelling towards +z.
struct OrthoRay
{
  double Ox, Oy;
  double LengthScale() const { return 1.0; }
  double MinimumDepth() const { return -Infinity; }
  void Point(double t, double x[3]) const
  {
    x[0] = this->Ox;
    x[1] = this->Oy;
    x[2] = t;
  }
  RayPoint Project(const double* a) const { return OrthoRayPoint(a, this->Ox, this->Oy); }
  // Edge sides are bit-identical in both cells sharing an edge (up to their sign), however
  // the edge is directed; the exact path evaluates from the lower vertex id.
  int Side(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
    std::int64_t ia, std::int64_t ib, double& value, PredicateCounters& counters) const
  {
    return OrthoSide(pa, pb, a, b, ia, ib, this->Ox, this->Oy, value, counters);
  }
  int Side(const double* a, const double* b, std::int64_t ia, std::int64_t ib, double& value,
    PredicateCounters& counters) const
  {
    return OrthoSide(a, b, ia, ib, this->Ox, this->Oy, value, counters);
  }
  // Exact sign of the difference of the ray's crossing depths of two triangles' planes (a
  // null triangle: the given depth instead; 2: a plane parallel to the ray).
  int CompareCrossings(const double* const* t1, double v1, const double* const* t2, double v2) const
  {
    return CompareCrossingDepths(false, this->Ox, this->Oy, t1, v1, t2, v2);
  }
};

// A perspective ray from the eye (origin) with direction (U, V, 1).
struct PerspectiveRay
{
  double U, V;
  double LengthScale() const { return std::sqrt(this->U * this->U + this->V * this->V + 1.0); }
  double MinimumDepth() const { return 0.0; }
  void Point(double t, double x[3]) const
  {
    x[0] = this->U * t;
    x[1] = this->V * t;
    x[2] = t;
  }
  RayPoint Project(const double* a) const { return PerspectiveRayPoint(a, this->U, this->V); }
  int Side(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
    std::int64_t ia, std::int64_t ib, double& value, PredicateCounters& counters) const
  {
    return PerspectiveSide(pa, pb, a, b, ia, ib, this->U, this->V, value, counters);
  }
  int Side(const double* a, const double* b, std::int64_t ia, std::int64_t ib, double& value,
    PredicateCounters& counters) const
  {
    return PerspectiveSide(a, b, ia, ib, this->U, this->V, value, counters);
  }
  int CompareCrossings(const double* const* t1, double v1, const double* const* t2, double v2) const
  {
    return CompareCrossingDepths(true, this->U, this->V, t1, v1, t2, v2);
  }
};

// The ray of pixel (i, j).
template <class Ray>
Ray MakeRay(const View& view, int i, int j)
{
  return Ray{ view.X0 + (i + view.PixelOffset) * view.DX,
    view.Y0 + (j + view.PixelOffset) * view.DY };
}

} // namespace detail
} // namespace meray

#endif
