/**
 * @file Visibility.h
 * @brief Empty-space skipping: the cells a frame walks, and the faces rays enter them through
 * (internal to the renderer).
 */
#ifndef meray_Visibility_h
#define meray_Visibility_h

#include "FaceKeyList.h"
#include "TransferFunction.h"
#include "WalkContext.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meray
{
namespace detail
{

// Kept for one transfer function (version) and one set of scalars and points.
class Visibility
{
public:
  // The visible-cell mask for the transfer function of `geometry` (mesh, points, scalars),
  // recomputed when it, the scalars or the points changed since (`rebuilt`); nullptr when
  // every cell is visible.
  const std::uint64_t* Update(const Context& geometry, int threads, bool& rebuilt);
  // The faces rays enter: the mesh's boundary, or, under the mask Update returned, those of
  // the visible cells facing skipped cells or none.
  const FaceKeyList& EntryFaces(const UnstructuredMesh& mesh, const std::uint64_t* visible) const
  {
    return visible ? this->Faces : mesh.GetBoundaryFaces();
  }
  // The scalars, the points or the mesh changed.
  void Invalidate() { this->Valid = false; }
  std::int64_t VisibleCells() const { return this->Count; }
  std::size_t Bytes() const
  {
    return this->Mask.capacity() * sizeof(std::uint64_t) + this->Faces.Bytes();
  }

private:
  void FindEntryFaces(const Context& geometry, int threads);

  bool Valid = false;
  std::uint64_t FunctionVersion = 0;
  const TransferFunction* Function = nullptr;
  std::vector<std::uint64_t> Mask; // bit c: cell c is walked
  FaceKeyList Faces;               // triangles of visible cells facing skipped cells or none
  std::int64_t Count = 0;          // visible cells
};

} // namespace detail
} // namespace meray

#endif
