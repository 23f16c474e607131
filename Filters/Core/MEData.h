/**
 * @file MEData.h
 * @brief What ME mode keeps between frames, and its one update per frame (internal to the
 * renderer).
 *
 * ME trades memory for steps: in a tetrahedral mesh a 32-byte record per cell (its points and
 * neighbours, one cache line a step) and per point its view point and scalar; in other meshes
 * the lazily computed face records of FaceCache.h. EME keeps none of it. This is the only
 * object that decides from the mode what exists: Commit() brings it to the frame (or drops it
 * for EME) and Wire() shows it to the walk, so no other place asks which mode runs.
 */
#ifndef meray_MEData_h
#define meray_MEData_h

#include "HugePages.h"
#include "RenderOptions.h"
#include "View.h"
#include "WalkContext.h"

#include <cstddef>
#include <cstdint>
#include <memory>

namespace meray
{
namespace detail
{
struct FaceCache;

class MEData
{
public:
  MEData();
  ~MEData();
  MEData(const MEData&) = delete;
  MEData& operator=(const MEData&) = delete;

  // The frame's one step, after its points are in the view frame (`geometry`: mesh, view
  // points, scalars): EME drops everything; ME builds what the mesh needs the first time,
  // refreshes point records made for other view points or scalars, and recomputes face records
  // computed for another view. `recordLimit`: RenderOptions::RecordMemoryLimit. Returns whether
  // face records were recomputed.
  bool Commit(const Context& geometry, TraversalMode mode, const View& view,
    std::int64_t recordLimit, int threads);
  // Points the frame's context at the records (after Commit).
  void Wire(Context& ctx) const;

  // What made the records stale: a new mesh drops everything; moved points drop the face
  // records and the point records; new scalars the point records.
  void MeshChanged();
  void PointsMoved();
  void ScalarsChanged();

  std::size_t Bytes() const;
  // What the tetrahedral records would have taken, when RecordMemoryLimit declined them (0
  // when they were built, or are not this mesh's kind).
  std::int64_t DeclinedBytes() const { return this->Declined; }
  // Face records computed and ready.
  std::int64_t CachedFaceCount() const;

private:
  struct alignas(32) CellRecord
  {
    std::int32_t Points[4];
    std::int32_t Neighbors[4]; // -1: none
  };
  static_assert(sizeof(CellRecord) == 32, "a cell record is 8 int32 (Context::CellRecords)");
  struct alignas(32) PointRecord
  {
    double Values[4]; // view point, scalar
  };

  void Build(const Context& geometry, std::int64_t recordLimit, int threads);
  void FillPointRecords(const Context& geometry, int threads);
  void Release();

  bool Built = false;
  std::int64_t BuiltLimit = -1;  // the RecordMemoryLimit the build decided with
  bool BuiltCellScalars = false; // ... and the scalars' kind (cell scalars: no point records)
  std::int64_t Declined = 0;
  // Tetrahedral meshes (ids below 2^31): what a step of the walk reads of the mesh, one cache
  // line instead of the connectivity's and the packed neighbours' (whose delta decoding and
  // escapes it also saves). Exit depths there come from the barycentric weights the step
  // computes anyway for the exit scalar, as in EME: a cached face record only added work, so
  // these meshes have no face records.
  HugePageVector<CellRecord> CellRecords;
  // With the cell records and point scalars: the vectorised walk loads a lane's apex in one
  // 32-byte row instead of four gathers.
  HugePageVector<PointRecord> PointRecords;
  bool PointRecordsValid = false;
  View PointRecordsView; // the view frame the point records were made in
  std::unique_ptr<FaceCache> Faces; // other meshes
};

} // namespace detail
} // namespace meray

#endif
