/**
 * @class   vtkMERayMergeBlocks
 * @brief   A composite data set (multi-block, partitioned, or a collection of them) as one
 *          vtkUnstructuredGrid for vtkMERayVolumeMapper, the points its blocks share joined.
 *
 * vtkMERayVolumeMapper renders one unstructured grid; meshes come split into blocks (Exodus
 * element blocks, CGNS zones, the pieces of a `.pvtu`, a vtkPartitionedDataSet of a parallel
 * code). This filter appends every leaf (any vtkDataSet) and joins the points that are one point
 * stored in several blocks (meray::JoinPointsByPlace: equal coordinates; or, when every leaf has
 * the point array NodeNumberArray, equal node numbers, in their order), so that the grid is
 * conforming where blocks meet. Point and cell arrays that every leaf has are kept (the first
 * occurrence's point data at a joined point). A plain vtkDataSet input is converted (and its
 * repeated points joined).
 *
 * @code
 * merge = meray.vtkMERayMergeBlocks()
 * merge.SetInputData(multiblock)
 * mapper.SetInputConnection(merge.GetOutputPort())
 * @endcode
 *
 * @sa vtkMERayVolumeMapper
 */
#ifndef vtkMERayMergeBlocks_h
#define vtkMERayMergeBlocks_h

#include "merayFiltersModule.h" // for export macro
#include "vtkUnstructuredGridAlgorithm.h"

class MERAYFILTERS_EXPORT vtkMERayMergeBlocks : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkMERayMergeBlocks* New();
  vtkTypeMacro(vtkMERayMergeBlocks, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Join the points the blocks share (default on; off: the leaves only appended).
  vtkSetMacro(JoinPoints, vtkTypeBool);
  vtkGetMacro(JoinPoints, vtkTypeBool);
  vtkBooleanMacro(JoinPoints, vtkTypeBool);
  ///@}

  ///@{
  /// A point array of node numbers (default "GlobalNodeId", which vtkExodusIIReader makes):
  /// when every leaf has it, points are joined by it, in its order, and it is not passed on.
  vtkSetStringMacro(NodeNumberArray);
  vtkGetStringMacro(NodeNumberArray);
  ///@}

  /// Leaves appended and points joined by the last update.
  vtkGetMacro(NumberOfMergedBlocks, vtkIdType);
  vtkGetMacro(NumberOfJoinedPoints, vtkIdType);

protected:
  vtkMERayMergeBlocks();
  ~vtkMERayMergeBlocks() override;
  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkMERayMergeBlocks(const vtkMERayMergeBlocks&) = delete;
  void operator=(const vtkMERayMergeBlocks&) = delete;

  vtkTypeBool JoinPoints = 1;
  char* NodeNumberArray = nullptr;
  vtkIdType NumberOfMergedBlocks = 0;
  vtkIdType NumberOfJoinedPoints = 0;
};

#endif
