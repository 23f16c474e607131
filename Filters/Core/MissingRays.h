/**
 * @file MissingRays.h
 * @brief The independent count of missing rays: pixels whose ray crosses the boundary but
 * which the frame never walked (internal to the renderer).
 *
 * A ray that never starts is not lost: the walk cannot see it. This check decides coverage
 * on its own path, sharing with the frame only the pixel's ray (MakeRay), the triangles of
 * the boundary faces (CellTriangleIds) and the exact edge-side predicates: not the entry
 * faces' orientation signs, pixel bounds or tile bins (MakeFrontFace, BinIntoTiles), nor the
 * entry lists (EntryTest). The boundary triangles whose padded double pixel bounds (clamped
 * in double) hold an unwalked pixel go into a uniform grid over the image by those bounds;
 * each unwalked pixel tests the triangles of its grid cell with the exact sides of its ray.
 * A triangle whose bounds hold none could cover no pixel the count tests.
 *
 * Covered, with the renderer's tie rules (docs/robustness.md): the perturbed ray crosses a
 * triangle, i.e. its three exact (symbolically perturbed) sides have one sign, which must
 * also be the triangle's exact projected orientation (parallel: orient2d of its x, y;
 * perspective: det[a, b, c], positive along the ray exactly when the crossing lies in front
 * of the eye). A triangle seen edge-on (projected orientation 0, or its plane through the
 * eye) is crossed by no ray, as in the renderer. Either crossing direction counts: a ray
 * crossing the closed boundary of a mesh enters it somewhere (with the eye inside the mesh
 * every pixel is walked anyway). A crossing at or behind the pixel's depth limit is hidden by
 * opaque geometry and does not count.
 */
#ifndef meray_MissingRays_h
#define meray_MissingRays_h

#include "FaceKeyList.h"
#include "View.h"

#include <cstdint>
#include <vector>

namespace meray
{
namespace detail
{
struct Context;

/// The unwalked pixels (walked[pixel] == 0) of a Width x Height image as a summed-area table:
/// how many lie in a rectangle of pixels, in constant time.
class UnwalkedPixels
{
public:
  void Build(const std::uint8_t* walked, int width, int height, int threads);
  /// Unwalked pixels with i0 <= i <= i1 and j0 <= j <= j1 (inclusive, within the image), modulo
  /// 2^32: exact below 2^32 pixels, which only a whole 65536 x 65536 image reaches.
  std::uint32_t Count(int i0, int i1, int j0, int j1) const;
  /// Whether that rectangle holds an unwalked pixel, or may (a rectangle of 2^32 pixels).
  bool Any(int i0, int i1, int j0, int j1) const
  {
    const std::int64_t pixels = (std::int64_t(i1) - i0 + 1) * (std::int64_t(j1) - j0 + 1);
    return pixels >= (std::int64_t(1) << 32) || this->Count(i0, i1, j0, j1) > 0;
  }

private:
  std::vector<std::uint32_t> Sums; // (Width + 1) x (Height + 1), a zero row and column first
  std::int64_t Stride = 1;
};

/// Pixels with walked[pixel] == 0 (row-major, Width x Height) whose ray crosses one of the
/// boundary triangles `faces` (cell * the mesh's key stride + triangle slot) in front of the eye and before
/// its depth limit (`depthLimit`: per pixel, or null).
std::uint64_t CountMissingRays(const Context& ctx, const View& view,
  const FaceKeyList& faces, const std::uint8_t* walked, const double* depthLimit,
  int threads);

/// Whether the ray of pixel (i, j) crosses one of `faces` before depth `tLimit` (every face
/// tested, no grid: for TraceRay).
bool RayCrossesFaces(const Context& ctx, const View& view, int i, int j,
  const FaceKeyList& faces, double tLimit);

} // namespace detail
} // namespace meray

#endif
