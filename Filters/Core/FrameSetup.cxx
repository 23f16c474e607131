#include "FrameSetup.h"

#include "Parallel.h"

namespace meray
{
namespace detail
{

bool MakeFrontFace(
  const Context& ctx, const View& view, FaceKey cellFace, bool bounded, FrontFace& ff)
{
  const std::int64_t cell = cellFace / ctx.KeyStride;
  std::int64_t ids[3];
  int inner;
  if (!CellTriangleIds(ctx, cell, static_cast<int>(cellFace % ctx.KeyStride), ids, &inner))
  {
    return false;
  }
  const double* a = ctx.ViewPoint(ids[0]);
  const double* b = ctx.ViewPoint(ids[1]);
  const double* c = ctx.ViewPoint(ids[2]);
  // The sign a ray crosses the triangle with when it enters the cell. A tetrahedron's inner
  // vertex tells; other cells may be non-convex (a warped quad folds towards its cell), so
  // one vertex off the face can lie on its outer side: their triangles are consistently
  // oriented, and the cell's volume tells for all of them (as for StartInside).
  int omega = ctx.Shape(cell) == ShapeTetra
    ? Orient3DSign(a, b, c, ctx.ViewPoint(ctx.CellPoints(cell)[inner]))
    : EnteringSign(ctx, cell);
  // Rays cross the face with the sign of its projected orientation; back faces go.
  double unused;
  int projected;
  if (view.Type == Projection::Parallel)
  {
    projected = Orient2DSign(a, b, c, unused);
  }
  else
  {
    projected = Det3Sign(a, b, c, unused);
  }
  // Flatness is decided on the input coordinates: the view transform's rounding turns a flat
  // cell into a sliver of arbitrary orientation, whose "front" faces may then be the ones it
  // shares with the mesh below it (no entry: the mesh behind it was missed).
  // (With empty-space skipping flat tetrahedra are skipped cells: none is asked about. Other
  // flat cells are not skipped.)
  if (omega != 0 &&
    (ctx.Shape(cell) == ShapeTetra
        ? !ctx.Visible && (ctx.DataF || ctx.DataD) && ctx.IsFlatTetra(cell)
        : IsFlatCell(ctx, cell)))
  {
    omega = 0;
  }
  if (omega == 0)
  {
    // A flat (zero-volume) boundary cell has no inside: a ray crossing its face passes at
    // once through its other face covering that point, into what lies behind (or out again).
    // Every ray crossing the face enters it; the walk then leaves it at the same depth
    // (spurious walks of rays leaving the mesh there add no length). Skipping it instead hid
    // the mesh behind a flat boundary layer (TestRobustnessRegressions test12, and the fuzzer's flat
    // boundary layers).
    if (projected == 0)
    {
      return false;
    }
    omega = projected;
  }
  if (projected != 0 && projected != omega)
  {
    return false;
  }
  // Perspective: a plane through the eye is crossed by no perturbed ray away from the eye
  // (a ray starting on it is LocateEye's business), so such faces are never entries.
  if (view.Type == Projection::Perspective && projected == 0)
  {
    return false;
  }
  double xmin, xmax, ymin, ymax;
  bool full = !bounded;
  if (full)
  {
    xmin = xmax = ymin = ymax = 0.0;
  }
  else if (view.Type == Projection::Parallel)
  {
    xmin = std::min(a[0], std::min(b[0], c[0]));
    xmax = std::max(a[0], std::max(b[0], c[0]));
    ymin = std::min(a[1], std::min(b[1], c[1]));
    ymax = std::max(a[1], std::max(b[1], c[1]));
  }
  else if (a[2] > 0.0 && b[2] > 0.0 && c[2] > 0.0)
  {
    const double ua = a[0] / a[2], ub = b[0] / b[2], uc = c[0] / c[2];
    const double va = a[1] / a[2], vb = b[1] / b[2], vc = c[1] / c[2];
    xmin = std::min(ua, std::min(ub, uc));
    xmax = std::max(ua, std::max(ub, uc));
    ymin = std::min(va, std::min(vb, vc));
    ymax = std::max(va, std::max(vb, vc));
  }
  else if (a[2] <= 0.0 && b[2] <= 0.0 && c[2] <= 0.0)
  {
    return false; // entirely behind the eye
  }
  else
  {
    full = true; // crosses the eye plane: test every pixel
    xmin = xmax = ymin = ymax = 0.0;
  }
  ff.SetCellFace(cellFace);
  ff.Omega = static_cast<std::int8_t>(omega);
  if (full)
  {
    ff.I0 = 0;
    ff.I1 = static_cast<std::uint16_t>(view.Width - 1);
    ff.J0 = 0;
    ff.J1 = static_cast<std::uint16_t>(view.Height - 1);
  }
  else
  {
    // Pixel bounds: the exact entry test decides, this only limits work. They are padded by
    // one pixel plus the rounding of the projection and of the pixels' ray coordinates, and
    // clamped to the image in double before any cast: at extreme zooms, or with the eye just
    // in front of a face, the projected box can lie far outside the range of int.
    double fi0 = (xmin - view.X0) / view.DX - view.PixelOffset;
    double fi1 = (xmax - view.X0) / view.DX - view.PixelOffset;
    double fj0 = (ymin - view.Y0) / view.DY - view.PixelOffset;
    double fj1 = (ymax - view.Y0) / view.DY - view.PixelOffset;
    if (fi0 > fi1)
    {
      std::swap(fi0, fi1);
    }
    if (fj0 > fj1)
    {
      std::swap(fj0, fj1);
    }
    const double padI = 1.0 +
      PixelBoundRoundOff *
        ((std::max(std::abs(xmin), std::abs(xmax)) + std::abs(view.X0)) / std::abs(view.DX) +
          std::max(std::abs(fi0), std::abs(fi1)));
    const double padJ = 1.0 +
      PixelBoundRoundOff *
        ((std::max(std::abs(ymin), std::abs(ymax)) + std::abs(view.Y0)) / std::abs(view.DY) +
          std::max(std::abs(fj0), std::abs(fj1)));
    fi0 = std::max(fi0 - padI, -1.0);
    fi1 = std::min(fi1 + padI, static_cast<double>(view.Width));
    fj0 = std::max(fj0 - padJ, -1.0);
    fj1 = std::min(fj1 + padJ, static_cast<double>(view.Height));
    if (!(fi0 <= fi1 && fj0 <= fj1)) // also false for NaN bounds
    {
      return false;
    }
    const int i0 = std::max(0, static_cast<int>(std::ceil(fi0)));
    const int i1 = std::min(view.Width - 1, static_cast<int>(std::floor(fi1)));
    const int j0 = std::max(0, static_cast<int>(std::ceil(fj0)));
    const int j1 = std::min(view.Height - 1, static_cast<int>(std::floor(fj1)));
    if (i0 > i1 || j0 > j1)
    {
      return false;
    }
    ff.I0 = static_cast<std::uint16_t>(i0);
    ff.I1 = static_cast<std::uint16_t>(i1);
    ff.J0 = static_cast<std::uint16_t>(j0);
    ff.J1 = static_cast<std::uint16_t>(j1);
  }
  return true;
}

void FrameSetup::FindFrontFaces(const Context& ctx, const View& view,
  const FaceKeyList& boundary, int threads)
{
  this->Faces = ParallelCollect<FrontFace>(static_cast<std::int64_t>(boundary.size()), threads,
    [&](std::int64_t k, FrontFace& ff) { return MakeFrontFace(ctx, view, boundary[k], true, ff); });
}

void FrameSetup::BinIntoTiles(const View& view, int tileSize)
{
  const int tile = std::max(4, tileSize);
  this->TileSize = tile;
  this->TilesX = (view.Width + tile - 1) / tile;
  this->TilesY = (view.Height + tile - 1) / tile;
  const std::int64_t tiles = this->NumberOfTiles();
  this->TileOffsets.assign(tiles + 1, 0);
  for (const FrontFace& ff : this->Faces)
  {
    for (int ty = ff.J0 / tile; ty <= ff.J1 / tile; ++ty)
    {
      for (int tx = ff.I0 / tile; tx <= ff.I1 / tile; ++tx)
      {
        ++this->TileOffsets[static_cast<std::int64_t>(ty) * this->TilesX + tx + 1];
      }
    }
  }
  for (std::int64_t t = 0; t < tiles; ++t)
  {
    this->TileOffsets[t + 1] += this->TileOffsets[t];
  }
  this->TileFaces.resize(this->TileOffsets[tiles]);
  std::vector<std::int32_t> fill(this->TileOffsets.begin(), this->TileOffsets.end() - 1);
  for (std::size_t k = 0; k < this->Faces.size(); ++k)
  {
    const FrontFace& ff = this->Faces[k];
    for (int ty = ff.J0 / tile; ty <= ff.J1 / tile; ++ty)
    {
      for (int tx = ff.I0 / tile; tx <= ff.I1 / tile; ++tx)
      {
        this->TileFaces[fill[static_cast<std::int64_t>(ty) * this->TilesX + tx]++] =
          static_cast<std::int32_t>(k);
      }
    }
  }
}

} // namespace detail
} // namespace meray
