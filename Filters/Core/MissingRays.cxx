#include "MissingRays.h"

#include "Parallel.h"
#include "Rays.h"
#include "WalkContext.h"

#include <algorithm>
#include <cmath>

namespace meray
{
namespace detail
{
namespace
{

// Pixel bounds are padded by two pixels plus this fraction of the magnitudes involved: far
// above the few ulps the projection and the pixels' ray coordinates are rounded by, so no
// crossing falls outside them (the exact sides decide; the bounds only select candidates).
constexpr double BoundSlack = 1e-10;

struct ProjectedTriangle
{
  std::int64_t Ids[3];
  int Sign;                    // exact projected orientation: the sides of a crossing ray
  std::int32_t I0, I1, J0, J1; // inclusive pixel bounds, clamped to the image
  bool Everywhere;             // perspective: spans the eye plane, tested at every pixel
};

// The exact projected orientation of a triangle (0: seen edge-on, or perspective with its
// plane through the eye: crossed by no ray).
int ProjectedSign(const View& view, const double* a, const double* b, const double* c)
{
  double unused;
  return view.Type == Projection::Parallel ? Orient2DSign(a, b, c, unused)
                                           : Det3Sign(a, b, c, unused);
}

// Padded pixel range [lo, hi] of ray coordinates [xmin, xmax] along one image axis (origin
// x0, step dx, `size` pixels), clamped in double before any cast; false when it misses the
// image. Bounds that are not finite (a vertex projected from just in front of the eye
// overflows) give the whole image.
bool PixelRange(double xmin, double xmax, double x0, double dx, double offset, int size,
  std::int32_t& lo, std::int32_t& hi)
{
  double f0 = (xmin - x0) / dx - offset, f1 = (xmax - x0) / dx - offset;
  if (f0 > f1)
  {
    std::swap(f0, f1);
  }
  const double pad = 2.0 +
    BoundSlack *
      ((std::max(std::fabs(xmin), std::fabs(xmax)) + std::fabs(x0)) / std::fabs(dx) +
        std::max(std::fabs(f0), std::fabs(f1)));
  if (!std::isfinite(f0) || !std::isfinite(f1) || !std::isfinite(pad))
  {
    lo = 0;
    hi = size - 1;
    return true;
  }
  f0 = std::max(f0 - pad, 0.0);
  f1 = std::min(f1 + pad, static_cast<double>(size - 1));
  if (!(f0 <= f1))
  {
    return false;
  }
  lo = static_cast<std::int32_t>(std::floor(f0));
  hi = static_cast<std::int32_t>(std::ceil(f1));
  return true;
}

// The triangle of boundary face `key` and its padded pixel bounds as the view sees it (its
// projected orientation not yet taken); false when no ray of the view can cross it.
bool ProjectBounds(const Context& ctx, const View& view, FaceKey key, ProjectedTriangle& tri)
{
  if (!CellTriangleIds(ctx, key / ctx.KeyStride, static_cast<int>(key % ctx.KeyStride), tri.Ids))
  {
    return false;
  }
  const double* p[3] = { ctx.ViewPoint(tri.Ids[0]), ctx.ViewPoint(tri.Ids[1]),
    ctx.ViewPoint(tri.Ids[2]) };
  tri.Everywhere = false;
  double x[3], y[3];
  if (view.Type == Projection::Perspective)
  {
    const int ahead = (p[0][2] > 0.0) + (p[1][2] > 0.0) + (p[2][2] > 0.0);
    if (ahead == 0)
    {
      return false; // a crossing in front of the eye has depth > 0
    }
    if (ahead < 3)
    {
      tri.Everywhere = true;
      tri.I0 = tri.J0 = 0;
      tri.I1 = view.Width - 1;
      tri.J1 = view.Height - 1;
      return true;
    }
    for (int k = 0; k < 3; ++k)
    {
      x[k] = p[k][0] / p[k][2];
      y[k] = p[k][1] / p[k][2];
    }
  }
  else
  {
    for (int k = 0; k < 3; ++k)
    {
      x[k] = p[k][0];
      y[k] = p[k][1];
    }
  }
  return PixelRange(std::min(x[0], std::min(x[1], x[2])), std::max(x[0], std::max(x[1], x[2])),
           view.X0, view.DX, view.PixelOffset, view.Width, tri.I0, tri.I1) &&
    PixelRange(std::min(y[0], std::min(y[1], y[2])), std::max(y[0], std::max(y[1], y[2])), view.Y0,
      view.DY, view.PixelOffset, view.Height, tri.J0, tri.J1);
}

// Its exact projected orientation, into tri.Sign; false when it is seen edge-on.
bool Orient(const Context& ctx, const View& view, ProjectedTriangle& tri)
{
  tri.Sign = ProjectedSign(
    view, ctx.ViewPoint(tri.Ids[0]), ctx.ViewPoint(tri.Ids[1]), ctx.ViewPoint(tri.Ids[2]));
  return tri.Sign != 0;
}

bool Project(const Context& ctx, const View& view, FaceKey key, ProjectedTriangle& tri)
{
  return ProjectBounds(ctx, view, key, tri) && Orient(ctx, view, tri);
}

// Whether `ray` crosses the triangle before depth tLimit (exact sides; the depth from their
// barycentric weights, as an entry's).
template <class Ray>
bool Crosses(const Context& ctx, const Ray& ray, const ProjectedTriangle& tri, double tLimit,
  PredicateCounters& counters)
{
  const std::int64_t* ids = tri.Ids;
  const double* p[3] = { ctx.ViewPoint(ids[0]), ctx.ViewPoint(ids[1]), ctx.ViewPoint(ids[2]) };
  double v[3];
  if (ray.Side(p[0], p[1], ids[0], ids[1], v[0], counters) != tri.Sign ||
    ray.Side(p[1], p[2], ids[1], ids[2], v[1], counters) != tri.Sign ||
    ray.Side(p[2], p[0], ids[2], ids[0], v[2], counters) != tri.Sign)
  {
    return false;
  }
  if (tLimit == Infinity)
  {
    return true;
  }
  const double w0 = std::max(0.0, tri.Sign * v[1]), w1 = std::max(0.0, tri.Sign * v[2]);
  const double w2 = std::max(0.0, tri.Sign * v[0]);
  const double sum = w0 + w1 + w2;
  const double t = sum > 0.0 && std::isfinite(sum)
    ? (w0 * p[0][2] + w1 * p[1][2] + w2 * p[2][2]) / sum
    : std::min(p[0][2], std::min(p[1][2], p[2][2]));
  return t < tLimit;
}

// The projected triangles binned into a uniform grid of Cell x Cell pixels (CSR).
struct TriangleGrid
{
  std::vector<ProjectedTriangle> Triangles;
  std::vector<std::int32_t> Everywhere;
  std::vector<std::int64_t> Offsets;
  std::vector<std::int32_t> Items;
  int Cell = 1, CellsX = 1, CellsY = 1;

  // Only the triangles whose pixel bounds hold an unwalked pixel: no other can cover one
  // (Covered tests a triangle at the pixels of its bounds only). In a frame that walked most
  // of its pixels that is a small part of the boundary: no scratch the size of the boundary.
  void Build(const Context& ctx, const View& view, const FaceKeyList& faces,
    const UnwalkedPixels& unwalked, int threads)
  {
    this->Triangles =
      ParallelCollect<ProjectedTriangle>(static_cast<std::int64_t>(faces.size()), threads,
        [&](std::int64_t k, ProjectedTriangle& tri)
        {
          return ProjectBounds(ctx, view, faces[k], tri) &&
            unwalked.Any(tri.I0, tri.I1, tri.J0, tri.J1) && Orient(ctx, view, tri);
        });
    // About one triangle per grid cell, cells of 2 to 64 pixels on a side.
    const double pixels = static_cast<double>(view.Width) * view.Height;
    const double perCell =
      pixels / std::max<double>(1.0, static_cast<double>(this->Triangles.size()));
    this->Cell = static_cast<int>(std::min(64.0, std::max(2.0, std::floor(std::sqrt(perCell)))));
    this->CellsX = (view.Width + this->Cell - 1) / this->Cell;
    this->CellsY = (view.Height + this->Cell - 1) / this->Cell;
    const std::int64_t cells = static_cast<std::int64_t>(this->CellsX) * this->CellsY;
    this->Offsets.assign(cells + 1, 0);
    for (std::size_t k = 0; k < this->Triangles.size(); ++k)
    {
      if (this->Triangles[k].Everywhere)
      {
        this->Everywhere.push_back(static_cast<std::int32_t>(k));
      }
    }
    // Each thread bins into its own rows of grid cells, taking the triangles in order, so that
    // every cell lists its triangles in increasing order whatever the threads.
    auto forCellsInRows = [&](int gy0, int gy1, auto&& body)
    {
      for (std::size_t k = 0; k < this->Triangles.size(); ++k)
      {
        const ProjectedTriangle& tri = this->Triangles[k];
        if (tri.Everywhere)
        {
          continue;
        }
        const int y0 = std::max(gy0, tri.J0 / this->Cell);
        const int y1 = std::min(gy1 - 1, tri.J1 / this->Cell);
        for (int gy = y0; gy <= y1; ++gy)
        {
          for (int gx = tri.I0 / this->Cell; gx <= tri.I1 / this->Cell; ++gx)
          {
            body(static_cast<std::int64_t>(gy) * this->CellsX + gx, k);
          }
        }
      }
    };
    ParallelForBlocks(this->CellsY, threads,
      [&](std::int64_t gy0, std::int64_t gy1, int)
      {
        forCellsInRows(static_cast<int>(gy0), static_cast<int>(gy1),
          [&](std::int64_t g, std::size_t) { ++this->Offsets[g + 1]; });
      });
    for (std::int64_t g = 0; g < cells; ++g)
    {
      this->Offsets[g + 1] += this->Offsets[g];
    }
    this->Items.resize(this->Offsets[cells]);
    std::vector<std::int64_t> fill(this->Offsets.begin(), this->Offsets.end() - 1);
    ParallelForBlocks(this->CellsY, threads,
      [&](std::int64_t gy0, std::int64_t gy1, int)
      {
        forCellsInRows(static_cast<int>(gy0), static_cast<int>(gy1),
          [&](std::int64_t g, std::size_t k)
          { this->Items[fill[g]++] = static_cast<std::int32_t>(k); });
      });
  }

  template <class Ray>
  bool Covered(const Context& ctx, const View& view, int i, int j, double tLimit,
    PredicateCounters& counters) const
  {
    const Ray ray = MakeRay<Ray>(view, i, j);
    const std::int64_t g =
      static_cast<std::int64_t>(j / this->Cell) * this->CellsX + i / this->Cell;
    for (std::int64_t k = this->Offsets[g]; k < this->Offsets[g + 1]; ++k)
    {
      const ProjectedTriangle& tri = this->Triangles[this->Items[k]];
      if (i >= tri.I0 && i <= tri.I1 && j >= tri.J0 && j <= tri.J1 &&
        Crosses(ctx, ray, tri, tLimit, counters))
      {
        return true;
      }
    }
    for (std::int32_t k : this->Everywhere)
    {
      if (Crosses(ctx, ray, this->Triangles[k], tLimit, counters))
      {
        return true;
      }
    }
    return false;
  }
};

template <class Ray>
std::uint64_t CountWith(const Context& ctx, const View& view, const TriangleGrid& grid,
  const std::uint8_t* walked, const double* depthLimit, int threads)
{
  std::vector<std::uint64_t> missing(threads, 0);
  ParallelForDynamic(view.Height, threads,
    [&](std::int64_t j, int thread)
    {
      PredicateCounters counters; // not the frame's: this check is no part of the render
      for (int i = 0; i < view.Width; ++i)
      {
        const std::int64_t pixel = j * view.Width + i;
        if (walked[pixel])
        {
          continue;
        }
        const double tLimit = depthLimit ? depthLimit[pixel] : Infinity;
        if (grid.Covered<Ray>(ctx, view, i, static_cast<int>(j), tLimit, counters))
        {
          ++missing[thread];
        }
      }
    });
  std::uint64_t total = 0;
  for (std::uint64_t m : missing)
  {
    total += m;
  }
  return total;
}

} // namespace

void UnwalkedPixels::Build(const std::uint8_t* walked, int width, int height, int threads)
{
  this->Stride = static_cast<std::int64_t>(width) + 1;
  this->Sums.assign(this->Stride * (static_cast<std::int64_t>(height) + 1), 0);
  std::uint32_t* sums = this->Sums.data();
  const std::int64_t stride = this->Stride;
  ParallelForBlocks(height, threads,
    [&](std::int64_t j0, std::int64_t j1, int)
    {
      for (std::int64_t j = j0; j < j1; ++j)
      {
        const std::uint8_t* row = walked + j * width;
        std::uint32_t* out = sums + (j + 1) * stride + 1;
        std::uint32_t run = 0;
        for (int i = 0; i < width; ++i)
        {
          run += row[i] == 0 ? 1u : 0u;
          out[i] = run;
        }
      }
    });
  ParallelForBlocks(width, threads,
    [&](std::int64_t i0, std::int64_t i1, int)
    {
      for (std::int64_t j = 1; j <= height; ++j)
      {
        std::uint32_t* out = sums + j * stride;
        const std::uint32_t* above = out - stride;
        for (std::int64_t i = i0 + 1; i <= i1; ++i)
        {
          out[i] += above[i];
        }
      }
    });
}

std::uint32_t UnwalkedPixels::Count(int i0, int i1, int j0, int j1) const
{
  const std::uint32_t* s = this->Sums.data();
  const std::int64_t a = static_cast<std::int64_t>(j0) * this->Stride;
  const std::int64_t b = (static_cast<std::int64_t>(j1) + 1) * this->Stride;
  return s[b + i1 + 1] - s[a + i1 + 1] - s[b + i0] + s[a + i0];
}

std::uint64_t CountMissingRays(const Context& ctx, const View& view,
  const FaceKeyList& faces, const std::uint8_t* walked, const double* depthLimit,
  int threads)
{
  const std::int64_t pixels = static_cast<std::int64_t>(view.Width) * view.Height;
  if (std::find(walked, walked + pixels, 0) == walked + pixels)
  {
    return 0; // every pixel walked (e.g. the eye inside the mesh)
  }
  UnwalkedPixels unwalked;
  unwalked.Build(walked, view.Width, view.Height, threads);
  TriangleGrid grid;
  grid.Build(ctx, view, faces, unwalked, threads);
  return view.Type == Projection::Parallel
    ? CountWith<OrthoRay>(ctx, view, grid, walked, depthLimit, threads)
    : CountWith<PerspectiveRay>(ctx, view, grid, walked, depthLimit, threads);
}

bool RayCrossesFaces(const Context& ctx, const View& view, int i, int j,
  const FaceKeyList& faces, double tLimit)
{
  PredicateCounters counters;
  for (FaceKey key : faces)
  {
    ProjectedTriangle tri;
    if (!Project(ctx, view, key, tri))
    {
      continue;
    }
    const bool crosses = view.Type == Projection::Parallel
      ? Crosses(ctx, MakeRay<OrthoRay>(view, i, j), tri, tLimit, counters)
      : Crosses(ctx, MakeRay<PerspectiveRay>(view, i, j), tri, tLimit, counters);
    if (crosses)
    {
      return true;
    }
  }
  return false;
}

} // namespace detail
} // namespace meray
