#include "vtkMERayMergeBlocks.h"

#include "vtkMERayGridAccess.h"

#include "JoinPoints.h"

#include "vtkAppendFilter.h"
#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkIdList.h"
#include "vtkCellData.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkMERayMergeBlocks);

//------------------------------------------------------------------------------
vtkMERayMergeBlocks::vtkMERayMergeBlocks()
{
  this->SetNodeNumberArray("GlobalNodeId");
}

//------------------------------------------------------------------------------
vtkMERayMergeBlocks::~vtkMERayMergeBlocks()
{
  this->SetNodeNumberArray(nullptr);
}

//------------------------------------------------------------------------------
int vtkMERayMergeBlocks::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataObject");
  return 1;
}

namespace
{
// Renumbers `count` point ids by `map` into `out`; false at an id outside it (a damaged block).
template <typename T>
bool Renumber(const T* ids, vtkIdType count, const std::vector<std::int64_t>& map, vtkIdType* out)
{
  const auto size = static_cast<std::int64_t>(map.size());
  for (vtkIdType i = 0; i < count; ++i)
  {
    const std::int64_t id = ids[i];
    if (id < 0 || id >= size)
    {
      return false;
    }
    out[i] = map[static_cast<std::size_t>(id)];
  }
  return true;
}

// The grid's points joined as `joined` says: new points, cells renumbered, point data of the
// points kept; `skip` (a point array) not passed on. False when a cell refers to a point the
// grid does not have.
bool Rebuild(vtkUnstructuredGrid* in, const meray::JoinedPoints& joined, const char* skip,
  vtkUnstructuredGrid* out)
{
  const vtkIdType kept = static_cast<vtkIdType>(joined.Kept.size());
  vtkNew<vtkPoints> points;
  points->SetDataType(in->GetPoints()->GetDataType());
  points->SetNumberOfPoints(kept);
  vtkPointData* pdIn = in->GetPointData();
  vtkPointData* pdOut = out->GetPointData();
  if (skip)
  {
    // Before CopyAllocate, which decides by the output's flags: CopyData copies arrays by position.
    pdOut->CopyFieldOff(skip);
  }
  pdOut->CopyAllocate(pdIn, kept);
  for (vtkIdType k = 0; k < kept; ++k)
  {
    points->SetPoint(k, in->GetPoint(joined.Kept[k]));
    pdOut->CopyData(pdIn, joined.Kept[k], k);
  }
  out->SetPoints(points);
  vtkCellArray* cells = in->GetCells();
  vtkNew<vtkIdTypeArray> connectivity;
  vtkDataArray* ids = cells->GetConnectivityArray();
  const vtkIdType count = ids->GetNumberOfValues();
  connectivity->SetNumberOfValues(count);
  vtkIdType* renumberedIds = connectivity->GetPointer(0);
  const vtkTypeInt64* ids64 = vtkMERayGridAccess::Connectivity64(cells);
  const vtkTypeInt32* ids32 = vtkMERayGridAccess::Connectivity32(cells);
  std::vector<vtkTypeInt64> copied;
  if (!ids64 && !ids32)
  {
    copied.resize(static_cast<std::size_t>(count));
    for (vtkIdType i = 0; i < count; ++i)
    {
      copied[i] = static_cast<vtkTypeInt64>(ids->GetComponent(i, 0));
    }
    ids64 = copied.data();
  }
  const bool inRange = ids64 ? Renumber(ids64, count, joined.Map, renumberedIds)
                             : Renumber(ids32, count, joined.Map, renumberedIds);
  if (!inRange)
  {
    return false;
  }
  vtkNew<vtkIdTypeArray> offsets;
  offsets->DeepCopy(cells->GetOffsetsArray());
  vtkNew<vtkCellArray> renumbered;
  renumbered->SetData(offsets, connectivity);
  vtkNew<vtkUnsignedCharArray> types;
  std::vector<std::uint8_t> scratch;
  const std::uint8_t* codes = vtkMERayGridAccess::CellTypeCodes(in, scratch);
  types->SetNumberOfValues(in->GetNumberOfCells());
  std::copy(codes, codes + in->GetNumberOfCells(), types->GetPointer(0));
  if (std::find(codes, codes + in->GetNumberOfCells(), VTK_POLYHEDRON) ==
    codes + in->GetNumberOfCells())
  {
    out->SetCells(types, renumbered);
  }
  else
  {
    // Polyhedra carry their faces' point ids outside the cell array: renumbered too, cell by
    // cell (VTK 9.1's and 9.4's face storage differ; InsertNextCell takes a face stream in both).
    out->Allocate(in->GetNumberOfCells());
    vtkNew<vtkIdList> cell;
    for (vtkIdType c = 0; c < in->GetNumberOfCells(); ++c)
    {
      if (codes[c] != VTK_POLYHEDRON)
      {
        vtkIdType npts;
        const vtkIdType* pts;
        renumbered->GetCellAtId(c, npts, pts);
        out->InsertNextCell(codes[c], npts, pts);
        continue;
      }
      in->GetFaceStream(c, cell);
      for (vtkIdType k = 1, f = 0; cell->GetNumberOfIds() > 0 && f < cell->GetId(0); ++f)
      {
        const vtkIdType n = cell->GetId(k);
        for (vtkIdType i = k + 1; i <= k + n && i < cell->GetNumberOfIds(); ++i)
        {
          const vtkIdType id = cell->GetId(i);
          if (id < 0 || id >= static_cast<vtkIdType>(joined.Map.size()))
          {
            return false;
          }
          cell->SetId(i, joined.Map[id]);
        }
        k += n + 1;
      }
      out->InsertNextCell(VTK_POLYHEDRON, cell);
    }
  }
  out->GetCellData()->ShallowCopy(in->GetCellData());
  out->GetFieldData()->ShallowCopy(in->GetFieldData());
  return true;
}
} // namespace

//------------------------------------------------------------------------------
int vtkMERayMergeBlocks::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0], 0);
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector, 0);
  this->NumberOfMergedBlocks = this->NumberOfJoinedPoints = 0;
  vtkNew<vtkAppendFilter> append;
  if (auto* composite = vtkCompositeDataSet::SafeDownCast(input))
  {
    vtkSmartPointer<vtkCompositeDataIterator> it;
    it.TakeReference(composite->NewIterator());
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
    {
      if (auto* leaf = vtkDataSet::SafeDownCast(it->GetCurrentDataObject()))
      {
        append->AddInputData(leaf);
        ++this->NumberOfMergedBlocks;
      }
    }
  }
  else if (auto* dataset = vtkDataSet::SafeDownCast(input))
  {
    append->AddInputData(dataset);
    this->NumberOfMergedBlocks = 1;
  }
  else
  {
    vtkErrorMacro(<< "the input is neither a composite data set nor a data set");
    return 0;
  }
  if (this->NumberOfMergedBlocks == 0)
  {
    return 1; // an empty composite: an empty grid
  }
  append->Update();
  vtkUnstructuredGrid* appended = append->GetOutput();
  if (!this->JoinPoints || appended->GetNumberOfPoints() == 0)
  {
    output->ShallowCopy(appended);
    return 1;
  }
  const vtkIdType n = appended->GetNumberOfPoints();
  vtkDataArray* numbers =
    this->NodeNumberArray ? appended->GetPointData()->GetArray(this->NodeNumberArray) : nullptr;
  meray::JoinedPoints joined;
  if (numbers && numbers->GetNumberOfComponents() == 1)
  {
    std::vector<std::int64_t> values(static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i)
    {
      values[i] = static_cast<std::int64_t>(numbers->GetComponent(i, 0));
    }
    joined = meray::JoinPointsByNumber(values.data(), n);
  }
  else
  {
    numbers = nullptr;
    std::vector<double> xyz(3 * static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i)
    {
      appended->GetPoint(i, xyz.data() + 3 * i);
    }
    joined = meray::JoinPointsByPlace(xyz.data(), n);
  }
  this->NumberOfJoinedPoints = n - static_cast<vtkIdType>(joined.Kept.size());
  if (!Rebuild(appended, joined, numbers ? this->NodeNumberArray : nullptr, output))
  {
    vtkErrorMacro(<< "a block's cells refer to points it does not have");
    return 0;
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkMERayMergeBlocks::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "JoinPoints: " << this->JoinPoints << "\n";
  os << indent << "NodeNumberArray: " << (this->NodeNumberArray ? this->NodeNumberArray : "(none)")
     << "\n";
  os << indent << "NumberOfMergedBlocks: " << this->NumberOfMergedBlocks << "\n";
  os << indent << "NumberOfJoinedPoints: " << this->NumberOfJoinedPoints << "\n";
}
