/**
 * @file UnstructuredMesh.h
 * @brief Topology of a mesh of linear 3D cells (tetrahedra, hexahedra, voxels, wedges,
 * pyramids): per-vertex use-sets and per-cell face neighbours.
 *
 * The mesh does not own coordinates or connectivity: it points at the caller's arrays (in the
 * VTK glue, the vtkUnstructuredGrid's own connectivity, offsets and cell types), so the only
 * memory it adds is what the ray walk needs. Faces are numbered per shape as in CellShapes.h
 * (for a tetrahedron face f is opposite vertex f). `Build()` runs in linear time: one pass
 * counts the cells around each vertex, one fills the use-sets (CSR), then each face finds its
 * neighbour by scanning the use-set of one of its vertices (all-tetrahedral meshes instead
 * gather each face at its smallest vertex and pair the two cells with the same face there).
 * The use-sets are released once the neighbours are known unless asked to be kept.
 *
 * Neighbours of cell c are stored from NeighborBase(c): c * (faces of the shape) when every
 * cell has the same shape (tetrahedra: 4 per cell, hexahedra: 6, as in the thesis' Table 2),
 * else the cell's connectivity offset: consecutive offsets differ by the cell's point count,
 * never smaller than its face count, so the slots of two cells never overlap and mixed meshes
 * need no face-offset array (a hexahedron then leaves 2 of its 8 slots unused). Neighbour ids
 * are 32-bit: at most 2,147,483,647 cells. Boundary triangles are face keys (CellShapes.h),
 * 32-bit where they fit (FaceKeyList.h).
 */
#ifndef meray_UnstructuredMesh_h
#define meray_UnstructuredMesh_h

#include "CellShapes.h"
#include "FaceKeyList.h"
#include "HugePages.h"

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

namespace meray
{

/// Mesh counts in the thesis' Table 3 form.
struct MeshStatistics
{
  std::int64_t Points = 0;         ///< vertices of the grid
  std::int64_t BoundaryPoints = 0; ///< vertices on at least one boundary face
  std::int64_t Faces = 0;          ///< distinct faces (triangles and quadrilaterals)
  std::int64_t BoundaryFaces = 0;  ///< faces with one incident cell
  std::int64_t Cells = 0;          ///< cells
  std::int64_t UnusedPoints = 0;   ///< vertices used by no cell
};

class UnstructuredMesh
{
public:
  /// Tetrahedra only: 4 point ids per cell, cell-major. Not copied; must outlive the mesh.
  void SetCells(const std::int64_t* connectivity, std::int64_t numberOfCells);
  /// Any linear cells: `shapes` (one CellShape per cell, VTK's type numbers) and `offsets`
  /// (numberOfCells + 1 entries into `connectivity`, as in vtkCellArray). `offsets` may be
  /// null when all cells have the same shape. Not copied; must outlive the mesh.
  void SetCells(const std::int64_t* connectivity, const std::int64_t* offsets,
    const std::uint8_t* shapes, std::int64_t numberOfCells);
  void SetNumberOfPoints(std::int64_t numberOfPoints) { this->NumberOfPoints = numberOfPoints; }

  /// Builds use-sets and neighbours. Returns false and sets `Error()` on bad input: unknown
  /// cell types, point ids out of range, a cell repeating a vertex, a face shared by more than
  /// two cells, or two cells sharing more than one face.
  bool Build(bool keepUseSets = false, int numberOfThreads = 1);
  /// Optional progress callback of Build(), called on the calling thread with the fraction
  /// done: increasing, about every 1 % of the neighbour search, and 1 at the end. Returning
  /// false (before the final 1) aborts the build: Build() returns false, Error() says it was
  /// aborted and the mesh has no topology. Empty (the default): never called.
  void SetProgress(std::function<bool(double)> progress) { this->Progress = std::move(progress); }

  const std::string& Error() const { return this->ErrorMessage; }

  std::int64_t GetNumberOfCells() const { return this->NumberOfCells; }
  std::int64_t GetNumberOfPoints() const { return this->NumberOfPoints; }
  /// True when every cell is a tetrahedron.
  bool IsTetrahedral() const { return this->Uniform && this->UniformShape == ShapeTetra; }
  int GetCellShape(std::int64_t cell) const
  {
    return this->Uniform ? this->UniformShape : this->Shapes[cell];
  }
  std::int64_t GetPointBase(std::int64_t cell) const
  {
    return this->Uniform ? this->UniformPoints * cell : this->Offsets[cell];
  }
  std::int64_t GetNeighborBase(std::int64_t cell) const
  {
    return this->Uniform ? this->UniformFaces * cell : this->Offsets[cell];
  }
  const std::int64_t* GetCellPoints(std::int64_t cell) const
  {
    return this->Connectivity + this->GetPointBase(cell);
  }
  const std::int64_t* GetConnectivity() const { return this->Connectivity; }
  /// The offsets and shapes SetCells() was given (null: none given).
  const std::int64_t* GetOffsets() const { return this->Offsets; }
  const std::uint8_t* GetShapes() const { return this->Shapes; }
  /// Neighbour across face f of `cell`, or -1 on the boundary.
  std::int32_t GetNeighbor(std::int64_t cell, int face) const
  {
    return this->NeighborAt(this->GetNeighborBase(cell) + face, cell);
  }
  /// The neighbour in slot `slot` (= GetNeighborBase(cell) + face) of `cell`.
  ///
  /// Neighbours are stored packed, as differences `neighbour - cell` in the fewest bytes (2, 3
  /// or 4, little-endian) that hold all but at most 1/1000 of them; 0 means the boundary (no
  /// cell neighbours itself) and the most negative value of the width an escape, whose
  /// neighbour is found in a short sorted list. Meshes whose cell order follows space (those
  /// built from structured data, TetGen's) fit in 2 or 3 bytes per face instead of 4.
  std::int32_t NeighborAt(std::int64_t slot, std::int64_t cell) const
  {
    std::int32_t raw;
    std::memcpy(&raw, this->Packed.data() + this->PackedWidth * slot, sizeof(raw));
    const std::int32_t delta =
      static_cast<std::int32_t>(static_cast<std::uint32_t>(raw) << this->PackedShift) >>
      this->PackedShift;
    if (delta == 0)
    {
      return -1;
    }
    if (delta == this->PackedEscape)
    {
      return this->EscapedNeighbor(slot);
    }
    return static_cast<std::int32_t>(cell + delta);
  }
  /// The packed layout, for code that inlines NeighborAt (see there).
  const std::uint8_t* GetPackedNeighbors() const { return this->Packed.data(); }
  int GetPackedNeighborWidth() const { return this->PackedWidth; }
  int GetPackedNeighborShift() const { return this->PackedShift; }
  std::int32_t GetPackedNeighborEscape() const { return this->PackedEscape; }
  std::int32_t EscapedNeighbor(std::int64_t slot) const;
  /// Neighbour differences that did not fit the packed width.
  std::int64_t GetNumberOfEscapedNeighbors() const
  {
    return static_cast<std::int64_t>(this->EscapeSlots.size());
  }
  /// Pack neighbours in 2 or 3 bytes when they fit (default true; false: always 4 bytes, for
  /// measurements). Set before Build().
  void SetPackNeighbors(bool pack) { this->PackNeighborsEnabled = pack; }
  /// True once Build() succeeded (the topology exists).
  bool HasTopology() const { return !this->Packed.empty(); }
  /// The face of `neighbor` shared with `cell`, or -1.
  int FindSharedFace(std::int64_t cell, std::int64_t neighbor) const;

  /// Boundary triangles as cell * GetKeyStride() + triangle slot (CellShapes.h), in increasing
  /// order.
  const FaceKeyList& GetBoundaryFaces() const { return this->BoundaryFaces; }
  /// The stride of face keys: WideKeyStride when the mesh has hexagonal prisms.
  int GetKeyStride() const { return this->KeyStride; }

  /// Use-sets (only while kept): cells incident on `point` are
  /// UseSetCells[UseSetOffsets[point] .. UseSetOffsets[point + 1]).
  const HugePageVector<std::int64_t>& GetUseSetOffsets() const { return this->UseSetOffsets; }
  const HugePageVector<std::int32_t>& GetUseSetCells() const { return this->UseSetCells; }

  /// Counts per shape (index CellShape - ShapeTetra) of the last Build().
  const std::int64_t* GetShapeCounts() const { return this->ShapeCounts; }

  MeshStatistics ComputeStatistics() const;

  /// Bytes held by the neighbour table, the boundary-face list and the use-sets (if kept).
  std::size_t GetNeighborBytes() const
  {
    return this->Neighbors.capacity() * sizeof(std::int32_t) + this->Packed.capacity() +
      this->EscapeSlots.capacity() * sizeof(std::int64_t) +
      this->EscapeValues.capacity() * sizeof(std::int32_t);
  }
  std::size_t GetBoundaryFaceBytes() const
  {
    return this->BoundaryFaces.Bytes();
  }
  std::size_t GetUseSetBytes() const
  {
    return this->UseSetOffsets.capacity() * sizeof(std::int64_t) +
      this->UseSetCells.capacity() * sizeof(std::int32_t);
  }
  /// Largest number of bytes held at once during the last Build().
  std::size_t GetPeakBuildBytes() const { return this->PeakBuildBytes; }

private:
  const std::int64_t* Connectivity = nullptr;
  const std::int64_t* Offsets = nullptr;
  const std::uint8_t* Shapes = nullptr;
  std::int64_t NumberOfCells = 0;
  std::int64_t NumberOfPoints = 0;
  bool Uniform = true;
  int UniformShape = ShapeTetra;
  int UniformPoints = 4;
  int UniformFaces = 4;
  std::int64_t ShapeCounts[NumberOfShapes] = {};
  int KeyStride = NarrowKeyStride;
  // Build() fills Neighbors (one int32 per face slot), then packs them and releases it. The
  // build's arrays are sized without a serial fill, on huge pages as the walk's: first touched
  // by parallel loops (a page fault every 4 KiB in small pages) and mostly written at random (a
  // TLB miss most writes; docs/performance.md, "The topology build on huge pages").
  HugePageVector<std::int32_t> Neighbors;
  HugePageVector<std::uint8_t> Packed;
  int PackedWidth = 4, PackedShift = 0;
  bool PackNeighborsEnabled = true;
  std::int32_t PackedEscape = 0;
  std::vector<std::int64_t> EscapeSlots; // sorted
  std::vector<std::int32_t> EscapeValues;
  // The neighbours packed (PackedWidth) and the triangles with no neighbour, in key order.
  void PackNeighbors(int threads);
  FaceKeyList BoundaryFaces;
  HugePageVector<std::int64_t> UseSetOffsets;
  HugePageVector<std::int32_t> UseSetCells;
  // The use-sets list each tetrahedron at its two lowest vertices only: where the key pairing
  // gathers all its faces (BuildUseSets).
  bool LowestTwoUseSets = false;
  std::size_t PeakBuildBytes = 0;
  std::function<bool(double)> Progress;
  // Build()'s stages, in order; those returning bool set ErrorMessage when they fail
  // (FindNeighbors only stops, when the progress callback says so).
  // Shapes, their counts, the key stride; uniform meshes need no offsets.
  bool ClassifyCells(int threads);
  // Every point id in range and no cell repeating one (nothing later can index out of range).
  bool CheckPointIds(int threads);
  // Each point's cells (CSR), in increasing order whatever the threads.
  // `lowestTwo`: each tetrahedron listed at its two lowest vertices only (LowestTwoUseSets).
  void BuildUseSets(int threads, bool lowestTwo);
  // All tetrahedra, and point ids that fit a face key's two 32-bit halves: FindNeighbors pairs
  // faces by keys instead of searching.
  bool PairsByKeys() const
  {
    return this->IsTetrahedral() && this->NumberOfPoints <= (std::int64_t(1) << 32);
  }
  // Each face's other cell; faces shared by more than two cells in `nonManifold` (per thread).
  // `paired`: tetrahedra paired by their faces' keys, which proves what CheckNeighbors checks.
  bool FindNeighbors(int threads, std::vector<std::int64_t>& nonManifold, bool& paired);
  // No two cells sharing two faces, no non-manifold face.
  bool CheckNeighbors(const std::vector<std::int64_t>& nonManifold, int threads);
  // Build() after an abort: releases what it built, sets the message, returns false.
  bool Abort();
  std::string ErrorMessage;
};

} // namespace meray

#endif
