#include "FaceCache.h"

#include "Parallel.h"

#include <algorithm>
#include <cstdint>

namespace meray
{
namespace detail
{

void FaceCache::Build(const UnstructuredMesh* mesh)
{
  this->Mesh = mesh;
  const std::int64_t nCells = mesh->GetNumberOfCells();
  // Offsets within a block fit a byte: 63 tetrahedra of 4 triangles, 15 other cells of 16, or
  // 7 hexagonal prisms of 20.
  this->BlockShift = mesh->IsTetrahedral() ? 6 : (mesh->GetKeyStride() == NarrowKeyStride ? 4 : 3);
  this->BlockBase.assign(((nCells - 1) >> this->BlockShift) + 1, 0);
  this->BlockOffset.resize(nCells);
  std::int64_t count = 0;
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    if ((c & ((std::int64_t(1) << this->BlockShift) - 1)) == 0)
    {
      this->BlockBase[c >> this->BlockShift] = count;
    }
    this->BlockOffset[c] =
      static_cast<std::uint8_t>(count - this->BlockBase[c >> this->BlockShift]);
    count += this->OwnedBefore(c, GetShapeFaces(mesh->GetCellShape(c))->Faces);
  }
  this->NumberOfFaces = count;
  this->NumberOfChunks = (count + ChunkSize - 1) / ChunkSize;
  this->Chunks.reset(new std::atomic<Component*>[this->NumberOfChunks]);
  for (std::int64_t k = 0; k < this->NumberOfChunks; ++k)
  {
    this->Chunks[k].store(nullptr, std::memory_order_relaxed);
  }
}

void FaceCache::Clear()
{
  for (std::int64_t k = 0; k < this->NumberOfChunks; ++k)
  {
    delete[] this->Chunks[k].exchange(nullptr);
  }
  this->AllocatedChunks = 0;
}

bool FaceCache::UpdateForView(const Context& ctx, const View& view, int threads)
{
  const bool update = this->AllocatedChunks > 0 && !SameViewFrame(this->RecordsView, view);
  if (!update)
  {
    this->RecordsView = view;
    return false;
  }
  ParallelForBlocks(this->Mesh->GetNumberOfCells(), threads,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t c = begin; c < end; ++c)
      {
        const ShapeFaces& faces = *GetShapeFaces(ctx.Shape(c));
        // Slots run over the owned faces' triangles in face and part order (Slot).
        for (int t = 0; t < TriangleSlots(faces); ++t)
        {
          int f, part;
          std::int64_t ids[3];
          if (!SlotTriangle(faces, t, f, part) || !this->Owns(c, f) ||
            !CellTriangleIds(ctx, c, t, ids))
          {
            continue;
          }
          const std::int64_t slot = this->FaceBase(c) + this->OwnedBefore(c, f) + part;
          Component* record = this->Find(slot);
          if (record &&
            record[0].load(std::memory_order_relaxed) == record[0].load(std::memory_order_relaxed))
          {
            FaceRecord values;
            Store(record, ComputeFaceRecord(ctx, ids, values), values);
          }
        }
      }
    });
  this->RecordsView = view; // only once every record is for it (the loop may throw)
  return true;
}

void FaceCache::Count(std::int64_t& touched, std::int64_t& ready) const
{
  touched = ready = 0;
  for (std::int64_t slot = 0; slot < this->NumberOfFaces; ++slot)
  {
    const Component* record = this->Find(slot);
    if (record)
    {
      const double g0 = record[0].load(std::memory_order_relaxed);
      const double g1 = record[1].load(std::memory_order_relaxed);
      touched += (g0 == g0 && g1 == g1) ? 1 : 0;
      ready += (std::isfinite(g0) && g1 == g1) ? 1 : 0;
    }
  }
}

std::size_t FaceCache::Bytes() const
{
  return this->BlockBase.capacity() * sizeof(std::int64_t) + this->BlockOffset.capacity() +
    static_cast<std::size_t>(this->NumberOfChunks) * sizeof(void*) +
    static_cast<std::size_t>(this->AllocatedChunks.load()) * 2 * ChunkSize * sizeof(Component);
}

// Computes the record of the face with vertex ids `ids` (any order) for the current view.
FaceState ComputeFaceRecord(const Context& ctx, const std::int64_t ids[3], FaceRecord& record)
{
  std::int64_t v[3] = { ids[0], ids[1], ids[2] };
  std::sort(v, v + 3);
  double x[3], y[3], z[3];
  for (int k = 0; k < 3; ++k)
  {
    const double* p = ctx.ViewPoint(v[k]);
    if (ctx.Type == Projection::Parallel)
    {
      x[k] = p[0];
      y[k] = p[1];
      z[k] = p[2];
    }
    else
    {
      if (!(p[2] > 0.0))
      {
        return FaceDegenerate;
      }
      x[k] = p[0] / p[2];
      y[k] = p[1] / p[2];
      z[k] = 1.0 / p[2];
    }
  }
  const double e1x = x[1] - x[0], e1y = y[1] - y[0], e2x = x[2] - x[0], e2y = y[2] - y[0];
  const double det = e1x * e2y - e1y * e2x;
  // Nearly edge-on faces (needles, slivers): see FaceRecordCondition.
  if (!(std::fabs(det) * FaceRecordCondition > std::fabs(e1x * e2y) + std::fabs(e1y * e2x)))
  {
    return FaceDegenerate;
  }
  if (ctx.Type == Projection::Perspective)
  {
    // The projected coordinates carry a rounding each (eps |x|), which the differences above
    // do not show: a face whose plane passes through the eye projects onto a line, its edge
    // vectors' cross components are rounding noise, and the test above may pass on noise alone
    // (TestRobustnessRegressions test15: ME 1.91 instead of 1.26 for a ray through such a face). The
    // slopes' relative error is about eps times `noise` over |det|, and 1/t = z_anchor + G . d
    // inherits it on its variation across the face, at most z_max - z_min against 1/t >= z_min:
    // the record is used while that keeps depths within ~1e-10 (relative).
    const double ex1 = std::fabs(x[0]) + std::fabs(x[1]), ey1 = std::fabs(y[0]) + std::fabs(y[1]);
    const double ex2 = std::fabs(x[0]) + std::fabs(x[2]), ey2 = std::fabs(y[0]) + std::fabs(y[2]);
    const double noise =
      ex1 * std::fabs(e2y) + std::fabs(e1x) * ey2 + ey1 * std::fabs(e2x) + std::fabs(e1y) * ex2;
    const double zMin = std::min(z[0], std::min(z[1], z[2]));
    const double zMax = std::max(z[0], std::max(z[1], z[2]));
    if (!(std::fabs(det) * FaceRecordProjectionCondition * zMin >= noise * (zMax - zMin)))
    {
      return FaceDegenerate;
    }
  }
  const double e1z = z[1] - z[0], e2z = z[2] - z[0];
  const double g0 = (e1z * e2y - e1y * e2z) / det, g1 = (e1x * e2z - e2x * e1z) / det;
  if (!std::isfinite(g0) || !std::isfinite(g1))
  {
    return FaceDegenerate;
  }
  record.G[0] = g0;
  record.G[1] = g1;
  return FaceReady;
}

} // namespace detail
} // namespace meray
