/**
 * @class   vtkMERayGridCells
 * @brief   The linear 3D cells of a vtkUnstructuredGrid as the core's cell arrays.
 *
 * Convert() points a meray::UnstructuredMesh at the grid's connectivity, offsets and cell
 * types: in place when the grid stores 64-bit ids and every cell is rendered as it is, else
 * through copies kept here. Vertices, lines and 2D cells are left out with a warning;
 * quadratic cells are cut into linear cells of their own nodes (meray::GetLinearPieces); then
 * GetCellIds() maps each rendered cell to its input cell. Cells with repeated points are
 * rendered as the cells they collapse to, or left out where they have no volume
 * (meray::CollapseCell), with a warning counting them; any other cell is refused, since a
 * silently missing cell would be a hole in the picture.
 *
 * A plain C++ class, not wrapped: vtkMERayVolumeMapper's private helper.
 *
 * @sa vtkMERayInputTracker vtkMERayVolumeMapper
 */
#ifndef vtkMERayGridCells_h
#define vtkMERayGridCells_h

#include "vtkMERayLagrangeCells.h"
#include "vtkType.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

class vtkDataArray;
class vtkObject;
class vtkUnstructuredGrid;
namespace meray
{
class UnstructuredMesh;
}

class vtkMERayGridCells
{
public:
  /**
   * Sets `mesh`'s cells and number of points from `input` (its checks on `threads` threads).
   * Warnings (cells left out or collapsed) are reported by `reporter`. Returns false, with GetError() set, when the grid
   * has a cell meray cannot render or no 3D cell at all.
   */
  bool Convert(vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh, vtkObject* reporter,
    int threads, int cellOrder);

  /// The last Convert()'s cells: in a space-filling order (meray::MortonCellOrder), and how
  /// scattered the input's order was (meray::ConsecutiveCellSpread; 0 when not measured).
  bool GetReordered() const { return this->Reordered; }
  /// Whether GetCellIds() only reorders the input's cells (each rendered once, whole).
  bool GetCellIdsPermute() const { return this->Permuted; }
  double GetCellSpread() const { return this->CellSpread; }

  const std::string& GetError() const { return this->Error; }

  /// Input cells of VTK type `type` (a quadratic cell) rendered as linear pieces by the last
  /// Convert().
  vtkIdType GetNumberOfSubdividedCells(int type) const
  {
    return type >= 0 && type < 256 ? this->Subdivided[type] : 0;
  }

  /// Input cell id of each rendered cell when cells were left out or cut into pieces; empty
  /// when every input cell is one rendered cell.
  const std::vector<vtkIdType>& GetCellIds() const { return this->CellIds; }

  /**
   * After Convert(input0, mesh): `input` holds the same cells as input0 in other arrays (a
   * reader's next time step): `mesh` reads them from `input` from now on, where it read
   * input0's arrays in place, and its topology stays valid. False (nothing changed) for cells
   * whose copies depend on more than their arrays (polyhedra, whose face streams are not
   * compared).
   */
  bool ReadFrom(vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh);

  /// Bytes of the copies (none when the grid's arrays are used in place).
  std::size_t GetCopiedBytes() const;

  /// Polyhedra coned from their centre (Polyhedra.h) add one point each after the input's:
  /// point input->GetNumberOfPoints() + k is centre k, the mean of its polyhedron's vertices.
  vtkIdType GetNumberOfCentres() const
  {
    return static_cast<vtkIdType>(this->CentreOffsets.size()) - 1;
  }
  /// Centre k's coordinates at `points`, and its value of component 0 of `values`.
  void GetCentre(vtkDataArray* points, vtkIdType k, double xyz[3]) const;
  double GetCentreValue(vtkDataArray* values, vtkIdType k) const;
  /// Point `id` of the rendered mesh at `points`: an input point or a centre.
  void GetPoint(vtkDataArray* points, vtkIdType id, double xyz[3]) const;

  /**
   * Hexahedra and voxels of `mesh` whose corners at `points` are not all oriented alike (the
   * cell folds through itself), decided with exact predicates.
   */
  static vtkIdType CountTangledCells(const meray::UnstructuredMesh& mesh, vtkDataArray* points);

  /**
   * Whether every cell of `mesh` has zero volume at `points` (all its points in one plane, or
   * folded so that its signed parts cancel), decided with exact predicates: such a grid has no
   * inside, and its image is blank.
   */
  bool AllCellsFlat(const meray::UnstructuredMesh& mesh, vtkDataArray* points) const;

  /**
   * Input cells cut into pieces (quadratic cells, polyhedra) whose pieces at `points` are not
   * all oriented alike, decided with exact predicates: the cell folds through itself, its
   * nodes misordered (as a reader may leave them) or its curvature inverting it.
   */
  vtkIdType CountFoldedCells(const meray::UnstructuredMesh& mesh, vtkDataArray* points) const;

private:
  bool Fail(const std::string& message);
  void ReleaseCopies();
  std::size_t GetCentreBytes() const;
  // The cells of `input` (about `rendered` of them) into the copies: linear cells collapsed
  // when `collapse`, quadratic cells cut into pieces, each collapsed where its nodes repeat
  // (counted in `collapsedPieces` and `flatPieces`). False, with the error, at a piece that
  // collapses to no linear cell.
  // The sign of rendered cell c's volume at `points` (exact; 0: flat).
  int VolumeSign(const meray::UnstructuredMesh& mesh, std::int64_t c, vtkDataArray* points) const;
  // The tetrahedra polyhedron `c` is rendered as (Polyhedra.h), or false with Error set.
  bool AddPolyhedron(vtkUnstructuredGrid* input, vtkIdType c, std::vector<std::int64_t>& tets);
  bool CopyCells(vtkUnstructuredGrid* input, vtkIdType rendered, bool collapse, bool copyShapes,
    vtkIdType& collapsedPieces, vtkIdType& flatPieces);
  // The cells `mesh` was given, put in a space-filling order when `cellOrder` asks for it
  // (vtkMERayVolumeMapper's CellOrder: always, or where their order is scattered), into the
  // copies: CellIds maps them back.
  void OrderCells(vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh, int cellOrder,
    int threads);
  // The cells `mesh` was given into the copies, rendered cell r being cell order[r].
  void CopyInOrder(
    meray::UnstructuredMesh& mesh, const std::vector<std::int64_t>& order, int threads);
  // Points `mesh` at the copies (no offsets: reordered tetrahedra).
  void SetCopies(meray::UnstructuredMesh& mesh) const;

  std::string Error;
  std::vector<std::int64_t> Connectivity;
  std::vector<std::int64_t> Offsets;
  std::vector<std::uint8_t> Shapes;
  std::vector<vtkIdType> CellIds;
  vtkMERayLagrangeCells Lagrange;
  std::vector<std::int64_t> CentreOffsets{ 0 }, CentreIds; // CSR: each centre's vertices
  vtkIdType InputPoints = 0;
  std::vector<std::uint8_t> TypeCodes; // the cell types when the grid holds no byte array of them
  const std::uint8_t* Types = nullptr; // the cell types of the last Convert()
  bool CopiedShapes = false;           // the mesh reads Shapes, not the grid's types
  bool CopiedCells = false;            // the mesh reads Connectivity and Offsets
  bool Reordered = false;
  bool Permuted = false;
  double CellSpread = 0.0;
  vtkIdType Subdivided[256] = {};
};

#endif
