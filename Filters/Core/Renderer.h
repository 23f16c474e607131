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
 * docs/design.md maps the files that implement it and follows one ray through them.
 */
#ifndef meray_Renderer_h
#define meray_Renderer_h

#include "ExactPredicates.h"
#include "FrameStatistics.h"
#include "HugePages.h"
#include "Integrator.h"
#include "RenderOptions.h"
#include "TransferFunction.h"
#include "UnstructuredMesh.h"
#include "View.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace meray
{
namespace detail
{
struct Context;
class ContextBuilder;
struct FrameSetup;
class MEData;
class Visibility;
}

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
  /// True when the last Render() stopped because RenderOptions::Progress returned false.
  bool WasAborted() const { return this->Aborted; }

  /// Bytes held between frames: view-space points, ME's records (none after an EME frame).
  std::size_t GetViewPointBytes() const;
  std::size_t GetFaceCacheBytes() const;
  /// Empty-space skipping: the visible-cell mask and the faces where rays enter them.
  std::size_t GetVisibilityBytes() const;
  /// Faces whose parameters ME's face records hold.
  std::int64_t GetCachedFaceCount() const;

private:
  // Checks the inputs and brings what persists between frames up to date for this one: the
  // view-space points, then ME's data (MEData::Commit).
  bool Prepare(const View& view, const RenderOptions& options);
  // Prepare's view-space points: transformed and checked when the view frame changed.
  bool UpdateViewPoints(const View& view, int threads);
  // What every walk context of this renderer holds: mesh, points, scalars, transfer function.
  detail::ContextBuilder Geometry() const;
  // The walk context of a frame.
  detail::Context FrameContext(
    const View& view, const RenderOptions& options, const std::uint64_t* visible) const;
  // Every pixel's ray, tile by tile in parallel (each pixel written by one thread).
  void RenderTiles(const detail::Context& ctx, const View& view, const RenderOptions& options,
    const std::vector<std::int64_t>& eyeCells, int threads, float* rgba, float* pathLength);
  // The cells holding the perspective eye, grouped (EyeLocation.h; none for parallel views),
  // recorded in the statistics. An eye in a skipped cell turns skipping off for the frame
  // (`visible` = nullptr).
  std::vector<std::int64_t> LocateEyeFor(
    const View& view, int threads, const std::uint64_t*& visible);
  // Empty-space skipping: brings the visible-cell mask up to date; returns it, or nullptr
  // when every cell is walked (skipping off, or every cell visible).
  const std::uint64_t* UpdateVisibility(bool skip, int threads);
  // The faces rays enter: the mesh's boundary, or that of the visible cells.
  const FaceKeyList& EntryFaces(const std::uint64_t* visible) const;

  const UnstructuredMesh* Mesh = nullptr;
  const float* PointsF = nullptr;
  const double* PointsD = nullptr;
  const float* ScalarsF = nullptr;
  const double* ScalarsD = nullptr;
  bool CellScalars = false;
  const TransferFunction* Function = nullptr;

  HugePageVector<double> ViewPoints; // 3 per point, in the view frame
  bool ViewValid = false;
  View LastView;
  std::unique_ptr<detail::MEData> ME;
  std::unique_ptr<detail::FrameSetup> Setup;
  std::unique_ptr<detail::Visibility> Visible;
  std::vector<std::uint8_t> Walked; // RenderOptions::CountMissingRays: pixels walked
  FrameStatistics Statistics;
  std::string ErrorMessage;
  bool Aborted = false;
};

} // namespace meray

#endif
