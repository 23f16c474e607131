/**
 * @file FrameSetup.h
 * @brief What a frame prepares before its rays: the boundary faces rays may enter (and the
 * entry test of one ray against one) and their bins over the image tiles (internal to the
 * renderer; the visible cells are in Visibility.h, the eye's cells in EyeLocation.h).
 */
#ifndef meray_FrameSetup_h
#define meray_FrameSetup_h

#include "Rays.h"
#include "WalkContext.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace meray
{
namespace detail
{

// 16 bytes: the face key in 40 bits (2^35 cells at the wide stride; UnstructuredMesh caps
// them at 2^31), pixel indices 16 bits.
struct FrontFace
{
  std::uint32_t KeyLow;
  std::uint16_t I0, I1, J0, J1; // inclusive pixel bounds
  std::int8_t Omega;            // sign a ray must cross the face with to enter the cell
  std::uint8_t KeyHigh;

  FaceKey CellFace() const { return static_cast<FaceKey>(this->KeyLow) | FaceKey(this->KeyHigh) << 32; }
  void SetCellFace(FaceKey key)
  {
    this->KeyLow = static_cast<std::uint32_t>(key);
    this->KeyHigh = static_cast<std::uint8_t>(key >> 32);
  }
};
static_assert(sizeof(FrontFace) == 16, "a front face is 16 bytes");

// A ray's crossing of a boundary triangle into the mesh. Kept small (32 bytes): the walk
// recomputes the triangle's three edge sides when it starts from it (the same canonical
// evaluations, so the same values).
struct Entry
{
  std::int32_t Pixel;
  std::int32_t Sigma;
  double T, S;
  std::int64_t CellFace; // cell * Context::KeyStride + triangle slot
};

// Tests the ray against boundary face `ff`; on an entering crossing fills `entry`.
template <class Ray>
bool EntryTest(const Context& ctx, const Ray& ray, const FrontFace& ff, Entry& entry,
  PredicateCounters& counters)
{
  std::int64_t ids[3];
  if (ctx.Tetrahedral)
  {
    // Tetrahedral meshes have the narrow stride: a shift and a mask.
    const std::int64_t* cp = ctx.Connectivity + 4 * (ff.CellFace() / NarrowKeyStride);
    const int* face = TetFaceVertices[(ff.CellFace() % NarrowKeyStride) >> 1];
    ids[0] = cp[face[0]], ids[1] = cp[face[1]], ids[2] = cp[face[2]];
  }
  else if (!CellTriangleIds(ctx, ff.CellFace() / ctx.KeyStride,
             static_cast<int>(ff.CellFace() % ctx.KeyStride), ids))
  {
    return false;
  }
  const double* p[3] = { ctx.ViewPoint(ids[0]), ctx.ViewPoint(ids[1]), ctx.ViewPoint(ids[2]) };
  double v[3];
  const int s0 = ray.Side(p[0], p[1], ids[0], ids[1], v[0], counters);
  if (s0 != ff.Omega)
  {
    return false;
  }
  if (ray.Side(p[1], p[2], ids[1], ids[2], v[1], counters) != s0 ||
    ray.Side(p[2], p[0], ids[2], ids[0], v[2], counters) != s0)
  {
    return false;
  }
  const double l0 = std::max(0.0, s0 * v[1]);
  const double l1 = std::max(0.0, s0 * v[2]);
  const double l2 = std::max(0.0, s0 * v[0]);
  const double sum = l0 + l1 + l2;
  double t, s = 0.0;
  if (sum > 0.0 && std::isfinite(sum))
  {
    t = (l0 * p[0][2] + l1 * p[1][2] + l2 * p[2][2]) / sum;
    if (!ctx.CellScalars)
    {
      s = (l0 * ctx.Scalar(ids[0]) + l1 * ctx.Scalar(ids[1]) + l2 * ctx.Scalar(ids[2])) / sum;
    }
  }
  else
  {
    t = std::min(p[0][2], std::min(p[1][2], p[2][2]));
    s = ctx.CellScalars ? 0.0 : ctx.Scalar(ids[0]);
  }
  // A crossing with the entering sign of a face kept by MakeFrontFace is in front of the eye
  // (exactly); only the rounded depth can fall behind it.
  entry.Sigma = s0;
  t = std::max(t, ray.MinimumDepth());
  entry.T = t;
  entry.S = s;
  entry.CellFace = ff.CellFace();
  return true;
}

// Whether boundary face `cellFace` can be entered by some ray of this view, and if so its
// entry record: the sign a ray must cross it with (the cell's orientation seen from the face)
// and, when `bounded`, its pixel bounds (else the whole image).
bool MakeFrontFace(
  const Context& ctx, const View& view, FaceKey cellFace, bool bounded, FrontFace& ff);

inline bool EntryLess(const Entry& a, const Entry& b)
{
  if (a.Pixel != b.Pixel)
  {
    return a.Pixel < b.Pixel;
  }
  if (a.T != b.T)
  {
    return a.T < b.T;
  }
  return a.CellFace < b.CellFace;
}

// One tile of the image: its pixels [I0, I1) x [J0, J1) and the front faces binned to it.
struct Tile
{
  int I0, I1, J0, J1;
  const std::int32_t* Faces; // indices into FrameSetup::Faces
  std::int32_t FaceCount;
  int Width() const { return this->I1 - this->I0; }
  int Pixels() const { return this->Width() * (this->J1 - this->J0); }
};

// The entry faces of the current frame, binned into image tiles (CSR: TileOffsets[t] to
// TileOffsets[t + 1] index TileFaces, which index Faces).
struct FrameSetup
{
  std::vector<FrontFace> Faces;
  std::vector<std::int32_t> TileOffsets;
  std::vector<std::int32_t> TileFaces;
  int TilesX = 0, TilesY = 0, TileSize = 16;

  // The faces of `boundary` some ray of the view may enter, with their pixel bounds.
  void FindFrontFaces(const Context& ctx, const View& view,
    const FaceKeyList& boundary, int threads);
  // Bins Faces into tiles of tileSize^2 pixels (at least 4^2).
  void BinIntoTiles(const View& view, int tileSize);
  std::int64_t NumberOfTiles() const
  {
    return static_cast<std::int64_t>(this->TilesX) * this->TilesY;
  }
  // Tile t (row-major from the bottom row) of BinIntoTiles' view.
  Tile GetTile(std::int64_t t, const View& view) const
  {
    const int tx = static_cast<int>(t % this->TilesX), ty = static_cast<int>(t / this->TilesX);
    const int i0 = tx * this->TileSize, j0 = ty * this->TileSize;
    return { i0, std::min(view.Width, i0 + this->TileSize), j0,
      std::min(view.Height, j0 + this->TileSize),
      this->TileFaces.data() + this->TileOffsets[t],
      this->TileOffsets[t + 1] - this->TileOffsets[t] };
  }
  std::size_t Bytes() const
  {
    return this->Faces.capacity() * sizeof(FrontFace) +
      (this->TileOffsets.capacity() + this->TileFaces.capacity()) * sizeof(std::int32_t);
  }
};

} // namespace detail
} // namespace meray

#endif
