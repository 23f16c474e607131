#include "MEData.h"

#include "AvailableMemory.h"
#include "FaceCache.h"
#include "Parallel.h"

namespace meray
{
namespace detail
{

MEData::MEData() = default;
MEData::~MEData() = default;

bool MEData::Commit(const Context& geometry, TraversalMode mode, const View& view,
  std::int64_t recordLimit, int threads)
{
  // The tetrahedral records were sized for a limit and for point or cell scalars (whether
  // there are point records): decided again when either changes. Face caches are not limited.
  const bool redecide = this->Built && !this->Faces &&
    (recordLimit != this->BuiltLimit || geometry.CellScalars != this->BuiltCellScalars);
  if (mode != TraversalMode::ME || redecide)
  {
    this->Release();
  }
  if (mode != TraversalMode::ME)
  {
    return false;
  }
  if (!this->Built)
  {
    this->Build(geometry, recordLimit, threads);
  }
  if (!this->CellRecords.empty() && !geometry.CellScalars &&
    !(this->PointRecordsValid && SameViewFrame(this->PointRecordsView, view)))
  {
    this->FillPointRecords(geometry, threads);
    this->PointRecordsView = view;
  }
  return this->Faces && this->Faces->UpdateForView(geometry, view, threads);
}

namespace
{

// The records only speed the walk up (EME's steps on one cache line): where they would not fit,
// the walk reads the mesh's own arrays, as EME does, rather than the process being killed for
// them. A quarter of what is available stays free, for the frame and for whatever else runs.
bool RecordsFit(std::int64_t bytes, std::int64_t limit)
{
  if (limit >= 0)
  {
    return bytes <= limit;
  }
  const std::int64_t available = AvailableMemoryBytes();
  return available < 0 || bytes <= available / 4 * 3;
}

} // namespace

void MEData::Build(const Context& geometry, std::int64_t recordLimit, int threads)
{
  const UnstructuredMesh& mesh = *geometry.Mesh;
  const std::int64_t nCells = mesh.GetNumberOfCells();
  const std::int64_t nPoints = mesh.GetNumberOfPoints();
  this->BuiltLimit = recordLimit;
  this->BuiltCellScalars = geometry.CellScalars;
  this->Declined = 0;
  // Kept only once built: a build that throws (out of memory) leaves nothing half built.
  if (mesh.IsTetrahedral() && nCells <= INT32_MAX && nPoints <= INT32_MAX)
  {
    const std::int64_t bytes = nCells * static_cast<std::int64_t>(sizeof(CellRecord)) +
      (geometry.CellScalars ? 0 : nPoints * static_cast<std::int64_t>(sizeof(PointRecord)));
    if (!RecordsFit(bytes, recordLimit))
    {
      this->Declined = bytes;
      this->Built = true;
      return;
    }
    HugePageVector<CellRecord> records(static_cast<std::size_t>(nCells));
    const std::int64_t* connectivity = mesh.GetConnectivity();
    // On the renderer's threads: built on one, it was a large part of ME's first frame
    // (docs/performance.md).
    ParallelForBlocks(nCells, threads,
      [&](std::int64_t begin, std::int64_t end, int)
      {
        for (std::int64_t c = begin; c < end; ++c)
        {
          CellRecord& r = records[c];
          for (int k = 0; k < 4; ++k)
          {
            r.Points[k] = static_cast<std::int32_t>(connectivity[4 * c + k]);
            r.Neighbors[k] = mesh.GetNeighbor(c, k);
          }
        }
      });
    this->CellRecords = std::move(records);
  }
  else
  {
    std::unique_ptr<FaceCache> faces(new FaceCache);
    faces->Build(&mesh);
    this->Faces = std::move(faces);
  }
  this->Built = true;
}

void MEData::FillPointRecords(const Context& geometry, int threads)
{
  const std::int64_t nPoints = geometry.Mesh->GetNumberOfPoints();
  this->PointRecordsValid = false;
  this->PointRecords.resize(static_cast<std::size_t>(nPoints));
  ParallelForBlocks(nPoints, threads,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t k = begin; k < end; ++k)
      {
        double* r = this->PointRecords[k].Values;
        const double* p = geometry.ViewPoint(k);
        r[0] = p[0];
        r[1] = p[1];
        r[2] = p[2];
        r[3] = geometry.Scalar(k);
      }
    });
  this->PointRecordsValid = true;
}

void MEData::Wire(Context& ctx) const
{
  ctx.Cache = this->Faces.get();
  if (this->CellRecords.empty())
  {
    return;
  }
  ctx.CellRecords = reinterpret_cast<const std::int32_t*>(this->CellRecords.data());
  if (this->PointRecordsValid)
  {
    // Every reader of a point's view point and scalar takes them from the records: the same
    // values, on the lines the lanes read, where the plain arrays' lines would be cold (the
    // exact steps, a few percent of the steps, read four of them each).
    ctx.PointRecords = this->PointRecords.front().Values;
    ctx.ViewPoints = ctx.PointRecords;
    ctx.ViewStride = 4;
    ctx.ScalarsF = nullptr;
    ctx.ScalarsD = ctx.PointRecords + 3;
    ctx.ScalarStride = 4;
  }
}

void MEData::Release()
{
  this->Built = false;
  this->Declined = 0;
  this->CellRecords = decltype(this->CellRecords)();
  this->PointRecords = decltype(this->PointRecords)();
  this->PointRecordsValid = false;
  this->Faces.reset();
}

void MEData::MeshChanged()
{
  this->Release();
}

void MEData::PointsMoved()
{
  this->PointRecordsValid = false;
  if (this->Faces)
  {
    this->Faces->Clear();
  }
}

void MEData::ScalarsChanged()
{
  // Face records hold geometry only (exit scalars come from the barycentric weights), so new
  // scalars or a new transfer function keep them.
  this->PointRecordsValid = false;
}

std::size_t MEData::Bytes() const
{
  return this->CellRecords.capacity() * sizeof(CellRecord) +
    this->PointRecords.capacity() * sizeof(PointRecord) + (this->Faces ? this->Faces->Bytes() : 0);
}

std::int64_t MEData::CachedFaceCount() const
{
  std::int64_t touched = 0, ready = 0;
  if (this->Faces)
  {
    this->Faces->Count(touched, ready);
  }
  return ready;
}

} // namespace detail
} // namespace meray
