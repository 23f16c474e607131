/**
 * @file ExactOracle.h
 * @brief Exact reference for ray walks (test side, CGAL): where a ray is inside a mesh, the
 * length it travels there and (tetrahedral meshes) the cells it crosses, in exact arithmetic.
 *
 * Everything is computed on the view-frame coordinates the renderer itself walks on (the
 * doubles `ToViewFrame` produces with the renderer's own operation order), so "exact" means
 * exact for the geometry the renderer was given, not for a rounded camera transform.
 *
 * Rays are the renderer's: parallel, the line x = X, y = Y towards +z (depth t = z);
 * perspective, from the origin with direction D = (X, Y, 1) (depth t = eye-space z, length
 * = t |D|). Signs come from CGAL's filtered exact predicates on the double inputs; depths of
 * crossings are exact rationals (CGAL::Exact_rational), converted to double only at the end.
 *
 * Degenerate rays (through vertices, along edges, within face planes) have a well-defined
 * answer only for a slightly moved ray. The oracle moves the ray by an infinitesimal
 * (s1 eps, s2 eps^2) along two axes of its own choosing, independently of the renderer's
 * Simulation of Simplicity; `NumberOfPerturbations` choices (both axis orders, all signs)
 * give the set of answers that are correct for *some* consistent choice. A ray through a
 * vertex or along an interior edge gets one answer from all of them; a ray grazing a
 * boundary face plane may get two (0 or the chord, say): the renderer must give one of them.
 *
 * Two independent computations of the inside length, cross-checked by the tests:
 * - `BoundaryLength`: the signed crossings of the (perturbed) line with the boundary
 *   triangles (triangles of one cell only, found here from scratch): length = sum of exit
 *   depths - sum of entry depths. Cheap (only boundary faces): the image defect tool uses it.
 *   Any linear cells: a quadrilateral face is taken as the two triangles meray crosses, split
 *   along the diagonal through its smallest global point id (CellShapes.h, the core's own
 *   functions), so the exact answer is that of the surface meray renders, also for warped
 *   (non-planar) quads. The side of a boundary triangle its cell lies on is the sign of the
 *   volume the cell's triangulated surface encloses (exact, divergence theorem).
 * - `CellIntervals`: the (perturbed) line's interval in every cell, and, without any
 *   perturbation, each cell's exact closed interval and whether the line meets the cell's
 *   open interior for a positive length (those cells every correct walk must cross).
 */
#ifndef meray_ExactOracle_h
#define meray_ExactOracle_h

#include "CellShapes.h"
#include "Renderer.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

namespace meraytest
{
namespace oracle
{
using Q = CGAL::Exact_rational;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

constexpr int NumberOfPerturbations = 8;

/// The renderer's data-to-view transform, with its operation order (bitwise the same points).
inline std::vector<double> ToViewFrame(const std::vector<double>& xyz, const meray::View& view)
{
  const double* m = view.DataToView;
  std::vector<double> out(xyz.size());
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3)
  {
    const double x = xyz[i], y = xyz[i + 1], z = xyz[i + 2];
    out[i] = m[0] * x + m[1] * y + m[2] * z + m[3];
    out[i + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    out[i + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
  }
  return out;
}

struct Ray
{
  bool Perspective = false;
  double X = 0.0, Y = 0.0;
  double LengthScale() const
  {
    return this->Perspective ? std::sqrt(this->X * this->X + this->Y * this->Y + 1.0) : 1.0;
  }
};

/// The renderer's ray of pixel (i, j).
inline Ray PixelRay(const meray::View& view, int i, int j)
{
  Ray r;
  r.Perspective = view.Type == meray::Projection::Perspective;
  r.X = view.X0 + (i + view.PixelOffset) * view.DX;
  r.Y = view.Y0 + (j + view.PixelOffset) * view.DY;
  return r;
}

/// Exact cell interval of one (perturbed or not) line.
struct CellInterval
{
  std::int64_t Cell;
  double T0, T1;     ///< exact interval rounded to double (perspective: clipped at t >= 0)
  bool OpenPositive; ///< the unperturbed line meets the open cell for a positive length
};

class Scene
{
public:
  /// View-frame points (3 per point) and tetrahedra (4 ids per cell). Kept by reference.
  /// Without `cellIndex` only BoundaryLength* may be used (no per-cell bins are built).
  Scene(const std::vector<double>& viewPoints, const std::vector<std::int64_t>& cells,
    bool cellIndex = true)
    : P(viewPoints)
    , C(cells)
    , HasCellIndex(cellIndex)
  {
    this->FindBoundary(
      static_cast<std::int64_t>(cells.size() / 4), [&](std::int64_t c) { return &cells[4 * c]; },
      [](std::int64_t) { return static_cast<int>(meray::ShapeTetra); });
    this->BuildBins();
  }

  /// View-frame points and any linear cells (VTK's type numbers, `offsets` with one entry per
  /// cell and a final one, as UnstructuredMesh::SetCells). Kept by reference. Boundary
  /// lengths only (the cell oracle needs tetrahedra).
  Scene(const std::vector<double>& viewPoints, const std::vector<std::int64_t>& connectivity,
    const std::vector<std::int64_t>& offsets, const std::vector<std::uint8_t>& shapes)
    : P(viewPoints)
    , C(connectivity)
    , HasCellIndex(false)
  {
    this->FindBoundary(
      static_cast<std::int64_t>(shapes.size()),
      [&](std::int64_t c) { return &connectivity[offsets[c]]; },
      [&](std::int64_t c) { return static_cast<int>(shapes[c]); });
    this->BuildBins();
  }

  std::size_t NumberOfBoundaryFaces() const { return this->Boundary.size(); }

  /**
   * Inside length of the ray perturbed by choice `perturbation` (0 .. NumberOfPerturbations-1)
   * from the boundary crossings. `closed` receives whether entries and exits balanced (a
   * closed boundary; a ray starting inside for perspective views counts one extra exit).
   */
  double BoundaryLength(const Ray& ray, int perturbation, bool* closed = nullptr) const
  {
    ZeroSides = 0;
    Q sum = 0;
    int entries = 0, exits = 0;
    for (std::int64_t b : this->Candidates(ray, true))
    {
      const Face& f = this->Boundary[b];
      int sign;
      Q t;
      if (!this->Crossing(ray, f.V, perturbation, sign, t))
      {
        continue;
      }
      if (ray.Perspective && t < 0)
      {
        continue;
      }
      // The ray enters when it moves towards the side of the face its cell lies on.
      const bool entering = sign == f.CellSide;
      (entering ? entries : exits) += 1;
      sum += entering ? Q(-t) : t;
    }
    if (closed)
    {
      *closed = ray.Perspective ? (exits - entries == 0 || exits - entries == 1) : exits == entries;
    }
    return CGAL::to_double(sum) * ray.LengthScale();
  }

  /// Whether the last BoundaryLength() call (in this thread) met an exact tie: only then can
  /// other perturbations give other answers.
  bool LastRayHadTies() const { return ZeroSides > 0; }

  /// The smallest and largest inside lengths over all perturbation choices.
  void BoundaryLengthRange(const Ray& ray, double& lo, double& hi, bool* closed = nullptr) const
  {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    bool all = true;
    for (int p = 0; p < NumberOfPerturbations; ++p)
    {
      bool c = true;
      const double l = this->BoundaryLength(ray, p, &c);
      all = all && c;
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
    if (closed)
    {
      *closed = all;
    }
  }

  /**
   * Per cell: the perturbed line's interval (perturbation `perturbation`; cells it crosses,
   * by depth) in `crossed`, and the unperturbed line's exact closed intervals (cells it
   * touches) in `touched`. Returns the perturbed inside length (sum over crossed cells).
   */
  double CellIntervals(const Ray& ray, int perturbation, std::vector<CellInterval>& crossed,
    std::vector<CellInterval>& touched, bool* eyeOnEdge = nullptr) const
  {
    NullSides = 0;
    crossed.clear();
    touched.clear();
    if (!this->HasCellIndex)
    {
      return -1.0; // built without the cell index
    }
    touched.clear();
    const auto& faces = meray::TetFaceVertices;
    Q total = 0;
    for (std::int64_t c : this->Candidates(ray, false))
    {
      const std::int64_t* v = &this->C[4 * c];
      // Perturbed: the line crosses exactly two faces of a tetrahedron or none.
      int found = 0;
      Q tf[2];
      bool anyZero = false;
      for (int f = 0; f < 4 && found < 3; ++f)
      {
        const std::int64_t ids[3] = { v[faces[f][0]], v[faces[f][1]], v[faces[f][2]] };
        int sign;
        Q t;
        bool zero = false;
        if (this->Crossing(ray, ids, perturbation, sign, t, &zero))
        {
          if (found < 2)
          {
            tf[found] = t;
          }
          ++found;
        }
        anyZero = anyZero || zero;
      }
      if (found == 2)
      {
        Q a = CGAL::min(tf[0], tf[1]), b = CGAL::max(tf[0], tf[1]);
        if (ray.Perspective)
        {
          a = CGAL::max(a, Q(0));
          b = CGAL::max(b, Q(0));
        }
        total += b - a;
        crossed.push_back(CellInterval{ c, CGAL::to_double(a), CGAL::to_double(b), false });
      }
      // Unperturbed: closed interval of the line in the closed cell (only possible when the
      // perturbed line crosses it or some side test is an exact tie).
      if (found == 2 || anyZero)
      {
        CellInterval ci;
        if (this->ClosedInterval(ray, c, ci))
        {
          touched.push_back(ci);
        }
      }
    }
    auto byDepth = [](const CellInterval& x, const CellInterval& y)
    { return x.T0 < y.T0 || (x.T0 == y.T0 && x.T1 < y.T1); };
    std::sort(crossed.begin(), crossed.end(), byDepth);
    std::sort(touched.begin(), touched.end(), byDepth);
    // A perspective eye on a vertex or edge stays there under a perturbation of the direction
    // only: the cells around it are never "crossed" and the sum misses the first piece.
    if (eyeOnEdge)
    {
      *eyeOnEdge = ray.Perspective && NullSides > 0;
    }
    return CGAL::to_double(total) * ray.LengthScale();
  }

private:
  struct Face
  {
    std::int64_t V[3]; ///< global ids, in the orientation of the cell's face
    int CellSide;      ///< the side of the triangle's plane the cell lies on (+1 or -1)
    std::int64_t Cell;
  };

  // 6 x the volume enclosed by a cell's triangulated surface (faces as listed, each quad as
  // its two triangles): the sum of det(a - p, b - p, c - p) over the triangles, p its first
  // vertex. Positive when the faces point outwards (VTK's positive orientation).
  template <class NT>
  NT SurfaceVolume(const meray::ShapeFaces& faces, const std::int64_t* ids) const
  {
    const double* p = &this->P[3 * ids[0]];
    NT sum = 0;
    for (int t = 0; t < meray::TriangleSlots(faces); ++t)
    {
      int v[3];
      if (!meray::GetCellTriangle(faces, ids, t, v))
      {
        continue;
      }
      NT d[3][3];
      for (int k = 0; k < 3; ++k)
      {
        for (int a = 0; a < 3; ++a)
        {
          d[k][a] = NT(this->P[3 * ids[v[k]] + a]) - NT(p[a]);
        }
      }
      sum += d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
        d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
        d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
    }
    return sum;
  }

  // Exact sign of SurfaceVolume: interval arithmetic, rationals when the interval holds 0.
  int CellOrientation(const meray::ShapeFaces& faces, const std::int64_t* ids) const
  {
    {
      CGAL::Protect_FPU_rounding<true> rounding;
      const CGAL::Interval_nt<false> v = this->SurfaceVolume<CGAL::Interval_nt<false>>(faces, ids);
      if (v.inf() > 0)
      {
        return 1;
      }
      if (v.sup() < 0)
      {
        return -1;
      }
    }
    return CGAL::sign(this->SurfaceVolume<Q>(faces, ids));
  }

  // Boundary triangles from scratch: every cell's surface triangles (CellShapes.h's split),
  // keyed by their sorted global ids; a key seen once is a boundary triangle. Flat
  // (zero-volume) cells hold no inside and are left out: the faces they cover are boundary
  // faces of the solid cells around them (a flat layer on top of a mesh leaves its top open).
  template <class Ids, class Shape>
  void FindBoundary(std::int64_t n, Ids cellIds, Shape cellShape)
  {
    std::vector<Face> triangles;
    std::vector<std::pair<std::array<std::int64_t, 3>, std::size_t>> keys;
    triangles.reserve(4 * n);
    keys.reserve(4 * n);
    for (std::int64_t c = 0; c < n; ++c)
    {
      const std::int64_t* ids = cellIds(c);
      const meray::ShapeFaces& faces = *meray::GetShapeFaces(cellShape(c));
      const int orientation = this->CellOrientation(faces, ids);
      if (orientation == 0)
      {
        continue;
      }
      for (int t = 0; t < meray::TriangleSlots(faces); ++t)
      {
        int v[3];
        if (!meray::GetCellTriangle(faces, ids, t, v))
        {
          continue;
        }
        Face face;
        for (int k = 0; k < 3; ++k)
        {
          face.V[k] = ids[v[k]];
        }
        // Outward faces (positive volume) have the cell on their negative side.
        face.CellSide = -orientation;
        face.Cell = c;
        std::array<std::int64_t, 3> key = { face.V[0], face.V[1], face.V[2] };
        std::sort(key.begin(), key.end());
        keys.emplace_back(key, triangles.size());
        triangles.push_back(face);
      }
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t a = 0; a < keys.size();)
    {
      std::size_t b = a + 1;
      while (b < keys.size() && keys[b].first == keys[a].first)
      {
        ++b;
      }
      if (b == a + 1)
      {
        this->Boundary.push_back(triangles[keys[a].second]);
      }
      a = b;
    }
  }

  K::Point_3 Point3(std::int64_t i) const
  {
    return K::Point_3(this->P[3 * i], this->P[3 * i + 1], this->P[3 * i + 2]);
  }
  static Q Qd(double x) { return Q(x); }

  // Exact sign of the ray's side of the directed edge a->b, for the unperturbed ray, with the
  // value's gradient along the perturbation when it is zero. Parallel: orient2d(a, b, o);
  // perspective: D . (a x b). Returns 0 only for edges parallel to the ray (any perturbation).
  int Side(const Ray& ray, std::int64_t ia, std::int64_t ib, int perturbation, bool& zero) const
  {
    const double* a = &this->P[3 * ia];
    const double* b = &this->P[3 * ib];
    int s;
    Q g0, g1; // gradient of the side value with respect to (X, Y)
    if (!ray.Perspective)
    {
      s =
        CGAL::orientation(K::Point_2(a[0], a[1]), K::Point_2(b[0], b[1]), K::Point_2(ray.X, ray.Y));
      if (s != 0)
      {
        zero = false;
        return s;
      }
      g0 = Qd(a[1]) - Qd(b[1]);
      g1 = Qd(b[0]) - Qd(a[0]);
    }
    else
    {
      const K::Point_3 o(0, 0, 0);
      s = CGAL::orientation(
        o, K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]), K::Point_3(ray.X, ray.Y, 1));
      if (s != 0)
      {
        zero = false;
        return s;
      }
      // D . (a x b): gradient ((a x b)_x, (a x b)_y).
      g0 = Qd(a[1]) * Qd(b[2]) - Qd(a[2]) * Qd(b[1]);
      g1 = Qd(a[2]) * Qd(b[0]) - Qd(a[0]) * Qd(b[2]);
    }
    zero = true;
    if (CGAL::sign(g0) == 0 && CGAL::sign(g1) == 0)
    {
      ++this->NullSides; // parallel to the ray (or through the eye): no perturbation crosses it
    }
    else
    {
      ++ZeroSides; // a true tie: other perturbations may decide it otherwise
    }
    // Perturbation p: first-order axis (p & 1), signs (p >> 1) & 1 and (p >> 2) & 1.
    const bool xFirst = (perturbation & 1) == 0;
    const int s1 = (perturbation & 2) ? -1 : 1, s2 = (perturbation & 4) ? -1 : 1;
    const Q& first = xFirst ? g0 : g1;
    const Q& second = xFirst ? g1 : g0;
    const int f = CGAL::sign(first) * s1;
    if (f != 0)
    {
      return f;
    }
    return CGAL::sign(second) * s2;
  }

  // Whether the perturbed line crosses triangle ids (in its interior); `sign` is the common
  // edge sign (the side of the triangle's orientation the ray crosses from), `t` the exact
  // depth of the unperturbed line on the triangle's plane. `anyZero`: some unperturbed side
  // test was an exact tie.
  bool Crossing(const Ray& ray, const std::int64_t ids[3], int perturbation, int& sign, Q& t,
    bool* anyZero = nullptr) const
  {
    int s[3];
    bool zeroAny = false;
    for (int k = 0; k < 3; ++k)
    {
      bool zero;
      s[k] = this->Side(ray, ids[k], ids[(k + 1) % 3], perturbation, zero);
      zeroAny = zeroAny || zero;
    }
    if (anyZero)
    {
      *anyZero = zeroAny;
    }
    if (s[0] == 0 || s[0] != s[1] || s[1] != s[2])
    {
      return false;
    }
    sign = s[0];
    t = this->PlaneDepth(ray, ids);
    return true;
  }

  // Depth where the unperturbed line meets the plane of triangle ids (n . D != 0 whenever the
  // perturbed line crosses the triangle).
  Q PlaneDepth(const Ray& ray, const std::int64_t ids[3]) const
  {
    Q a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k)
    {
      a[k] = Qd(this->P[3 * ids[0] + k]);
      b[k] = Qd(this->P[3 * ids[1] + k]);
      c[k] = Qd(this->P[3 * ids[2] + k]);
    }
    const Q u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const Q w[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    const Q n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
      u[0] * w[1] - u[1] * w[0] };
    // Points O + t D: parallel O = (X, Y, 0), D = (0, 0, 1); perspective O = 0, D = (X, Y, 1).
    const Q o[3] = { ray.Perspective ? Q(0) : Qd(ray.X), ray.Perspective ? Q(0) : Qd(ray.Y), 0 };
    const Q d[3] = { ray.Perspective ? Qd(ray.X) : Q(0), ray.Perspective ? Qd(ray.Y) : Q(0), 1 };
    const Q num = n[0] * (a[0] - o[0]) + n[1] * (a[1] - o[1]) + n[2] * (a[2] - o[2]);
    const Q den = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    return num / den;
  }

  // The unperturbed line's exact interval in the closed cell c; false if it misses it (or the
  // cell is flat).
  bool ClosedInterval(const Ray& ray, std::int64_t c, CellInterval& out) const
  {
    const auto& faces = meray::TetFaceVertices;
    const std::int64_t* v = &this->C[4 * c];
    const int orientation = CGAL::orientation(
      this->Point3(v[0]), this->Point3(v[1]), this->Point3(v[2]), this->Point3(v[3]));
    if (orientation == 0)
    {
      return false;
    }
    Q lo = 0, hi = 0;
    bool hasLo = false, hasHi = false, inPlane = false;
    if (ray.Perspective)
    {
      lo = 0;
      hasLo = true;
    }
    const Q o[3] = { ray.Perspective ? Q(0) : Qd(ray.X), ray.Perspective ? Q(0) : Qd(ray.Y), 0 };
    const Q d[3] = { ray.Perspective ? Qd(ray.X) : Q(0), ray.Perspective ? Qd(ray.Y) : Q(0), 1 };
    for (int f = 0; f < 4; ++f)
    {
      // g(t) = alpha + beta t >= 0 inside: the orientation with the ray point replacing the
      // opposite vertex, times the cell's orientation.
      Q a[3], b[3], e[3];
      for (int k = 0; k < 3; ++k)
      {
        a[k] = Qd(this->P[3 * v[faces[f][0]] + k]);
        b[k] = Qd(this->P[3 * v[faces[f][1]] + k]);
        e[k] = Qd(this->P[3 * v[faces[f][2]] + k]);
      }
      const Q u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
      const Q w[3] = { e[0] - a[0], e[1] - a[1], e[2] - a[2] };
      const Q n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
        u[0] * w[1] - u[1] * w[0] };
      // Face f is opposite vertex f, and (face f, vertex f) has the cell's orientation up to a
      // fixed sign per f: compute the sign from the opposite vertex directly.
      const Q* pv = nullptr;
      Q opp[3];
      for (int k = 0; k < 3; ++k)
      {
        opp[k] = Qd(this->P[3 * v[f] + k]);
      }
      pv = opp;
      const int side =
        CGAL::sign(n[0] * (pv[0] - a[0]) + n[1] * (pv[1] - a[1]) + n[2] * (pv[2] - a[2]));
      Q alpha = n[0] * (o[0] - a[0]) + n[1] * (o[1] - a[1]) + n[2] * (o[2] - a[2]);
      Q beta = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
      if (side < 0)
      {
        alpha = -alpha;
        beta = -beta;
      }
      if (CGAL::sign(beta) == 0)
      {
        if (CGAL::sign(alpha) < 0)
        {
          return false;
        }
        inPlane = inPlane || CGAL::sign(alpha) == 0;
        continue;
      }
      const Q t = -alpha / beta;
      if (CGAL::sign(beta) > 0)
      {
        lo = hasLo ? CGAL::max(lo, t) : t;
        hasLo = true;
      }
      else
      {
        hi = hasHi ? CGAL::min(hi, t) : t;
        hasHi = true;
      }
    }
    if (!hasLo || !hasHi || hi < lo)
    {
      return false; // (a bounded cell always bounds the line on both sides)
    }
    out.Cell = c;
    out.T0 = CGAL::to_double(lo);
    out.T1 = CGAL::to_double(hi);
    out.OpenPositive = lo < hi && !inPlane;
    return true;
  }

  // Uniform 2D bins over the projected bounding boxes (parallel: x, y; perspective: x/z, y/z
  // when all z > 0, else the item goes to a list every ray tests).
  void BuildBins()
  {
    const std::int64_t cells = static_cast<std::int64_t>(this->C.size() / 4);
    const std::int64_t items[2] = { cells, static_cast<std::int64_t>(this->Boundary.size()) };
    for (int kind = this->HasCellIndex ? 0 : 1; kind < 2; ++kind)
    {
      Bins& bins = kind == 0 ? this->CellBins : this->FaceBins;
      bins.Boxes.resize(items[kind]);
      bins.PBoxes.resize(items[kind]);
      bins.Everywhere.assign(items[kind], false);
      for (std::int64_t it = 0; it < items[kind]; ++it)
      {
        const std::int64_t* v = kind == 0 ? &this->C[4 * it] : this->Boundary[it].V;
        const int nv = kind == 0 ? 4 : 3;
        std::array<double, 4> b = { 1e300, -1e300, 1e300, -1e300 };
        std::array<double, 4> pb = b;
        bool front = true;
        for (int k = 0; k < nv; ++k)
        {
          const double* p = &this->P[3 * v[k]];
          b[0] = std::min(b[0], p[0]);
          b[1] = std::max(b[1], p[0]);
          b[2] = std::min(b[2], p[1]);
          b[3] = std::max(b[3], p[1]);
          if (!(p[2] > 0.0))
          {
            front = false;
            continue;
          }
          const double u = p[0] / p[2], w = p[1] / p[2];
          pb[0] = std::min(pb[0], u);
          pb[1] = std::max(pb[1], u);
          pb[2] = std::min(pb[2], w);
          pb[3] = std::max(pb[3], w);
        }
        bins.Boxes[it] = b;
        bins.PBoxes[it] = pb;
        bins.Everywhere[it] = !front;
      }
      FillGrid(bins.Parallel, bins.Boxes, nullptr);
      FillGrid(bins.Persp, bins.PBoxes, &bins.Everywhere);
    }
  }

  struct Bins
  {
    std::vector<std::array<double, 4>> Boxes;  // parallel: x, y bounds
    std::vector<std::array<double, 4>> PBoxes; // perspective: u, v bounds
    std::vector<bool> Everywhere;              // perspective: crosses the eye plane
    struct Grid
    {
      double X0 = 0, Y0 = 0, DX = 1, DY = 1;
      int N = 1;
      std::vector<std::vector<std::int64_t>> Cells;
      std::vector<std::int64_t> All;
    } Parallel, Persp;
  };

  static void FillGrid(typename Bins::Grid& g, const std::vector<std::array<double, 4>>& boxes,
    const std::vector<bool>* everywhere)
  {
    // The binned range: all boxes (parallel), or, in perspective, the 1st to 99th percentile
    // of the box bounds, so that a few huge boxes (faces close to the eye plane) do not
    // stretch every bin. Items and rays beyond it land in the edge bins (indices are clamped).
    std::vector<double> xs, ys;
    for (std::size_t it = 0; it < boxes.size(); ++it)
    {
      if (everywhere && (*everywhere)[it])
      {
        continue;
      }
      xs.push_back(boxes[it][0]);
      xs.push_back(boxes[it][1]);
      ys.push_back(boxes[it][2]);
      ys.push_back(boxes[it][3]);
    }
    const std::size_t count = xs.size() / 2;
    double lo[2] = { 0.0, 0.0 }, hi[2] = { 1.0, 1.0 };
    if (count > 0 && !everywhere)
    {
      lo[0] = *std::min_element(xs.begin(), xs.end());
      hi[0] = *std::max_element(xs.begin(), xs.end());
      lo[1] = *std::min_element(ys.begin(), ys.end());
      hi[1] = *std::max_element(ys.begin(), ys.end());
    }
    else if (count > 0)
    {
      auto quantile = [](std::vector<double>& v, double q)
      {
        const std::size_t k = static_cast<std::size_t>(q * (v.size() - 1));
        std::nth_element(v.begin(), v.begin() + k, v.end());
        return v[k];
      };
      lo[0] = quantile(xs, 0.01);
      hi[0] = quantile(xs, 0.99);
      lo[1] = quantile(ys, 0.01);
      hi[1] = quantile(ys, 0.99);
    }
    g.N = std::max(1, std::min(512, static_cast<int>(std::sqrt(static_cast<double>(count)))));
    // Padded so that rounding of the bin index can never drop an item (the exact tests decide).
    const double padX = 1e-9 * (hi[0] - lo[0]) + 1e-300, padY = 1e-9 * (hi[1] - lo[1]) + 1e-300;
    g.X0 = lo[0] - padX;
    g.Y0 = lo[1] - padY;
    g.DX = std::max((hi[0] - lo[0] + 2 * padX) / g.N, 1e-300);
    g.DY = std::max((hi[1] - lo[1] + 2 * padY) / g.N, 1e-300);
    g.Cells.assign(static_cast<std::size_t>(g.N) * g.N, {});
    for (std::size_t it = 0; it < boxes.size(); ++it)
    {
      if (everywhere && (*everywhere)[it])
      {
        g.All.push_back(static_cast<std::int64_t>(it));
        continue;
      }
      const int i0 = Clamp(std::floor((boxes[it][0] - padX - g.X0) / g.DX) - 1, g.N);
      const int i1 = Clamp(std::floor((boxes[it][1] + padX - g.X0) / g.DX) + 1, g.N);
      const int j0 = Clamp(std::floor((boxes[it][2] - padY - g.Y0) / g.DY) - 1, g.N);
      const int j1 = Clamp(std::floor((boxes[it][3] + padY - g.Y0) / g.DY) + 1, g.N);
      for (int j = j0; j <= j1; ++j)
      {
        for (int i = i0; i <= i1; ++i)
        {
          g.Cells[static_cast<std::size_t>(j) * g.N + i].push_back(static_cast<std::int64_t>(it));
        }
      }
    }
  }

  static int Clamp(double x, int n)
  {
    return static_cast<int>(std::max(0.0, std::min(static_cast<double>(n - 1), x)));
  }

  // Items whose projected box may contain the ray (a superset; the exact tests decide).
  std::vector<std::int64_t> Candidates(const Ray& ray, bool boundary) const
  {
    const Bins& bins = boundary ? this->FaceBins : this->CellBins;
    const typename Bins::Grid& g = ray.Perspective ? bins.Persp : bins.Parallel;
    std::vector<std::int64_t> out = g.All;
    const double fi = (ray.X - g.X0) / g.DX, fj = (ray.Y - g.Y0) / g.DY;
    // Parallel grids span every box: rays beyond them meet none. Perspective grids span the
    // bulk only: rays beyond them use the (clamped) edge bins.
    const bool inRange = fi >= -1.0 && fj >= -1.0 && fi <= g.N + 1.0 && fj <= g.N + 1.0;
    if (std::isfinite(fi) && std::isfinite(fj) && (ray.Perspective || inRange))
    {
      const auto& list = g.Cells[static_cast<std::size_t>(Clamp(std::floor(fj), g.N)) * g.N +
        Clamp(std::floor(fi), g.N)];
      out.insert(out.end(), list.begin(), list.end());
    }
    return out;
  }

  const std::vector<double>& P;
  const std::vector<std::int64_t>& C;
  bool HasCellIndex = true;
  std::vector<Face> Boundary;
  Bins CellBins, FaceBins;
  // Per-thread tallies of the last query (the scene itself is shared read-only).
  static inline thread_local long long NullSides = 0; // perspective: edges through the eye
  static inline thread_local long long ZeroSides = 0; // side tests that were exact ties
};

} // namespace oracle
} // namespace meraytest

#endif
