#include "Renderer.h"

#include "FaceCache.h"
#include "FrameSetup.h"
#include "MissingRays.h"
#include "Parallel.h"
#include "Rays.h"
#include "TileRendering.h"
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
  : Setup(new FrameSetup)
  , Visible(new Visibility)
{
}

Renderer::~Renderer() = default;

void Renderer::SetMesh(const UnstructuredMesh* mesh)
{
  this->Mesh = mesh;
  this->ViewValid = false;
  this->Cache.reset();
  this->Visible->Valid = false;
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
  this->Visible->Valid = false; // flat cells are skipped
  if (this->Cache)
  {
    this->Cache->Clear();
  }
}

void Renderer::ScalarsModified()
{
  // Face records hold geometry only (exit scalars come from the barycentric weights), so a
  // new scalar array or transfer function keeps them. Visible cells and ME's point records
  // depend on the scalars.
  this->Visible->Valid = false;
  if (this->Cache)
  {
    this->Cache->PointRecordsValid = false;
  }
}

void Renderer::ReleaseFaceCache()
{
  this->Cache.reset();
}

std::size_t Renderer::GetViewPointBytes() const
{
  return this->ViewPoints.capacity() * sizeof(double);
}

std::size_t Renderer::GetFaceCacheBytes() const
{
  return this->Cache ? this->Cache->Bytes() : 0;
}

std::size_t Renderer::GetVisibilityBytes() const
{
  return this->Visible->Bytes();
}

std::int64_t Renderer::GetCachedFaceCount() const
{
  std::int64_t touched = 0, ready = 0;
  if (this->Cache)
  {
    this->Cache->Count(touched, ready);
  }
  return ready;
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
    this->Geometry().Rays(view.Type).Options(options, this->Cache.get()).Visible(visible).Build();
  if (ctx.Cache && !ctx.Cache->CellRecords.empty())
  {
    ctx.CellRecords = reinterpret_cast<const std::int32_t*>(ctx.Cache->CellRecords.data());
    if (ctx.Cache->PointRecordsValid)
    {
      // Every reader of a point's view point and scalar takes them from the records: the same
      // values, on the lines the lanes read, where the plain arrays' lines would be cold (the
      // exact steps, a few percent of the steps, read four of them each).
      ctx.PointRecords = ctx.Cache->PointRecords.front().Values;
      ctx.ViewPoints = ctx.PointRecords;
      ctx.ViewStride = 4;
      ctx.ScalarsF = nullptr;
      ctx.ScalarsD = ctx.PointRecords + 3;
      ctx.ScalarStride = 4;
    }
    ctx.Cache = nullptr;
  }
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
  const std::int64_t nPoints = this->Mesh->GetNumberOfPoints();
  if (!this->ViewValid || !detail::SameViewFrame(view, this->LastView))
  {
    const auto viewStart = Clock::now();
    // Invalid until the transform is whole: an allocation that throws below must not leave
    // the last view's flag on points half transformed for this one.
    this->ViewValid = false;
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
    const double largest = bounds.Largest;
    const double extent = std::max(hi[0] - lo[0], std::max(hi[1] - lo[1], hi[2] - lo[2]));
    if (!bounds.Finite)
    {
      this->ViewValid = false;
      this->ErrorMessage = "the mesh's points include NaN or infinite coordinates";
      return false;
    }
    if (!(largest <= MaxCoordinate) || !(extent >= MinExtent))
    {
      this->ViewValid = false;
      this->ErrorMessage = extent == 0.0
        ? "all the mesh's points are at one place in the view: it has no extent to render"
        : "the mesh's view-space coordinates are outside [1e-60, 1e60] in magnitude, where "
          "the exact predicates hold: rescale the data";
      return false;
    }
    this->Statistics.TransformedPoints = true;
    if (this->Cache)
    {
      this->Cache->PointRecordsValid = false;
    }
    this->ViewValid = true;
    this->LastView = view;
    this->Statistics.ViewSeconds = SecondsSince(viewStart);
  }
  if (options.Mode == TraversalMode::ME && !this->Cache)
  {
    // Kept only once built: a build that throws (out of memory) leaves no half-built cache.
    std::unique_ptr<FaceCache> cache(new FaceCache);
    cache->Build(this->Mesh, threads);
    this->Cache = std::move(cache);
  }
  if (options.Mode == TraversalMode::ME && !this->Cache->CellRecords.empty() &&
    !this->CellScalars && !this->Cache->PointRecordsValid)
  {
    auto& records = this->Cache->PointRecords;
    records.resize(static_cast<std::size_t>(nPoints));
    ParallelForBlocks(nPoints, threads,
      [&](std::int64_t begin, std::int64_t end, int)
      {
        for (std::int64_t k = begin; k < end; ++k)
        {
          double* r = records[k].Values;
          r[0] = this->ViewPoints[3 * k];
          r[1] = this->ViewPoints[3 * k + 1];
          r[2] = this->ViewPoints[3 * k + 2];
          r[3] = this->ScalarsF ? static_cast<double>(this->ScalarsF[k]) : this->ScalarsD[k];
        }
      });
    this->Cache->PointRecordsValid = true;
  }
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
  this->UpdateFaceCache(ctx, view, threads);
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

void Renderer::UpdateFaceCache(const detail::Context& ctx, const View& view, int threads)
{
  if (ctx.Cache && ctx.Cache->UpdateForView(ctx, view, threads))
  {
    this->Statistics.UpdatedFaceCache = true;
  }
}

void Renderer::RenderTiles(const detail::Context& ctx, const View& view,
  const RenderOptions& options, const std::vector<std::int64_t>& eyeCells, int threads, float* rgba,
  float* pathLength)
{
  const auto rayStart = Clock::now();
  const FrameSetup& setup = *this->Setup;
  const int tile = setup.Tile;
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
  this->Statistics.Walk = vector ? WalkPath::AVX2 : WalkPath::Scalar;
  this->Statistics.ScalarReason = reason;
  for (detail::ThreadScratch& s : scratch)
  {
    s.Walked = options.CountMissingRays ? this->Walked.data() : nullptr;
  }
  auto renderTile = [&](std::int64_t t, int thread)
  {
    const int tx = static_cast<int>(t % setup.TilesX), ty = static_cast<int>(t / setup.TilesX);
    const int i0 = tx * tile, j0 = ty * tile;
    const int i1 = std::min(view.Width, i0 + tile), j1 = std::min(view.Height, j0 + tile);
    const std::int32_t* list = setup.TileFaces.data() + setup.TileOffsets[t];
    const std::int32_t count = setup.TileOffsets[t + 1] - setup.TileOffsets[t];
    if (vector && view.Type == Projection::Parallel)
    {
      detail::RenderTileVector<detail::OrthoRay>(ctx, view, options, setup.Faces, list, count, i0,
        i1, j0, j1, eyeCells, scratch[thread], rgba, pathLength);
    }
    else if (vector)
    {
      detail::RenderTileVector<detail::PerspectiveRay>(ctx, view, options, setup.Faces, list, count,
        i0, i1, j0, j1, eyeCells, scratch[thread], rgba, pathLength);
    }
    else if (view.Type == Projection::Parallel)
    {
      detail::RenderTile<detail::OrthoRay>(ctx, view, options, setup.Faces, list, count, i0, i1, j0,
        j1, eyeCells, scratch[thread], rgba, pathLength);
    }
    else
    {
      detail::RenderTile<detail::PerspectiveRay>(ctx, view, options, setup.Faces, list, count, i0,
        i1, j0, j1, eyeCells, scratch[thread], rgba, pathLength);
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
  this->UpdateFaceCache(ctx, view, 1);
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

} // namespace meray
