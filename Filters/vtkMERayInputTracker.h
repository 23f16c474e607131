/**
 * @class   vtkMERayInputTracker
 * @brief   Brings the core's mesh, points, scalars and transfer function up to date with a
 *          vtkMERayVolumeMapper's input, redoing each only when its input changed.
 *
 * Four trackers, each judged by modification times and array identities, run in this order
 * by the mapper:
 * - UpdateTopology(): the cells (the cell array, its connectivity and offsets arrays, the cell
 *   types), the number of points or the neighbour packing changed -> the cells are converted
 *   (vtkMERayGridCells) and the topology rebuilt. vtkCellArray's own time does not include its
 *   arrays' in VTK 9.1, so both arrays and the array objects themselves are tracked.
 * - UpdatePoints(): the points array or its time changed -> checked for NaN, referenced in place
 *   when float or double (else copied), tangled hexahedra counted.
 * - UpdateScalars(): the selected array, its time or its association changed -> checked and
 *   referenced in place when float or double with one component, else component 0 copied (cell
 *   scalars of the rendered cells only, when vtkMERayGridCells left cells out).
 * - UpdateTransferFunction(): the property or one of its functions changed -> the tables are
 *   rebuilt (vtkMERayTransferFunction).
 *
 * Modification times are not all: an edit in place that calls no Modified() (VTK 9.1's
 * vtkCellArray::ReplaceCellAtId, SetValue, a write through a NumPy view) is found by the
 * arrays' fingerprints (meray::Fingerprint), taken when they are used and compared every
 * frame, and redone like any change, with a warning: the renderer reads these arrays in
 * place, and a topology built from other point ids than it reads would read out of bounds.
 *
 * A rebuilt topology makes the points and scalars be redone too. Each tracker returns false,
 * with GetError() set, on input meray cannot render; warnings are events of the reporter.
 *
 * A plain C++ class, not wrapped: vtkMERayVolumeMapper's private helper.
 *
 * @sa vtkMERayVolumeMapper vtkMERayGridCells vtkMERayTransferFunction
 */
#ifndef vtkMERayInputTracker_h
#define vtkMERayInputTracker_h

#include "vtkMERayGridCells.h"

#include "Fingerprint.h"
#include "TransferFunction.h"
#include "UnstructuredMesh.h"

#include "vtkType.h"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

class vtkDataArray;
class vtkObject;
class vtkUnstructuredGrid;
class vtkVolumeProperty;
namespace meray
{
class Renderer;
}

class vtkMERayInputTracker
{
public:
  /// Sets the arrays of `renderer` (which must outlive this); warnings go to `reporter`.
  vtkMERayInputTracker(meray::Renderer& renderer, vtkObject* reporter);

  /// Clears the error and what the last frame rebuilt; the frame's checks use `numberOfThreads`.
  void BeginFrame(int numberOfThreads);

  bool UpdateTopology(vtkUnstructuredGrid* input, bool packNeighbors, int cellOrder);
  bool UpdatePoints(vtkUnstructuredGrid* input);
  /// The scalars as vtkAbstractMapper::GetScalars() selects them.
  bool UpdateScalars(vtkUnstructuredGrid* input, int scalarMode, int arrayAccessMode, int arrayId,
    const char* arrayName);
  bool UpdateTransferFunction(vtkVolumeProperty* property);
  /// After UpdateScalars and UpdateTransferFunction: warns when the opacity is zero over the
  /// whole range of the scalars (a constant field's value, say: the image would be blank),
  /// once per change of either.
  void WarnIfFieldIsInvisible();

  const std::string& GetError() const { return this->Error; }
  const meray::UnstructuredMesh& GetMesh() const { return this->Mesh; }
  /// Progress callback of the next topology builds (see meray::UnstructuredMesh::SetProgress).
  void SetTopologyProgress(std::function<bool(double)> progress)
  {
    this->Mesh.SetProgress(std::move(progress));
  }
  bool HasTopology() const { return this->TopologyValid; }
  vtkIdType GetNumberOfSubdividedCells(int type) const
  {
    return this->Cells.GetNumberOfSubdividedCells(type);
  }
  bool GetRebuiltTopology() const { return this->RebuiltTopology; }
  bool GetCellsReordered() const { return this->TopologyValid && this->Cells.GetReordered(); }
  double GetCellSpread() const { return this->TopologyValid ? this->Cells.GetCellSpread() : 0.0; }
  bool GetRebuiltTransferFunction() const { return this->RebuiltFunction; }
  vtkIdType GetNumberOfTangledCells() const { return this->TangledCells; }
  /// Whether every cell has zero volume at the current points (the image is blank).
  bool IsFlat() const { return this->Flat; }
  /// Seconds of the last frame's cell conversion and topology build (0 when the topology was
  /// kept), and of its point and scalar checks and copies (0 when both were kept).
  double GetCellSeconds() const { return this->CellSeconds; }
  double GetTopologySeconds() const { return this->TopologySeconds; }
  double GetArraySeconds() const { return this->ArraySeconds; }
  /// The point the renderer's points are relative to (data coordinates; null: none, the
  /// input's own coordinates): the grid's centre where the grid lies farther from the origin
  /// than 2^20 times its extent, so that its view points keep their relative precision.
  const double* GetPointsOrigin() const { return this->Relative ? this->Origin : nullptr; }
  /// Bytes of the copies of cells, points and scalars the input's own arrays could not replace.
  std::size_t GetCopiedBytes() const;

private:
  bool Fail(const std::string& message);
  // A topology message with its cell number also given as the input's cell.
  std::string NameInputCell(const std::string& message) const;
  void ReferencePoints(vtkDataArray* points);
  void ReferenceScalars(vtkDataArray* scalars, bool perCell);
  // The grid and arrays the topology was read from (identity and modification times), so
  // that the next frame can tell whether they changed.
  void RememberTopologySource(vtkUnstructuredGrid* input, vtkMTimeType cellTime,
    const void* const cellArrays[3], vtkDataArray* points);
  // Whether `array` holds what another array held at `taken` (no warning: a new array may).
  bool SameContent(const meray::ArrayFingerprint& taken, vtkDataArray* array);
  // Whether `array` holds what it held at `taken`; warns, naming `what`, when it does not.
  bool Unchanged(const meray::ArrayFingerprint& taken, vtkDataArray* array, const char* what);
  meray::ArrayFingerprint Take(vtkDataArray* array) const;

  meray::Renderer& Renderer;
  vtkObject* Reporter;
  meray::UnstructuredMesh Mesh;
  meray::TransferFunction Function;
  vtkMERayGridCells Cells;
  std::vector<double> PointsCopy;
  std::vector<float> ScalarsCopy;
  std::vector<double> ScalarsCopyD; // point scalars followed by polyhedron centres
  std::string Error;
  bool RebuiltTopology = false;
  bool RebuiltFunction = false;
  double CellSeconds = 0.0, TopologySeconds = 0.0, ArraySeconds = 0.0;

  int Threads = 1;
  vtkUnstructuredGrid* TopologyInput = nullptr;
  const void* TopologyArrays[3] = { nullptr, nullptr, nullptr };
  vtkMTimeType TopologyTime = 0;
  meray::ArrayFingerprint TopologyContent[3]; // cell types, connectivity, offsets
  vtkIdType TopologyPoints = -1;
  // With polyhedra, whose split depends on them: the points the topology was built on.
  vtkDataArray* TopologyPointsArray = nullptr;
  vtkMTimeType TopologyPointsTime = 0;
  meray::ArrayFingerprint TopologyPointsContent;
  bool TopologyValid = false;
  bool TopologyPacked = true;
  int TopologyCellOrder = 0;
  vtkIdType TangledCells = 0;
  bool Flat = false;
  vtkDataArray* PointsArray = nullptr;
  vtkMTimeType PointsTime = 0;
  meray::ArrayFingerprint PointsContent;
  vtkDataArray* ScalarArray = nullptr;
  vtkMTimeType ScalarTime = 0;
  meray::ArrayFingerprint ScalarContent;
  bool CellScalars = false;
  double ScalarRange[2] = { 0.0, 0.0 };
  double Origin[3] = { 0.0, 0.0, 0.0 };
  bool Relative = false;
  bool CheckVisibility = false;
  vtkVolumeProperty* FunctionProperty = nullptr;
  vtkMTimeType FunctionTime = 0;
  bool FunctionValid = false;
};

#endif
