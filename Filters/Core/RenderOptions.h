/**
 * @file RenderOptions.h
 * @brief How a frame is rendered: traversal mode, integrator, interpolation, limits.
 *
 * Modes: EME computes each exit point from the barycentric weights the edge tests produce.
 * ME spends memory on what the walk reads: in a tetrahedral mesh a 32-byte record per cell
 * (point ids and neighbours) and per point (view position and scalar), with EME's arithmetic
 * and so EME's image bit for bit; in other meshes a lazily filled cache of face parameters
 * (per face, the depth as an affine function of the ray coordinates), created the first time a
 * ray tests the face and updated in place when the view changes.
 */
#ifndef meray_RenderOptions_h
#define meray_RenderOptions_h

#include "Integrator.h"

#include <cstdint>
#include <functional>

namespace meray
{

enum class TraversalMode
{
  ME = 0, ///< per-cell and per-point records (tetrahedra) or cached face parameters: more memory
  EME = 1 ///< no face storage, everything recomputed on use
};

/// How the scalar varies along a ray inside a cell that is not a tetrahedron.
enum class CellInterpolation
{
  /// The thesis: interpolated linearly on the entry and exit triangles, linear in between.
  Faces = 0,
  /// The cell's own interpolation (trilinear in hexahedra), sub-stepped adaptively until the
  /// scalar is linear along each piece within CellTolerance.
  Native = 1
};

struct RenderOptions
{
  TraversalMode Mode = TraversalMode::EME;
  IntegratorType Integrator = IntegratorType::Linear;
  double MaxOpacity = 1.0; ///< rays stop once their opacity reaches this
  int NumberOfThreads = 0; ///< 0: all hardware threads
  int TileSize = 16;
  CellInterpolation Interpolation = CellInterpolation::Faces;
  /// Native interpolation: largest deviation from linearity per piece, as a fraction of the
  /// transfer function's scalar range (0: always subdivide CellMaxDepth times).
  double CellTolerance = 1e-3;
  int CellMaxDepth = 3; ///< trisections per cell, in [0, 8]: at most 3^(depth+1) pieces
  /// Optional per-pixel depth limit (row-major, Width x Height, in t units): rays stop there.
  const double* DepthLimit = nullptr;
  /// Optional per-pixel start depth (the same layout and units): the cells in front of it are
  /// walked but not integrated, so each ray adds exactly its part in [DepthStart, DepthLimit).
  /// Renders of disjoint depth ranges (a distributed render's regions) composite to the whole.
  const double* DepthStart = nullptr;
  /// The table IntegratorType::PreIntegrated looks up (required by that integrator only).
  const PreIntegrationTable* PreIntegration = nullptr;
  /// Empty-space skipping: cells whose scalars all lie where the attenuation is zero (and
  /// flat tetrahedra) are neither walked nor integrated; rays enter and re-enter the visible
  /// cells at their faces shared with the others, as at the boundary of a non-convex mesh.
  /// Exact: those cells add nothing. Render() walks every cell when it is asked for path
  /// lengths (they are geometric); TraceRay() lists the visible cells only. Off by default in
  /// the core (path-length studies see every cell); vtkMERayVolumeMapper turns it on.
  bool SkipEmptyCells = false;
  /// Optional progress callback, called on the calling thread only (observers need no locks)
  /// with the fraction of image tiles done: increasing, about every 1 % of the tiles, and 1
  /// once every ray is done. Returning false aborts the frame: the other threads stop before
  /// their next tile, Render() returns false and Error() says it was aborted; the image is then
  /// incomplete, but the renderer's state is not, so the next Render() is whole. Empty: never
  /// called, and the tile loop does no progress work at all.
  std::function<bool(double)> Progress;
  /// The vectorised tetrahedral walk (four rays at once) where the CPU has AVX2 and FMA and
  /// the mesh is all tetrahedra with point scalars; it gives the scalar walk's image bit for
  /// bit. Elsewhere, or false, the scalar walk runs; FrameStatistics::Walk says which ran.
  bool Vectorized = true;
  /// With Vectorized: eight rays at once where the CPU also has AVX-512 (F and DQ), the same
  /// image again; false keeps the four-lane AVX2 walk.
  bool WideVectors = true;
  /// Counts missing rays (FrameStatistics::MissingRays): after the rays, every pixel not
  /// walked is tested on an independent path (MissingRays.h) for whether its ray crosses the
  /// boundary of the walked cells in front of its depth limit. Costs a grid over the boundary
  /// triangles and exact side tests at the unwalked pixels near the silhouette (a small part
  /// of a frame: docs/robustness.md).
  bool CountMissingRays = true;
  /// ME in a tetrahedral mesh: the most bytes its cell and point records may take (32 each a
  /// cell and a point); beyond it the walk reads the mesh's own arrays, as EME does (the same
  /// image at EME's speed) and FrameStatistics::DeclinedRecordBytes says so. -1: three
  /// quarters of the memory available when they are built (AvailableMemory.h), so that ME
  /// never runs the machine out of memory where EME fits. 0: never.
  std::int64_t RecordMemoryLimit = -1;
  /// Testing only: boundary triangles (cell * the mesh's key stride + triangle slot) for which this returns
  /// true get no entries, so that tests can show rays vanishing and the missing-ray count
  /// seeing them. Empty in every real use.
  std::function<bool(std::int64_t)> DropEntryFaceForTesting; // given a FaceKey
};

} // namespace meray

#endif
