/**
 * @file Renderer.h
 * @brief The ME-Ray / EME-Ray image loop over an UnstructuredMesh (VTK-free).
 *
 * Per frame: transform the points into the view frame (only when the view changed), find the
 * boundary faces that rays enter (front-facing, exact orientation tests), bin them into image
 * tiles, and render the tiles in parallel. In a tile, every pixel centre inside an entry face
 * (exact edge tests, the same predicate as the walk) gets an entry; a pixel's entries sorted by
 * depth are its entry list. The ray walks from the nearest entry from cell to face neighbour,
 * choosing each exit face with the edge-side predicates of ExactPredicates.h, and re-enters at
 * the next entry after leaving the mesh. Entries nearer than the current exit start a second
 * walk that is composited interleaved in depth order (overlapping, unconnected parts).
 *
 * View frame: x right, y up, z the depth along the view direction. Parallel projection: the ray
 * of pixel (i, j) is x = X0 + (i + PixelOffset) DX, y = Y0 + (j + PixelOffset) DY, towards +z.
 * Perspective: the eye is at the origin and the ray has direction (u, v, 1), with u, v given by
 * the same formulas; depth t is then the eye-space z and lengths are scaled by |(u, v, 1)|.
 *
 * Modes: EME computes each exit point from the barycentric weights the edge tests produce.
 * ME additionally keeps a lazily filled cache of face parameters (per face, the depth and
 * scalar as affine functions of the ray coordinates), created the first time a ray tests the
 * face and updated in place when the view changes.
 */
#ifndef meray_Renderer_h
#define meray_Renderer_h

#include "ExactPredicates.h"
#include "Integrator.h"
#include "TransferFunction.h"
#include "UnstructuredMesh.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace meray
{

enum class Projection
{
  Parallel = 0,
  Perspective = 1
};

enum class TraversalMode
{
  ME = 0, ///< lazily cached face parameters (faster on repeated faces, more memory)
  EME = 1 ///< no face storage, everything recomputed on use
};

/// Where the rays are: image size, pixel-to-ray mapping and the data-to-view transform.
struct View
{
  Projection Type = Projection::Parallel;
  int Width = 0;
  int Height = 0;
  double X0 = 0.0, DX = 1.0, Y0 = 0.0, DY = 1.0;
  double PixelOffset = 0.5; ///< 0.5: rays through pixel centres
  /// Row-major 4x4 affine transform from data coordinates to the view frame.
  double DataToView[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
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
  /// The table IntegratorType::PreIntegrated looks up (required by that integrator only).
  const PreIntegrationTable* PreIntegration = nullptr;
  /// Empty-space skipping: cells whose scalars all lie where the attenuation is zero (and
  /// flat tetrahedra) are neither walked nor integrated; rays enter and re-enter the visible
  /// cells at their faces shared with the others, as at the boundary of a non-convex mesh.
  /// Exact: those cells add nothing. Render() walks every cell when it is asked for path
  /// lengths (they are geometric); TraceRay() lists the visible cells only. Off by default in
  /// the core (path-length studies see every cell); vtkMERayVolumeMapper turns it on.
  bool SkipEmptyCells = false;
};

/// What one frame did and cost.
struct FrameStatistics
{
  std::uint64_t Rays = 0;       ///< pixels with at least one entry
  std::uint64_t Entries = 0;    ///< (pixel, entry face) pairs
  std::uint64_t Steps = 0;      ///< cells traversed
  std::uint64_t CellPieces = 0; ///< native interpolation: pieces integrated in non-tetrahedra
  std::uint64_t InverseMapFailures = 0; ///< native interpolation: Newton did not converge
  std::uint64_t LostRays = 0;           ///< walks that found no exit (must stay 0)
  std::uint64_t Reentries = 0;          ///< walks started after the first on the same ray
  std::uint64_t Overlaps = 0;           ///< entries met while another walk was active
  std::uint64_t FrontFaces = 0;         ///< boundary faces rays may enter this frame
  /// Empty-space skipping: cells walked and integrated (-1: skipping off or path lengths
  /// asked for, every cell is), and whether this frame recomputed them (new transfer
  /// function, scalars, points or mesh).
  std::int64_t VisibleCells = -1;
  bool RebuiltVisibility = false;
  PredicateCounters Predicates;
  bool TransformedPoints = false; ///< the view changed and the points were re-projected
  bool UpdatedFaceCache = false;  ///< ME face records were updated for a new view
  std::int64_t EyeCell = -1;      ///< perspective: the cell holding the eye, or -1
  std::size_t EntryBytes = 0;     ///< peak bytes of per-tile entry lists and face bins
  double SetupSeconds = 0.0, RaySeconds = 0.0;
};

/// One piece of a traced ray, for tests and diagnostics.
struct RaySegment
{
  std::int64_t Cell;
  double T0, T1; ///< depth interval
  double S0, S1; ///< scalar at both ends
};

class Renderer
{
public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Mesh and arrays are referenced, not copied. Setting any of them drops derived state.
  void SetMesh(const UnstructuredMesh* mesh);
  void SetPoints(const float* xyz);
  void SetPoints(const double* xyz);
  /// Scalars per point (interpolated) or per cell (constant); float or double.
  void SetScalars(const float* values, bool perCell);
  void SetScalars(const double* values, bool perCell);
  void SetTransferFunction(const TransferFunction* tf) { this->Function = tf; }

  /// Call when the point coordinates or scalar values changed in place.
  void PointsModified();
  void ScalarsModified();

  /// Renders RGBA (premultiplied, row-major from the bottom row, Width x Height x 4).
  /// `pathLength` (optional, Width x Height) receives the length of each ray inside the mesh.
  bool Render(const View& view, const RenderOptions& options, float* rgba, float* pathLength);

  /// Traces the single ray of pixel (i, j) and lists its segments in compositing order.
  bool TraceRay(const View& view, const RenderOptions& options, int i, int j,
    std::vector<RaySegment>& segments, double rgba[4], double& pathLength);

  const FrameStatistics& GetLastFrameStatistics() const { return this->Statistics; }
  const std::string& Error() const { return this->ErrorMessage; }

  /// Bytes held between frames: view-space points, the ME face cache.
  std::size_t GetViewPointBytes() const;
  std::size_t GetFaceCacheBytes() const;
  /// Empty-space skipping: the visible-cell mask and the faces where rays enter them.
  std::size_t GetVisibilityBytes() const;
  /// Faces whose parameters the ME cache holds.
  std::int64_t GetCachedFaceCount() const;
  /// Releases the ME face cache (e.g. when switching to EME).
  void ReleaseFaceCache();

  struct FaceCache;
  struct FrameSetup;
  struct Visibility;

private:
  bool Prepare(const View& view, const RenderOptions& options);
  // The cells containing the perspective eye (the view frame's origin); empty if outside.
  std::vector<std::int64_t> LocateEye(int threads) const;
  // LocateEye for a frame (none for parallel views), recorded in the statistics. An eye in a
  // skipped cell turns skipping off for the frame (`visible` = nullptr).
  std::vector<std::int64_t> LocateEyeFor(
    const View& view, int threads, const std::uint64_t*& visible);
  // Empty-space skipping: brings the visible-cell mask up to date; returns it, or nullptr
  // when every cell is walked (skipping off, or every cell visible).
  const std::uint64_t* UpdateVisibility(bool skip, int threads);
  // The faces rays enter: the mesh's boundary, or that of the visible cells.
  const std::vector<std::int32_t>& EntryFaces(const std::uint64_t* visible) const;

  const UnstructuredMesh* Mesh = nullptr;
  const float* PointsF = nullptr;
  const double* PointsD = nullptr;
  const float* ScalarsF = nullptr;
  const double* ScalarsD = nullptr;
  bool CellScalars = false;
  const TransferFunction* Function = nullptr;

  std::vector<double> ViewPoints; // 3 per point, in the view frame
  bool ViewValid = false;
  View LastView;
  std::unique_ptr<FaceCache> Cache;
  std::unique_ptr<FrameSetup> Setup;
  std::unique_ptr<Visibility> Visible;
  FrameStatistics Statistics;
  std::string ErrorMessage;
};

} // namespace meray

#endif
