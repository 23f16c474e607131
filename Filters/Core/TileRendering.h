/**
 * @file TileRendering.h
 * @brief One image tile: the entries of its pixels' rays into the faces binned to it, sorted,
 * then the walk of every pixel's ray (internal to the renderer).
 */
#ifndef meray_TileRendering_h
#define meray_TileRendering_h

#include "FrameSetup.h"
#include "RayWalker.h"
#include "Rays.h"
#include "VectorWalk.h"
#include "WalkContext.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace meray
{
namespace detail
{

// Per-thread scratch, allocated once per frame and reused for every tile. Cache-line aligned:
// its counters are bumped on every step, and sharing a line between threads (false sharing)
// made two threads no faster than one.
struct alignas(64) ThreadScratch
{
  std::vector<Entry> Entries;            // the tile's entries, sorted (CollectTileEntries)
  std::vector<Entry> Unsorted;           // the same in the faces' order
  std::vector<std::int32_t> PixelStarts; // SortEntries' offsets: each tile pixel's end after it
  PredicateCounters Counters;
  FrameStatistics Stats;
  std::size_t PeakEntryBytes = 0;
  std::uint8_t* Walked = nullptr; // RenderOptions::CountMissingRays: 1 per pixel walked
  char Padding[64];
};

inline void AddStatistics(FrameStatistics& total, const ThreadScratch& s)
{
  total.Rays += s.Stats.Rays;
  total.Entries += s.Stats.Entries;
  total.Steps += s.Stats.Steps;
  total.LostRays += s.Stats.LostRays;
  total.Reentries += s.Stats.Reentries;
  total.Overlaps += s.Stats.Overlaps;
  total.CellPieces += s.Stats.CellPieces;
  total.InverseMapFailures += s.Stats.InverseMapFailures;
  total.Predicates.Evaluations += s.Counters.Evaluations;
  total.Predicates.ExactCalls += s.Counters.ExactCalls;
  total.Predicates.SymbolicTies += s.Counters.SymbolicTies;
  total.Predicates.RefinedValues += s.Counters.RefinedValues;
  total.EntryBytes += s.PeakEntryBytes;
  VectorWalkStatistics& v = total.Vector;
  static_assert(sizeof(v.Integrations) == IntegrationReasons * sizeof(v.Integrations[0]),
    "one count per LaneIntegrationReason");
  const VectorWalkStatistics& t = s.Stats.Vector;
  v.Lanes += t.Lanes;
  v.Iterations += t.Iterations;
  v.Steps += t.Steps;
  v.ExactSteps += t.ExactSteps;
  v.RefinedValues += t.RefinedValues;
  v.LeftCells += t.LeftCells;
  v.Opaque += t.Opaque;
  v.EntryAhead += t.EntryAhead;
  v.DepthLimit += t.DepthLimit;
  v.Budget += t.Budget;
  v.Lost += t.Lost;
  for (int k = 0; k < IntegrationReasons; ++k)
  {
    v.Integrations[k] += t.Integrations[k];
  }
}

// What every tile of a frame reads, and where its pixels go.
struct TileFrame
{
  const Context& Ctx;
  const View& Camera;
  const RenderOptions& Options;
  const std::vector<FrontFace>& Faces;
  const std::vector<std::int64_t>& EyeCells; // EyeLocation.h
  float* Rgba;
  float* PathLength;
};

// `entries` of a tile of `pixels` pixels into `sorted`, in EntryLess order: counted into
// their pixels (a tile's entries are about one a pixel, and a comparison sort of them was
// about 1 % of a frame), then each pixel's few by depth. EntryLess is a total order on
// distinct entries, so the order is std::sort's.
inline void SortEntries(const std::vector<Entry>& entries, int pixels,
  std::vector<std::int32_t>& starts, std::vector<Entry>& sorted)
{
  starts.assign(static_cast<std::size_t>(pixels) + 1, 0);
  for (const Entry& e : entries)
  {
    ++starts[e.Pixel + 1];
  }
  for (int p = 0; p < pixels; ++p)
  {
    starts[p + 1] += starts[p];
  }
  sorted.resize(entries.size());
  for (const Entry& e : entries)
  {
    sorted[starts[e.Pixel]++] = e;
  }
  // starts[p] is now where pixel p's entries end.
  for (int p = 0, begin = 0; p < pixels; begin = starts[p++])
  {
    if (starts[p] - begin > 1)
    {
      std::sort(sorted.begin() + begin, sorted.begin() + starts[p], EntryLess);
    }
  }
}

// The entries of the tile's pixels' rays into the faces binned to it, sorted by pixel and
// depth.
template <class Ray>
void CollectTileEntries(const TileFrame& frame, const Tile& tile, ThreadScratch& scratch)
{
  const Context& ctx = frame.Ctx;
  const View& view = frame.Camera;
  const std::vector<FrontFace>& faces = frame.Faces;
  const std::int32_t* tileFaces = tile.Faces;
  const int i0 = tile.I0, i1 = tile.I1, j0 = tile.J0, j1 = tile.J1;
  std::vector<Entry>& entries = scratch.Unsorted;
  entries.clear();
  const int tileWidth = i1 - i0;
  for (std::int32_t k = 0; k < tile.FaceCount; ++k)
  {
    const FrontFace& ff = faces[tileFaces[k]];
    const int ja = std::max<int>(j0, ff.J0), jb = std::min<int>(j1 - 1, ff.J1);
    const int ia = std::max<int>(i0, ff.I0), ib = std::min<int>(i1 - 1, ff.I1);
    for (int j = ja; j <= jb; ++j)
    {
      for (int i = ia; i <= ib; ++i)
      {
        Entry entry;
        if (EntryTest(ctx, MakeRay<Ray>(view, i, j), ff, entry, scratch.Counters))
        {
          entry.Pixel = (j - j0) * tileWidth + (i - i0);
          entries.push_back(entry);
        }
      }
    }
  }
  SortEntries(entries, tile.Pixels(), scratch.PixelStarts, scratch.Entries);
  scratch.PeakEntryBytes = std::max(scratch.PeakEntryBytes,
    (entries.capacity() + scratch.Entries.capacity()) * sizeof(Entry) +
      scratch.PixelStarts.capacity() * sizeof(std::int32_t));
  scratch.Stats.Entries += entries.size();
}

// The tile's pixels in order, each with its range of entries: those with entries, or with the
// eye inside the mesh every pixel.
class TilePixels
{
public:
  TilePixels(const std::vector<Entry>& entries, int tilePixels, bool everyPixel)
    : Entries(entries)
    , Count(tilePixels)
    , Every(everyPixel)
  {
  }
  // The next pixel (tile-local index) and its entries [first, last); false when none is left.
  bool Next(int& local, std::size_t& first, std::size_t& last)
  {
    for (; this->Local < this->Count; ++this->Local)
    {
      std::size_t end = this->First;
      while (end < this->Entries.size() && this->Entries[end].Pixel == this->Local)
      {
        ++end;
      }
      if (end == this->First && !this->Every)
      {
        continue;
      }
      local = this->Local++;
      first = this->First;
      last = end;
      this->First = end;
      return true;
    }
    return false;
  }

private:
  const std::vector<Entry>& Entries;
  int Count;
  bool Every;
  int Local = 0;
  std::size_t First = 0;
};

// A ray is done: its pixel is written and, for the missing-ray count, marked walked.
inline void WritePixel(ThreadScratch& scratch, const RayAccumulator& acc, double length,
  std::int64_t pixel, float* rgba, float* pathLength)
{
  ++scratch.Stats.Rays;
  if (scratch.Walked)
  {
    scratch.Walked[pixel] = 1;
  }
  float* out = rgba + 4 * pixel;
  out[0] = static_cast<float>(acc.Color[0]);
  out[1] = static_cast<float>(acc.Color[1]);
  out[2] = static_cast<float>(acc.Color[2]);
  out[3] = static_cast<float>(acc.Alpha);
  if (pathLength)
  {
    pathLength[pixel] = static_cast<float>(length);
  }
}

template <class Ray>
void RenderTile(const TileFrame& frame, const Tile& tile, ThreadScratch& scratch)
{
  const Context& ctx = frame.Ctx;
  const View& view = frame.Camera;
  const RenderOptions& options = frame.Options;
  const std::vector<std::int64_t>& eyeCells = frame.EyeCells;
  const int i0 = tile.I0, j0 = tile.J0;
  CollectTileEntries<Ray>(frame, tile, scratch);
  const std::vector<Entry>& entries = scratch.Entries;
  const int tileWidth = tile.Width();
  TilePixels pixels(entries, tile.Pixels(), !eyeCells.empty());
  int local;
  std::size_t first, last;
  while (pixels.Next(local, first, last))
  {
    const int i = i0 + local % tileWidth, j = j0 + local / tileWidth;
    const std::int64_t pixel = static_cast<std::int64_t>(j) * view.Width + i;
    const double tLimit = options.DepthLimit ? options.DepthLimit[pixel] : Infinity;
    const double tStart = options.DepthStart ? options.DepthStart[pixel] : -Infinity;
    const Ray ray = MakeRay<Ray>(view, i, j);
    RayWalker<Ray> walker(ctx, ray, scratch.Counters, scratch.Stats, nullptr);
    RayAccumulator acc;
    double length = 0.0;
    walker.Run(entries.data() + first, static_cast<int>(last - first), tStart, tLimit, acc,
      length, &eyeCells);
    WritePixel(scratch, acc, length, pixel, frame.Rgba, frame.PathLength);
  }
}

// A ray's two parameters (Ray{ p, q } makes it again).
inline void RayParameters(const OrthoRay& r, double& p, double& q)
{
  p = r.Ox;
  q = r.Oy;
}
inline void RayParameters(const PerspectiveRay& r, double& p, double& q)
{
  p = r.U;
  q = r.V;
}

// Lane l's integration state from its structs into the fields the lanes integrate on, and
// back (LaneBlock: Sample, Acc).
template <int Lanes>
inline void PackIntegration(const TransferFunction& tf, LaneBlock<Lanes>& b, int l)
{
  const ScalarSample& sample = b.Sample[l];
  const RayAccumulator& acc = b.Acc[l];
  const int piece = sample.Interval;
  if (piece > 0 && piece < tf.Size() && tf.GetInverseWidths())
  {
    const double* ends = tf.PieceEnds(piece);
    b.PieceLo[l] = tf.GetBreakpoints()[piece - 1];
    b.PieceHi[l] = tf.GetBreakpoints()[piece];
    b.PieceInverseWidth[l] = tf.GetInverseWidths()[piece - 1];
    b.PieceTau0[l] = ends[3];
    b.PieceTau1[l] = ends[7];
  }
  else
  {
    b.PieceLo[l] = b.PieceHi[l] = std::numeric_limits<double>::quiet_NaN();
  }
  b.SampleS[l] = sample.S;
  b.SampleTau[l] = sample.Tau;
  b.SampleW[l] = sample.W;
  b.SampleInterval[l] = sample.Interval;
  b.SampleHasRgb[l] = sample.HasRgb ? -1 : 0;
  for (int k = 0; k < 3; ++k)
  {
    b.Color[k][l] = acc.Color[k];
  }
  b.Alpha[l] = acc.Alpha;
  b.PieceW[l] = acc.PieceW;
  b.PieceSum[l] = acc.PieceSum;
  b.PieceW0[l] = acc.PieceW0;
  b.PieceT0[l] = acc.PieceT0;
  b.Piece[l] = acc.Piece;
}
template <int Lanes>
inline void UnpackIntegration(const TransferFunction& tf, LaneBlock<Lanes>& b, int l)
{
  ScalarSample& sample = b.Sample[l];
  RayAccumulator& acc = b.Acc[l];
  sample.S = b.SampleS[l];
  sample.Tau = b.SampleTau[l];
  sample.W = b.SampleW[l];
  sample.Interval = static_cast<int>(b.SampleInterval[l]);
  sample.HasRgb = b.SampleHasRgb[l] != 0;
  for (int k = 0; k < 3; ++k)
  {
    acc.Color[k] = b.Color[k][l];
  }
  acc.Alpha = b.Alpha[l];
  acc.PieceW = b.PieceW[l];
  acc.PieceSum = b.PieceSum[l];
  acc.PieceW0 = b.PieceW0[l];
  acc.PieceT0 = b.PieceT0[l];
  acc.Piece = static_cast<int>(b.Piece[l]);
  acc.PieceEnds = acc.Piece >= 0 ? tf.PieceEnds(acc.Piece) : nullptr;
}

// The vectorised walk's callbacks into the scalar code (VectorWalk.h).
template <class Ray, int Lanes>
struct LaneCalls
{
  using Block = LaneBlock<Lanes>;
  const Context* Ctx;
  PredicateCounters* Counters;

  static Ray LaneRay(const Block& b, int l) { return Ray{ b.RayP[l], b.RayQ[l] }; }

  static void Integrate(void* user, Block& b, int l)
  {
    const Context& ctx = *static_cast<LaneCalls*>(user)->Ctx;
    UnpackIntegration(*ctx.Function, b, l);
    IntegrateTetraCell(*ctx.Function, ctx.Integrator, ctx.PreIntegration, b.T0[l], b.T1[l], b.S1[l],
      b.Scale[l], b.Sample[l], b.Acc[l], b.Length[l]);
    PackIntegration(*ctx.Function, b, l);
  }

  static bool Step(void* user, Block& b, int l)
  {
    LaneCalls& self = *static_cast<LaneCalls*>(user);
    const Context& ctx = *self.Ctx;
    const Ray ray = LaneRay(b, l);
    CellExits<Ray> exits(ctx, ray, *self.Counters);
    const std::int64_t ids[3] = { b.Ids[0][l], b.Ids[1][l], b.Ids[2][l] };
    const double values[3] = { b.Values[0][l], b.Values[1][l], b.Values[2][l] };
    RayPoint points[3];
    for (int k = 0; k < 3; ++k)
    {
      points[k] = RayPoint{ b.PX[k][l], b.PY[k][l], b.PMX[k][l], b.PMY[k][l] };
    }
    const std::int64_t cell = b.Cell[l];
    TetraExit exit;
    std::int64_t recordPoints[4];
    if (!exits.TetraStep(cell, ctx.TetraPoints(cell, recordPoints), ids, points, values,
          static_cast<int>(b.Sigma[l]), b.T0[l], b.S0[l], exit, b.T1[l], b.S1[l], b.TMax[l]))
    {
      return false;
    }
    b.ExitApex[l] = exit.Apex;
    b.ExitK[l] = exit.K;
    b.ExitFace[l] = exit.Face;
    b.ExitPX[l] = exit.ApexPoint.X;
    b.ExitPY[l] = exit.ApexPoint.Y;
    b.ExitPMX[l] = exit.ApexPoint.MX;
    b.ExitPMY[l] = exit.ApexPoint.MY;
    b.ExitSideK1[l] = exit.SideK1;
    b.ExitSideK[l] = exit.SideK;
    return true;
  }

  static bool ExitDepth(void* user, const Block& b, int l, int face, std::int64_t a,
    std::int64_t bb, std::int64_t p, double& t1)
  {
    const Context& ctx = *static_cast<LaneCalls*>(user)->Ctx;
    return CachedExitDepth(ctx, LaneRay(b, l), b.Cell[l], face, 0, a, bb, p, t1);
  }

  static std::int64_t Escaped(void* user, std::int64_t slot)
  {
    return static_cast<LaneCalls*>(user)->Ctx->Mesh->EscapedNeighbor(slot);
  }
};

// A ray held by a lane between its runs: the scalar walk's state.
template <class Ray>
struct LaneRay
{
  Ray R;
  std::optional<RayWalker<Ray>> Walker;
  RunState State;
  RayAccumulator Acc;
  double Length = 0.0;
  std::int64_t Pixel = -1;
};

// RenderTile with the vectorised walk: Lanes lanes (4: AVX2, 8: AVX-512), each walking its own
// ray; a lane whose ray is done takes the tile's next pixel. A ray's scalar parts (its start,
// re-entries, overlapping walks, depth limit, opacity) run in RayWalker as in RenderTile;
// RunTetra's loop runs in the lanes, with the scalar path's arithmetic: the image is RenderTile's
// bit for bit, whatever the order the lanes take the pixels in.
template <class Ray, int Lanes>
void RenderTileVector(const TileFrame& tileFrame, const Tile& tile, ThreadScratch& scratch)
{
  const Context& ctx = tileFrame.Ctx;
  const View& view = tileFrame.Camera;
  const RenderOptions& options = tileFrame.Options;
  const std::vector<std::int64_t>& eyeCells = tileFrame.EyeCells;
  float* const rgba = tileFrame.Rgba;
  float* const pathLength = tileFrame.PathLength;
  const int i0 = tile.I0, j0 = tile.J0;
  CollectTileEntries<Ray>(tileFrame, tile, scratch);
  const std::vector<Entry>& entries = scratch.Entries;
  const int tileWidth = tile.Width();
  TilePixels pixels(entries, tile.Pixels(), !eyeCells.empty());
  LaneCalls<Ray, Lanes> calls{ &ctx, &scratch.Counters };
  LaneBlock<Lanes> block{};
  LaneFrame& frame = block.Frame;
  frame.Connectivity = ctx.Connectivity;
  // The kernel gathers from the plain arrays (3 and 1 a point); with ME's point records it
  // loads those instead and reads neither.
  const bool plainPoints = ctx.ViewStride == 3 && ctx.ScalarStride == 1;
  frame.ViewPoints = plainPoints ? ctx.ViewPoints : nullptr;
  frame.ScalarsF = plainPoints ? ctx.ScalarsF : nullptr;
  frame.ScalarsD = plainPoints ? ctx.ScalarsD : nullptr;
  frame.PackedNeighbors = ctx.PackedNeighbors;
  frame.NeighborWidth = ctx.NeighborWidth;
  frame.NeighborShift = ctx.NeighborShift;
  frame.NeighborEscape = ctx.NeighborEscape;
  frame.Visible = ctx.Visible;
  frame.MaxOpacity = ctx.MaxOpacity;
  frame.Perspective = view.Type != Projection::Parallel;
  frame.FaceCache = ctx.Cache != nullptr;
  const TransferFunction& tf = *ctx.Function;
  frame.LaneIntegration =
    ctx.Integrator == IntegratorType::PreIntegrated && ctx.PreIntegration && tf.GetInverseWidths();
  frame.Breakpoints = tf.GetBreakpoints().data();
  frame.Breaks = tf.Size();
  frame.InverseWidths = tf.GetInverseWidths();
  frame.PieceValues = tf.PieceEnds(1);
  frame.CellRecords = ctx.CellRecords;
  frame.PointRecords = ctx.PointRecords;
  using Calls = LaneCalls<Ray, Lanes>;
  block.Calls =
    LaneCallbacks<Lanes>{ &Calls::Integrate, &Calls::Step, &Calls::ExitDepth, &Calls::Escaped };
  block.User = &calls;
  LaneRay<Ray> lanes[Lanes];
  VectorWalkStatistics& vs = scratch.Stats.Vector;
  std::uint64_t laneSteps = 0; // the lanes' steps (each integrated once in the kernel)
  // Puts the one walk of a ray that stands at RunTetra's case into lane l (RunTetra's start).
  auto load = [&](int l)
  {
    LaneRay<Ray>& lane = lanes[l];
    const Walk& w = lane.State.Walks[0];
    const RunState& s = lane.State;
    block.Cell[l] = w.Cell;
    block.Next[l] = w.Next;
    block.Face[l] = w.ExitFace;
    for (int k = 0; k < 3; ++k)
    {
      block.Ids[k][l] = w.NextIds[k];
      block.Values[k][l] = w.NextValues[k];
      const RayPoint rp = w.NextPValid ? w.NextP[k] : lane.R.Project(ctx.ViewPoint(w.NextIds[k]));
      block.PX[k][l] = rp.X;
      block.PY[k][l] = rp.Y;
      block.PMX[k][l] = rp.MX;
      block.PMY[k][l] = rp.MY;
      block.PZ[k][l] = ctx.ViewPoint(w.NextIds[k])[2];
      block.PS[k][l] = ctx.Scalar(w.NextIds[k]);
    }
    block.Sigma[l] = w.NextSigma;
    block.T0[l] = w.T0;
    block.S0[l] = w.S0;
    block.T1[l] = w.T1;
    block.S1[l] = w.S1;
    block.TMax[l] = w.TMax;
    block.TEntry[l] = s.Next < s.Count ? s.Entries[s.Next].T : Infinity;
    block.TLimit[l] = s.TLimit;
    RayParameters(lane.R, block.RayP[l], block.RayQ[l]);
    block.Scale[l] = s.Scale;
    block.Budget[l] = s.Budget;
    block.Outcome[l] = LaneRunning;
    block.Steps[l] = 0;
    block.Sample[l] = w.Sample0;
    block.Acc[l] = lane.Acc;
    PackIntegration(tf, block, l);
    block.Length[l] = lane.Length;
    block.Active[l] = -1;
    ++vs.Lanes;
  };
  // Lane l's ray back from the lane (RunTetra's end); returns what RunTetra would.
  auto unload = [&](int l)
  {
    LaneRay<Ray>& lane = lanes[l];
    RunState& s = lane.State;
    Walk& w = s.Walks[0];
    const std::int64_t outcome = block.Outcome[l];
    scratch.Stats.Steps += block.Steps[l];
    laneSteps += block.Steps[l];
    UnpackIntegration(tf, block, l);
    lane.Acc = block.Acc[l];
    lane.Length = block.Length[l];
    w.Sample0 = block.Sample[l];
    s.Budget = block.Budget[l];
    vs.LeftCells += outcome == LaneLeftCells ? 1 : 0;
    vs.Lost += outcome == LaneLost ? 1 : 0;
    vs.Opaque += outcome == LaneOpaque ? 1 : 0;
    vs.Budget += outcome == LaneBudget ? 1 : 0;
    vs.EntryAhead += outcome == LaneEntryAhead ? 1 : 0;
    vs.DepthLimit += outcome == LaneDepthLimit ? 1 : 0;
    if (outcome == LaneLost)
    {
      s.Ok = false;
    }
    if (outcome == LaneLeftCells || outcome == LaneLost)
    {
      return false;
    }
    w.Cell = block.Cell[l];
    w.T0 = block.T0[l];
    w.S0 = block.S0[l];
    w.T1 = block.T1[l];
    w.S1 = block.S1[l];
    w.TMax = block.TMax[l];
    w.Next = static_cast<std::int32_t>(block.Next[l]);
    w.ExitFace = static_cast<int>(block.Face[l]);
    w.ExitHalf = 0;
    w.RValid = false;
    for (int k = 0; k < 3; ++k)
    {
      w.NextIds[k] = block.Ids[k][l];
      w.NextValues[k] = block.Values[k][l];
      w.NextP[k] = RayPoint{ block.PX[k][l], block.PY[k][l], block.PMX[k][l], block.PMY[k][l] };
    }
    w.NextPValid = true;
    return true;
  };
  // Walks lane l's ray on in the scalar code from `inside` (or from its start) until it
  // stands at RunTetra's case again (loaded into the lane) or is done (its pixel written, and
  // the lane takes the next pixel). False when no pixel is left for the lane.
  auto advance = [&](int l, bool resume, bool inside)
  {
    for (;;)
    {
      LaneRay<Ray>& lane = lanes[l];
      if (resume)
      {
        if (lane.Walker->Resume(lane.State, inside, lane.Acc, lane.Length, true))
        {
          load(l);
          return true;
        }
        WritePixel(scratch, lane.Acc, lane.Length, lane.Pixel, rgba, pathLength);
      }
      int local;
      std::size_t first, last;
      if (!pixels.Next(local, first, last))
      {
        block.Active[l] = 0;
        return false;
      }
      const int i = i0 + local % tileWidth, j = j0 + local / tileWidth;
      lane.Pixel = static_cast<std::int64_t>(j) * view.Width + i;
      lane.R = MakeRay<Ray>(view, i, j);
      lane.Walker.emplace(ctx, lane.R, scratch.Counters, scratch.Stats, nullptr);
      lane.Acc = RayAccumulator();
      const double tLimit = options.DepthLimit ? options.DepthLimit[lane.Pixel] : Infinity;
      const double tStart = options.DepthStart ? options.DepthStart[lane.Pixel] : -Infinity;
      // The walk reaches the lanes past tStart: Continue skips the cells in front of it.
      lane.Walker->Begin(lane.State, entries.data() + first, static_cast<int>(last - first),
        tStart, tLimit, lane.Length, &eyeCells);
      if (lane.Walker->Continue(lane.State, lane.Acc, lane.Length, true))
      {
        load(l);
        return true;
      }
      WritePixel(scratch, lane.Acc, lane.Length, lane.Pixel, rgba, pathLength);
      resume = false;
    }
  };
  int running = 0;
  for (int l = 0; l < Lanes; ++l)
  {
    running += advance(l, false, false) ? 1 : 0;
  }
  while (running > 0)
  {
    RunLanes(block);
    for (int l = 0; l < Lanes; ++l)
    {
      if (block.Active[l] == 0 && block.Outcome[l] != LaneRunning)
      {
        const bool inside = unload(l);
        block.Outcome[l] = LaneRunning;
        running -= advance(l, true, inside) ? 0 : 1;
      }
    }
  }
  vs.Iterations += block.Iterations;
  vs.Steps += block.VectorSteps;
  vs.ExactSteps += block.ExactSteps;
  vs.RefinedValues += block.RefinedValues;
  std::uint64_t scalarIntegrated = 0;
  for (int k = 1; k < IntegrationReasons; ++k)
  {
    vs.Integrations[k] += block.Integrations[k];
    scalarIntegrated += block.Integrations[k];
  }
  vs.Integrations[IntegratedInLanes] += laneSteps - scalarIntegrated;
  scratch.Counters.Evaluations += block.Evaluations;
  scratch.Counters.RefinedValues += block.RefinedValues;
}

} // namespace detail
} // namespace meray

#endif
