/**
 * @file FaceCache.h
 * @brief ME mode in meshes of other cells than tetrahedra: the lazily filled cache of face
 * records (each face's depth as an affine function of the ray coordinates), and the exit depth
 * read from it (internal to the renderer; MEData owns it).
 */
#ifndef meray_FaceCache_h
#define meray_FaceCache_h

#include "CompilerHints.h"
#include "Rays.h"
#include "WalkContext.h"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

namespace meray
{
namespace detail
{

// Depth slopes of a face, relative to its lowest-id vertex (the anchor). Parallel:
// t = t_a + G . (x - x_a, y - y_a). Perspective: 1/t is affine in (u, v) = (x/z, y/z) with the
// same layout. Doubles, so ME walks are as exact as EME walks; the scalar at the exit comes from
// the barycentric weights the edge tests produce anyway, in both modes.
struct FaceRecord
{
  double G[2];
};

enum FaceState : std::uint8_t
{
  FaceReady = 0,
  FaceDegenerate = 1 // parallel to the rays or behind the eye: use barycentric weights
};

// Computes the record of the face with vertex ids `ids` (any order) for the current view.
FaceState ComputeFaceRecord(const Context& ctx, const std::int64_t ids[3], FaceRecord& record);

// ME face cache: a triangle is numbered by its owner (the lower id of its two cells, or its
// only cell), through a prefix count of owned triangles (an n-gon owns n - 2): an int64 per block
// of cells plus a byte per cell within its block. Records live in chunks allocated the first
// time a triangle of the chunk is needed, each component an atomic double: NaN = not
// computed, +inf in G[0] = degenerate (use the barycentric weights), finite = ready. A record
// depends only on the view and the face, so threads that compute the same one write the same
// values: a reader that sees a NaN in either component computes it (again); any non-NaN value
// it sees is the right one. No per-triangle state byte, no locks.
struct FaceCache
{
  static constexpr std::int64_t ChunkSize = 1024;
  using Component = std::atomic<double>;

  const UnstructuredMesh* Mesh = nullptr;
  int BlockShift = 6;                    // 64 cells per block for tetrahedra, 16 or 8 otherwise:
  std::vector<std::int64_t> BlockBase;   // owned triangles before the block
  std::vector<std::uint8_t> BlockOffset; // ... and before the cell within its block (< 256)
  std::int64_t NumberOfFaces = 0;
  std::unique_ptr<std::atomic<Component*>[]> Chunks; // 2 * ChunkSize components each
  std::int64_t NumberOfChunks = 0;
  std::atomic<std::int64_t> AllocatedChunks{ 0 };
  View RecordsView; // the view the stored records were computed for

  ~FaceCache() { this->Clear(); }

  bool Owns(std::int64_t cell, int face) const
  {
    const std::int32_t n = this->Mesh->GetNeighbor(cell, face);
    return n < 0 || n > cell;
  }

  // Triangles of the faces of `cell` before `face` that the cell owns.
  std::int64_t OwnedBefore(std::int64_t cell, int face) const
  {
    const ShapeFaces& faces = *GetShapeFaces(this->Mesh->GetCellShape(cell));
    std::int64_t count = 0;
    for (int f = 0; f < face; ++f)
    {
      count += this->Owns(cell, f) ? faces.Size[f] - 2 : 0;
    }
    return count;
  }

  std::int64_t FaceBase(std::int64_t cell) const
  {
    return this->BlockBase[cell >> this->BlockShift] + this->BlockOffset[cell];
  }

  void Build(const UnstructuredMesh* mesh);
  // Drops every record (the points moved).
  void Clear();

  // The slot of triangle `half` of face `face` of `cell`. Halves are numbered independently of
  // the face's orientation (CellShapes.h), so both cells of a quad name its triangles alike.
  std::int64_t Slot(std::int64_t cell, int face, int half) const
  {
    std::int64_t owner = cell;
    int ownerFace = face;
    const std::int32_t n = this->Mesh->GetNeighbor(cell, face);
    if (n >= 0 && n < cell)
    {
      owner = n;
      ownerFace = this->Mesh->FindSharedFace(cell, n);
    }
    return this->FaceBase(owner) + this->OwnedBefore(owner, ownerFace) + half;
  }

  // The record's two components, or nullptr while its chunk does not exist.
  Component* Find(std::int64_t slot) const
  {
    // Slots are not negative: unsigned, the quotient and remainder are a shift and a mask.
    const auto index = static_cast<std::uint64_t>(slot);
    Component* chunk = this->Chunks[index / ChunkSize].load(std::memory_order_acquire);
    return chunk ? chunk + 2 * (index % ChunkSize) : nullptr;
  }

  // The record's components, allocating its chunk (all NaN) if needed.
  Component* Record(std::int64_t slot)
  {
    std::atomic<Component*>& chunk = this->Chunks[slot / ChunkSize];
    Component* records = chunk.load(std::memory_order_acquire);
    if (records == nullptr)
    {
      auto* fresh = new Component[2 * ChunkSize];
      for (std::int64_t k = 0; k < 2 * ChunkSize; ++k)
      {
        fresh[k].store(std::numeric_limits<double>::quiet_NaN(), std::memory_order_relaxed);
      }
      if (chunk.compare_exchange_strong(records, fresh, std::memory_order_acq_rel))
      {
        records = fresh;
        ++this->AllocatedChunks;
      }
      else
      {
        delete[] fresh; // another thread allocated it first; `records` now holds its chunk
      }
    }
    return records + 2 * (slot % ChunkSize);
  }

  static void Store(Component* record, FaceState state, const FaceRecord& values)
  {
    const bool ready = state == FaceReady;
    record[1].store(ready ? values.G[1] : 0.0, std::memory_order_relaxed);
    record[0].store(ready ? values.G[0] : Infinity, std::memory_order_relaxed);
  }

  // A new view: recomputes, in place, the records computed for another view. Returns whether
  // it had any.
  bool UpdateForView(const Context& ctx, const View& view, int threads);

  // Records computed (ready or degenerate), and those ready.
  void Count(std::int64_t& touched, std::int64_t& ready) const;
  std::size_t Bytes() const;
};

// ME: the depth where `ray` crosses triangle `half` of face `face` of `cell` (vertex ids a, b, c),
// from its cached record (created if needed); false where the record is degenerate.
template <class Ray>
MERAY_ALWAYS_INLINE bool CachedExitDepth(const Context& ctx, const Ray& ray, std::int64_t cell,
  int face, int half, std::int64_t a, std::int64_t b, std::int64_t c, double& t1)
{
  FaceCache& cache = *ctx.Cache;
  const std::int64_t slot = cache.Slot(cell, face, half);
  FaceRecord record;
  const FaceCache::Component* stored = cache.Find(slot);
  if (stored)
  {
    record.G[0] = stored[0].load(std::memory_order_relaxed);
    record.G[1] = stored[1].load(std::memory_order_relaxed);
  }
  if (!stored || record.G[0] != record.G[0] || record.G[1] != record.G[1])
  {
    // Not computed yet (or being written): compute and publish it. The values do not
    // depend on which thread computes them, so images are thread-count independent.
    const std::int64_t ids[3] = { a, b, c };
    const FaceState computed = ComputeFaceRecord(ctx, ids, record);
    FaceCache::Store(cache.Record(slot), computed, record);
    if (computed != FaceReady)
    {
      return false;
    }
  }
  else if (record.G[0] == Infinity)
  {
    return false; // degenerate
  }
  const std::int64_t anchor = std::min(a, std::min(b, c));
  const double* q = ctx.ViewPoint(anchor);
  if constexpr (std::is_same<Ray, OrthoRay>::value)
  {
    t1 = q[2] + record.G[0] * (ray.Ox - q[0]) + record.G[1] * (ray.Oy - q[1]);
  }
  else
  {
    // 1/t = 1/z_a + G . ((U, V) - (x_a, y_a) / z_a), multiplied through by z_a > 0 (a ready
    // record's vertices are in front of the eye): one division instead of four.
    const double scaled =
      1.0 + record.G[0] * (ray.U * q[2] - q[0]) + record.G[1] * (ray.V * q[2] - q[1]);
    if (!(scaled > 0.0))
    {
      return false;
    }
    t1 = q[2] / scaled;
  }
  return std::isfinite(t1);
}
} // namespace detail
} // namespace meray

#endif
