#include "Renderer.h"

#include "EyeLocation.h"
#include "FrameSetup.h"
#include "MEData.h"
#include "MissingRays.h"
#include "Parallel.h"
#include "Rays.h"
#include "TileRendering.h"
#include "Visibility.h"
#include "WalkContext.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace meray
{
namespace
{
using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

template <typename T>
void TransformPoints(const T* in, std::int64_t n, const double* m, double* out, int threads)
{
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t i = begin; i < end; ++i)
      {
        const double x = in[3 * i], y = in[3 * i + 1], z = in[3 * i + 2];
        out[3 * i] = m[0] * x + m[1] * y + m[2] * z + m[3];
        out[3 * i + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
        out[3 * i + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
      }
    });
}

void ClearImage(const View& view, float* rgba, float* pathLength, int threads)
{
  const std::int64_t pixels = static_cast<std::int64_t>(view.Width) * view.Height;
  ParallelForBlocks(pixels, threads,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      std::fill(rgba + 4 * begin, rgba + 4 * end, 0.0f);
      if (pathLength)
      {
        std::fill(pathLength + begin, pathLength + end, 0.0f);
      }
    });
}

// The view points' extent, the largest magnitude among their coordinates and whether all
// are finite (min and max are exact, so the blocks' results combine to the serial ones).
struct PointBounds
{
  bool Finite = true;
  double Largest = 0.0;
  double Lo[3] = { detail::Infinity, detail::Infinity, detail::Infinity };
  double Hi[3] = { -detail::Infinity, -detail::Infinity, -detail::Infinity };
};

PointBounds BoundViewPoints(const HugePageVector<double>& xyz, int threads)
{
  const std::int64_t n = static_cast<std::int64_t>(xyz.size() / 3);
  std::vector<PointBounds> blocks(static_cast<std::size_t>(threads));
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      PointBounds b;
      for (std::int64_t p = begin; p < end; ++p)
      {
        for (int a = 0; a < 3; ++a)
        {
          const double x = xyz[3 * p + a];
          b.Finite = b.Finite && std::isfinite(x); // std::max would pass a NaN by
          b.Largest = std::max(b.Largest, std::fabs(x));
          b.Lo[a] = std::min(b.Lo[a], x);
          b.Hi[a] = std::max(b.Hi[a], x);
        }
      }
      blocks[thread] = b;
    });
  PointBounds all;
  for (const PointBounds& b : blocks)
  {
    all.Finite = all.Finite && b.Finite;
    all.Largest = std::max(all.Largest, b.Largest);
    for (int a = 0; a < 3; ++a)
    {
      all.Lo[a] = std::min(all.Lo[a], b.Lo[a]);
      all.Hi[a] = std::max(all.Hi[a], b.Hi[a]);
    }
  }
  return all;
}
} // namespace

Renderer::Renderer()
  : ME(new detail::MEData)
  , Setup(new detail::FrameSetup)
  , Visible(new detail::Visibility)
{
}

Renderer::~Renderer() = default;

void Renderer::SetMesh(const UnstructuredMesh* mesh)
{
  this->Mesh = mesh;
  this->ViewValid = false;
  this->ME->MeshChanged();
  this->Visible->Invalidate();
}

void Renderer::SetPoints(const float* xyz)
{
  this->PointsF = xyz;
  this->PointsD = nullptr;
  this->PointsModified();
}

void Renderer::SetPoints(const double* xyz)
{
  this->PointsD = xyz;
  this->PointsF = nullptr;
  this->PointsModified();
}

void Renderer::SetScalars(const float* values, bool perCell)
{
  this->ScalarsF = values;
  this->ScalarsD = nullptr;
  this->CellScalars = perCell;
  this->ScalarsModified();
}

void Renderer::SetScalars(const double* values, bool perCell)
{
  this->ScalarsD = values;
  this->ScalarsF = nullptr;
  this->CellScalars = perCell;
  this->ScalarsModified();
}

void Renderer::PointsModified()
{
  this->ViewValid = false;
  this->Visible->Invalidate(); // flat cells are skipped
  this->ME->PointsMoved();
}

void Renderer::ScalarsModified()
{
  this->Visible->Invalidate();
  this->ME->ScalarsChanged();
}

std::size_t Renderer::GetViewPointBytes() const
{
  return this->ViewPoints.capacity() * sizeof(double);
}

std::size_t Renderer::GetFaceCacheBytes() const
{
  return this->ME->Bytes();
}

std::size_t Renderer::GetVisibilityBytes() const
{
  return this->Visible->Bytes();
}

std::int64_t Renderer::GetCachedFaceCount() const
{
  return this->ME->CachedFaceCount();
}

detail::ContextBuilder Renderer::Geometry() const
{
  return detail::ContextBuilder(*this->Mesh, this->ViewPoints.data())
    .InputPoints(this->PointsF, this->PointsD)
    .Scalars(this->ScalarsF, this->ScalarsD, this->CellScalars)
    .Function(this->Function);
}

detail::Context Renderer::FrameContext(
  const View& view, const RenderOptions& options, const std::uint64_t* visible) const
{
  detail::Context ctx =
    this->Geometry().Rays(view.Type).Options(options).Visible(visible).Build();
  this->ME->Wire(ctx);
  return ctx;
}

bool Renderer::Prepare(const View& view, const RenderOptions& options)
{
  this->ErrorMessage.clear();
  if (!this->Mesh || !this->Mesh->HasTopology())
  {
    this->ErrorMessage = "no mesh (or its topology was not built)";
    return false;
  }
  if (!this->PointsF && !this->PointsD)
  {
    this->ErrorMessage = "no points";
    return false;
  }
  if (!this->ScalarsF && !this->ScalarsD)
  {
    this->ErrorMessage = "no scalars";
    return false;
  }
  if (!this->Function)
  {
    this->ErrorMessage = "no transfer function";
    return false;
  }
  if (options.Integrator == IntegratorType::PreIntegrated &&
    (!options.PreIntegration || options.PreIntegration->GetSize() < 2))
  {
    this->ErrorMessage = "the PreIntegrated integrator needs a built pre-integration table";
    return false;
  }
  if (view.Width <= 0 || view.Height <= 0 || view.Width > 65536 || view.Height > 65536)
  {
    this->ErrorMessage = "invalid image size " + std::to_string(view.Width) + " x " +
      std::to_string(view.Height) + " (1 to 65536 pixels each way)";
    return false;
  }
  if (!(view.DX != 0.0) || !(view.DY != 0.0) ||
    !std::isfinite(view.X0 + view.Y0 + view.DX + view.DY))
  {
    this->ErrorMessage = "the camera's pixel mapping is zero, infinite or NaN (a camera fitted "
                         "to coordinates beyond ~1e150 overflows): rescale the data";
    return false;
  }
  for (double m : view.DataToView)
  {
    if (!std::isfinite(m))
    {
      this->ErrorMessage = "the view transform is not finite";
      return false;
    }
  }
  this->Statistics = FrameStatistics();
  const int threads = ResolveThreadCount(options.NumberOfThreads);
  if (!this->UpdateViewPoints(view, threads))
  {
    return false;
  }
  this->Statistics.UpdatedFaceCache = this->ME->Commit(this->Geometry().Rays(view.Type).Build(),
    options.Mode, view, options.RecordMemoryLimit, threads);
  this->Statistics.DeclinedRecordBytes = this->ME->DeclinedBytes();
  return true;
}

bool Renderer::UpdateViewPoints(const View& view, int threads)
{
  if (this->ViewValid && detail::SameViewFrame(view, this->LastView))
  {
    return true;
  }
  const auto viewStart = Clock::now();
  // Invalid until the transform is whole: an allocation that throws below must not leave
  // the last view's flag on points half transformed for this one.
  this->ViewValid = false;
  const std::int64_t nPoints = this->Mesh->GetNumberOfPoints();
  this->ViewPoints.resize(3 * nPoints);
  if (this->PointsF)
  {
    TransformPoints(this->PointsF, nPoints, view.DataToView, this->ViewPoints.data(), threads);
  }
  else
  {
    TransformPoints(this->PointsD, nPoints, view.DataToView, this->ViewPoints.data(), threads);
  }
  const PointBounds bounds = BoundViewPoints(this->ViewPoints, threads);
  const double* lo = bounds.Lo;
  const double* hi = bounds.Hi;
  const double extent = std::max(hi[0] - lo[0], std::max(hi[1] - lo[1], hi[2] - lo[2]));
  if (!bounds.Finite)
  {
    this->ErrorMessage = "the mesh's points include NaN or infinite coordinates";
    return false;
  }
  if (!(bounds.Largest <= MaxCoordinate) || !(extent >= MinExtent))
  {
    this->ErrorMessage = extent == 0.0
      ? "all the mesh's points are at one place in the view: it has no extent to render"
      : "the mesh's view-space coordinates are outside [1e-60, 1e60] in magnitude, where "
        "the exact predicates hold: rescale the data";
    return false;
  }
  this->Statistics.TransformedPoints = true;
  this->ViewValid = true;
  this->LastView = view;
  this->Statistics.ViewSeconds = SecondsSince(viewStart);
  return true;
}

bool Renderer::Render(
  const View& view, const RenderOptions& options, float* rgba, float* pathLength)
{
  this->Aborted = false;
  if (!this->Prepare(view, options))
  {
    return false;
  }
  const int threads = ResolveThreadCount(options.NumberOfThreads);
  const auto setupStart = Clock::now();
  ClearImage(view, rgba, pathLength, threads);
  const auto visibilityStart = Clock::now();
  const std::uint64_t* visible =
    this->UpdateVisibility(options.SkipEmptyCells && !pathLength, threads);
  this->Statistics.VisibilitySeconds =
    this->Statistics.RebuiltVisibility ? SecondsSince(visibilityStart) : 0.0;
  // A perspective eye inside the mesh: every ray starts in the cell holding it (located
  // before the entry faces: an eye in a skipped cell suspends skipping for the frame).
  const std::vector<std::int64_t> eyeCells = this->LocateEyeFor(view, threads, visible);
  const detail::Context ctx = this->FrameContext(view, options, visible);
  const FaceKeyList& entryFaces = this->EntryFaces(visible);
  const auto frontStart = Clock::now();
  if (options.DropEntryFaceForTesting)
  {
    std::vector<FaceKey> kept;
    for (FaceKey face : entryFaces)
    {
      if (!options.DropEntryFaceForTesting(face))
      {
        kept.push_back(face);
      }
    }
    this->Setup->FindFrontFaces(ctx, view, FaceKeyList(kept), threads);
  }
  else
  {
    this->Setup->FindFrontFaces(ctx, view, entryFaces, threads);
  }
  this->Statistics.FrontFaces = this->Setup->Faces.size();
  this->Setup->BinIntoTiles(view, options.TileSize);
  this->Statistics.FrontFaceSeconds = SecondsSince(frontStart);
  this->Statistics.SetupSeconds = SecondsSince(setupStart);
  if (options.CountMissingRays)
  {
    this->Walked.assign(static_cast<std::size_t>(view.Width) * view.Height, 0);
  }
  this->RenderTiles(ctx, view, options, eyeCells, threads, rgba, pathLength);
  this->Statistics.EntryBytes += this->Setup->Bytes();
  if (this->Aborted)
  {
    this->ErrorMessage = "the render was aborted by its progress callback";
    return false;
  }
  if (options.CountMissingRays)
  {
    const auto checkStart = Clock::now();
    this->Statistics.MissingRays = static_cast<std::int64_t>(detail::CountMissingRays(
      ctx, view, entryFaces, this->Walked.data(), options.DepthLimit, threads));
    this->Statistics.MissingRaySeconds = SecondsSince(checkStart);
  }
  return true;
}

void Renderer::RenderTiles(const detail::Context& ctx, const View& view,
  const RenderOptions& options, const std::vector<std::int64_t>& eyeCells, int threads, float* rgba,
  float* pathLength)
{
  const auto rayStart = Clock::now();
  const detail::FrameSetup& setup = *this->Setup;
  std::vector<detail::ThreadScratch> scratch(threads);
  ScalarWalkReason reason = ScalarWalkReason::None;
  if (!options.Vectorized)
  {
    reason = ScalarWalkReason::Off;
  }
  else if (!detail::VectorWalkSupported())
  {
    reason = ScalarWalkReason::Unsupported;
  }
  else if (!ctx.Tetrahedral)
  {
    reason = ScalarWalkReason::NotTetrahedral;
  }
  else if (ctx.CellScalars)
  {
    reason = ScalarWalkReason::CellScalars;
  }
  else if (ctx.NumberOfCells >= (std::int64_t(1) << 30))
  {
    reason = ScalarWalkReason::TooLarge;
  }
  const bool vector = reason == ScalarWalkReason::None;
  const bool wide = vector && options.WideVectors && detail::WideVectorWalkSupported();
  this->Statistics.Walk = wide ? WalkPath::AVX512 : vector ? WalkPath::AVX2 : WalkPath::Scalar;
  this->Statistics.ScalarReason = reason;
  for (detail::ThreadScratch& s : scratch)
  {
    s.Walked = options.CountMissingRays ? this->Walked.data() : nullptr;
  }
  const detail::TileFrame frame{ ctx, view, options, setup.Faces, eyeCells, rgba, pathLength };
  auto renderTile = [&](std::int64_t t, int thread)
  {
    const detail::Tile tile = setup.GetTile(t, view);
    const bool parallel = view.Type == Projection::Parallel;
    if (wide && parallel)
    {
      detail::RenderTileVector<detail::OrthoRay, detail::WideLanes>(frame, tile, scratch[thread]);
    }
    else if (wide)
    {
      detail::RenderTileVector<detail::PerspectiveRay, detail::WideLanes>(
        frame, tile, scratch[thread]);
    }
    else if (vector && parallel)
    {
      detail::RenderTileVector<detail::OrthoRay, detail::NarrowLanes>(frame, tile, scratch[thread]);
    }
    else if (vector)
    {
      detail::RenderTileVector<detail::PerspectiveRay, detail::NarrowLanes>(
        frame, tile, scratch[thread]);
    }
    else if (view.Type == Projection::Parallel)
    {
      detail::RenderTile<detail::OrthoRay>(frame, tile, scratch[thread]);
    }
    else
    {
      detail::RenderTile<detail::PerspectiveRay>(frame, tile, scratch[thread]);
    }
  };
  const std::int64_t tiles = setup.NumberOfTiles();
  if (!options.Progress)
  {
    ParallelForDynamic(tiles, threads, renderTile);
  }
  else
  {
    // Thread 0 runs on the caller's thread, so only it reports (VTK and Python observers are
    // not thread-safe); the others see an abort through `stop` before their next tile.
    std::atomic<std::int64_t> next(0), done(0);
    std::atomic<bool> stop(false);
    const std::int64_t every = std::max<std::int64_t>(1, tiles / 100);
    std::int64_t reported = 0;
    ParallelForBlocks(threads, threads,
      [&](std::int64_t, std::int64_t, int thread)
      {
        for (std::int64_t t = next++; t < tiles && !stop.load(std::memory_order_relaxed);
             t = next++)
        {
          renderTile(t, thread);
          const std::int64_t finished = ++done;
          if (thread == 0 && finished - reported >= every && finished < tiles)
          {
            reported = finished;
            if (!options.Progress(static_cast<double>(finished) / static_cast<double>(tiles)))
            {
              stop = true;
            }
          }
        }
      });
    if (stop)
    {
      this->Aborted = true;
    }
    else
    {
      options.Progress(1.0);
    }
  }
  this->Statistics.RaySeconds = SecondsSince(rayStart);
  for (const detail::ThreadScratch& s : scratch)
  {
    detail::AddStatistics(this->Statistics, s);
  }
}

bool Renderer::TraceRay(const View& view, const RenderOptions& options, int i, int j,
  std::vector<RaySegment>& segments, double rgba[4], double& pathLength)
{
  segments.clear();
  pathLength = 0.0;
  if (!this->Prepare(view, options))
  {
    return false;
  }
  if (i < 0 || j < 0 || i >= view.Width || j >= view.Height)
  {
    this->ErrorMessage = "pixel outside the image";
    return false;
  }
  const std::uint64_t* visible = this->UpdateVisibility(options.SkipEmptyCells, 1);
  const std::vector<std::int64_t> eyeCells = this->LocateEyeFor(view, 1, visible);
  const detail::Context ctx = this->FrameContext(view, options, visible);
  detail::ThreadScratch scratch;
  RayAccumulator acc;
  bool ok = true;
  auto trace = [&](auto rayTag)
  {
    using Ray = decltype(rayTag);
    const Ray ray = detail::MakeRay<Ray>(view, i, j);
    std::vector<detail::Entry> entries;
    for (FaceKey cellFace : this->EntryFaces(ctx.Visible))
    {
      if (options.DropEntryFaceForTesting && options.DropEntryFaceForTesting(cellFace))
      {
        continue;
      }
      detail::FrontFace ff;
      detail::Entry entry;
      if (detail::MakeFrontFace(ctx, view, cellFace, false, ff) &&
        detail::EntryTest(ctx, ray, ff, entry, scratch.Counters))
      {
        entry.Pixel = 0;
        entries.push_back(entry);
      }
    }
    std::sort(entries.begin(), entries.end(), detail::EntryLess);
    scratch.Stats.Entries = entries.size();
    const std::int64_t pixel = static_cast<std::int64_t>(j) * view.Width + i;
    const double tLimit = options.DepthLimit ? options.DepthLimit[pixel] : detail::Infinity;
    const double tStart = options.DepthStart ? options.DepthStart[pixel] : -detail::Infinity;
    detail::RayWalker<Ray> walker(ctx, ray, scratch.Counters, scratch.Stats, &segments);
    ok = walker.Run(entries.data(), static_cast<int>(entries.size()), tStart, tLimit, acc,
      pathLength, &eyeCells);
  };
  if (view.Type == Projection::Parallel)
  {
    trace(detail::OrthoRay{ 0, 0 });
  }
  else
  {
    trace(detail::PerspectiveRay{ 0, 0 });
  }
  detail::AddStatistics(this->Statistics, scratch);
  if (options.CountMissingRays)
  {
    // The single ray is walked when it has an entry or starts at the eye.
    const bool walked = scratch.Stats.Entries > 0 || !eyeCells.empty();
    const double tLimit = options.DepthLimit
      ? options.DepthLimit[static_cast<std::int64_t>(j) * view.Width + i]
      : detail::Infinity;
    this->Statistics.MissingRays =
      !walked && detail::RayCrossesFaces(ctx, view, i, j, this->EntryFaces(ctx.Visible), tLimit)
      ? 1
      : 0;
  }
  rgba[0] = acc.Color[0];
  rgba[1] = acc.Color[1];
  rgba[2] = acc.Color[2];
  rgba[3] = acc.Alpha;
  if (!ok)
  {
    this->ErrorMessage = "the ray was lost";
  }
  return ok;
}

const FaceKeyList& Renderer::EntryFaces(const std::uint64_t* visible) const
{
  return this->Visible->EntryFaces(*this->Mesh, visible);
}

const std::uint64_t* Renderer::UpdateVisibility(bool skip, int threads)
{
  if (!skip)
  {
    return nullptr;
  }
  bool rebuilt = false;
  const std::uint64_t* mask = this->Visible->Update(this->Geometry().Build(), threads, rebuilt);
  this->Statistics.RebuiltVisibility = rebuilt;
  this->Statistics.VisibleCells = this->Visible->VisibleCells();
  return mask;
}

std::vector<std::int64_t> Renderer::LocateEyeFor(
  const View& view, int threads, const std::uint64_t*& visible)
{
  this->Statistics.EyeCell = -1;
  if (view.Type != Projection::Perspective)
  {
    return {};
  }
  const std::vector<std::int64_t> cells =
    detail::LocateEye(this->Geometry().Rays(Projection::Perspective).Build(), threads);
  for (std::int64_t c : cells)
  {
    if (c >= 0 && (this->Statistics.EyeCell < 0 || c < this->Statistics.EyeCell))
    {
      this->Statistics.EyeCell = c;
    }
  }
  // An eye in (or on the boundary of) a skipped cell: the rays start there, in cells the walk
  // may not enter, and reach the visible ones through faces through the eye, which are never
  // entries. Skip nothing this frame (the image is the same).
  for (std::int64_t c : cells)
  {
    if (visible && c >= 0 && !detail::MaskBit(visible, c))
    {
      visible = nullptr;
      this->Statistics.VisibleCells = -1;
      break;
    }
  }
  return cells;
}

} // namespace meray
