#include "EyeLocation.h"

#include "Parallel.h"
#include "Rays.h"

#include <algorithm>

namespace meray
{
namespace detail
{

namespace
{
// The cells holding the eye (in id order) grouped by face adjacency: cells of one part around
// the eye (on a face, edge or vertex) are face-connected through cells holding it; unconnected
// parts overlapping at the eye form separate groups, and each gets its walk. Groups are
// separated by -1.
std::vector<std::int64_t> GroupByAdjacency(
  const UnstructuredMesh& mesh, const std::vector<std::int64_t>& found)
{
  const std::size_t n = found.size();
  std::vector<std::size_t> root(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    root[k] = k;
  }
  auto find = [&root](std::size_t k)
  {
    while (root[k] != k)
    {
      k = root[k] = root[root[k]];
    }
    return k;
  };
  for (std::size_t k = 0; k < n; ++k)
  {
    const int faces = GetShapeFaces(mesh.GetCellShape(found[k]))->Faces;
    for (int f = 0; f < faces; ++f)
    {
      const std::int64_t other = mesh.GetNeighbor(found[k], f);
      const auto it = std::lower_bound(found.begin(), found.end(), other);
      if (other >= 0 && it != found.end() && *it == other)
      {
        root[find(k)] = find(static_cast<std::size_t>(it - found.begin()));
      }
    }
  }
  std::vector<std::int64_t> cells;
  for (std::size_t g = 0; g < n; ++g)
  {
    if (find(g) != g)
    {
      continue;
    }
    if (!cells.empty())
    {
      cells.push_back(-1);
    }
    for (std::size_t k = 0; k < n; ++k)
    {
      if (find(k) == g)
      {
        cells.push_back(found[k]);
      }
    }
  }
  return cells;
}
} // namespace

std::vector<std::int64_t> LocateEye(const Context& ctx, int threads)
{
  // Cheap rejection first: outside the points' bounding box the eye is in no cell.
  const std::int64_t nPoints = ctx.Mesh->GetNumberOfPoints();
  double lo[3] = { Infinity, Infinity, Infinity },
         hi[3] = { -Infinity, -Infinity, -Infinity };
  for (std::int64_t p = 0; p < nPoints; ++p)
  {
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = std::min(lo[k], ctx.ViewPoint(p)[k]);
      hi[k] = std::max(hi[k], ctx.ViewPoint(p)[k]);
    }
  }
  for (int k = 0; k < 3; ++k)
  {
    if (!(lo[k] <= 0.0 && 0.0 <= hi[k]))
    {
      return {};
    }
  }
  // The cells that contain the eye (exact tests, boundary included), in id order. A
  // tetrahedron holds it when it is on the inner side of (or on) each face. Other cells may be
  // non-convex: the forward ray from the eye (u = v = 0, the walk's predicates) crosses
  // their surface an odd number of times in front of the eye when it is inside, and meets it
  // at depth 0 when it is on the surface.
  const std::int64_t nCells = ctx.NumberOfCells;
  const std::vector<std::int64_t> cells = ParallelCollect<std::int64_t>(nCells, threads,
    [&](std::int64_t c, std::int64_t& cell)
    {
      const double origin[3] = { 0.0, 0.0, 0.0 };
      const std::int64_t* cp = ctx.CellPoints(c);
      const int shape = ctx.Shape(c);
      const ShapeFaces& faces = *GetShapeFaces(shape);
      bool inside = true;
      for (int a = 0; a < 3 && inside; ++a)
      {
        double lo = Infinity, hi = -Infinity;
        for (int k = 0; k < faces.Points; ++k)
        {
          lo = std::min(lo, ctx.ViewPoint(cp[k])[a]);
          hi = std::max(hi, ctx.ViewPoint(cp[k])[a]);
        }
        inside = lo <= 0.0 && 0.0 <= hi;
      }
      if (inside && shape == ShapeTetra)
      {
        for (int f = 0; f < 4 && inside; ++f)
        {
          const double* a = ctx.ViewPoint(cp[TetFaceVertices[f][0]]);
          const double* b = ctx.ViewPoint(cp[TetFaceVertices[f][1]]);
          const double* d = ctx.ViewPoint(cp[TetFaceVertices[f][2]]);
          const int orientation = Orient3DSign(a, b, d, ctx.ViewPoint(cp[f]));
          const int sign = Orient3DSign(a, b, d, origin);
          inside = orientation != 0 && (sign == 0 || sign == orientation);
        }
      }
      else if (inside)
      {
        PredicateCounters counters;
        int ahead = 0;
        bool onSurface = false;
        for (int t = 0; t < TriangleSlots(faces) && !onSurface; ++t)
        {
          std::int64_t ids[3];
          if (!CellTriangleIds(ctx, c, t, ids))
          {
            continue;
          }
          int s[3];
          for (int k = 0; k < 3; ++k)
          {
            const std::int64_t a = ids[k], b = ids[(k + 1) % 3];
            double value;
            s[k] = PerspectiveRay{ 0.0, 0.0 }.Side(
              ctx.ViewPoint(a), ctx.ViewPoint(b), a, b, value, counters);
          }
          if (s[0] != s[1] || s[1] != s[2])
          {
            continue;
          }
          double det;
          const int detSign =
            Det3Sign(ctx.ViewPoint(ids[0]), ctx.ViewPoint(ids[1]), ctx.ViewPoint(ids[2]), det);
          onSurface = detSign == 0;
          ahead += detSign == s[0] ? 1 : 0;
        }
        inside = onSurface || ahead % 2 == 1;
      }
      cell = c;
      return inside;
    });
  return GroupByAdjacency(*ctx.Mesh, cells);
}

} // namespace detail
} // namespace meray
