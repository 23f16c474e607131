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
#include "WalkContext.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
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
  std::vector<Entry> Entries;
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
}

template <class Ray>
void RenderTile(const Context& ctx, const View& view, const RenderOptions& options,
  const std::vector<FrontFace>& faces, const std::int32_t* tileFaces, std::int32_t tileFaceCount,
  int i0, int i1, int j0, int j1, const std::vector<std::int64_t>& eyeCells, ThreadScratch& scratch,
  float* rgba, float* pathLength)
{
  std::vector<Entry>& entries = scratch.Entries;
  entries.clear();
  const int tileWidth = i1 - i0;
  for (std::int32_t k = 0; k < tileFaceCount; ++k)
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
  scratch.PeakEntryBytes = std::max(scratch.PeakEntryBytes, entries.capacity() * sizeof(Entry));
  std::sort(entries.begin(), entries.end(), EntryLess);
  scratch.Stats.Entries += entries.size();
  // Each pixel with entries is walked; with the eye inside the mesh, every pixel is.
  const int tilePixels = tileWidth * (j1 - j0);
  std::size_t first = 0;
  for (int local = 0; local < tilePixels; ++local)
  {
    std::size_t last = first;
    while (last < entries.size() && entries[last].Pixel == local)
    {
      ++last;
    }
    if (last == first && eyeCells.empty())
    {
      continue;
    }
    const int i = i0 + local % tileWidth, j = j0 + local / tileWidth;
    const std::int64_t pixel = static_cast<std::int64_t>(j) * view.Width + i;
    const double tLimit = options.DepthLimit ? options.DepthLimit[pixel] : Infinity;
    const Ray ray = MakeRay<Ray>(view, i, j);
    RayWalker<Ray> walker(ctx, ray, scratch.Counters, scratch.Stats, nullptr);
    RayAccumulator acc;
    double length = 0.0;
    walker.Run(
      entries.data() + first, static_cast<int>(last - first), tLimit, acc, length, &eyeCells);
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
    first = last;
  }
}

} // namespace detail
} // namespace meray

#endif
