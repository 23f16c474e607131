#include "vtkMERayOFFWriter.h"

#include "vtkMERayGridAccess.h"

#include "VolumeFile.h"

#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkCellTypes.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkErrorCode.h"
#include "vtkIdList.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"

#include <vector>

vtkStandardNewMacro(vtkMERayOFFWriter);

vtkMERayOFFWriter::vtkMERayOFFWriter() = default;

vtkMERayOFFWriter::~vtkMERayOFFWriter()
{
  this->SetFileName(nullptr);
}

void vtkMERayOFFWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "WriteArrayNames: " << (this->WriteArrayNames ? "On" : "Off") << "\n";
  os << indent << "LastErrorMessage: " << this->LastErrorMessage << "\n";
}

vtkDataSet* vtkMERayOFFWriter::GetInput()
{
  return vtkDataSet::SafeDownCast(this->Superclass::GetInput());
}

int vtkMERayOFFWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  return 1;
}

void vtkMERayOFFWriter::Fail(unsigned long code, const std::string& message)
{
  this->LastErrorMessage = message;
  this->SetErrorCode(code);
  vtkErrorMacro(<< message);
}

bool vtkMERayOFFWriter::WriteFile()
{
  this->LastErrorMessage.clear();
  this->SetErrorCode(vtkErrorCode::NoError);
  const std::string fileName = this->FileName ? this->FileName : "";
  if (fileName.empty())
  {
    this->Fail(vtkErrorCode::NoFileNameError, "no file name set");
    return false;
  }
  vtkDataSet* input = this->GetInput();
  if (!input)
  {
    this->Fail(vtkErrorCode::UnknownError, fileName + ": no input");
    return false;
  }

  meray::VolumeFile file;
  const vtkIdType numberOfCells = input->GetNumberOfCells();
  file.CellSizes.reserve(numberOfCells);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < numberOfCells; ++c)
  {
    const int type = input->GetCellType(c);
    if (type != VTK_TETRA && type != VTK_HEXAHEDRON && type != VTK_VOXEL)
    {
      this->Fail(vtkErrorCode::UnknownError,
        fileName + ": cell " + std::to_string(c) + " is a " +
          vtkMERayGridAccess::CellClassName(type) +
          "; the format holds only tetrahedra and hexahedra (voxels are written as "
          "hexahedra): tetrahedralise the grid first (vtkDataSetTriangleFilter)");
      return false;
    }
    input->GetCellPoints(c, ids);
    if (type == VTK_VOXEL)
    {
      // A voxel numbers its corners x fastest, a hexahedron around each face.
      static const int order[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };
      for (const int k : order)
      {
        file.Connectivity.push_back(ids->GetId(k));
      }
    }
    else
    {
      for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
      {
        file.Connectivity.push_back(ids->GetId(k));
      }
    }
    file.CellSizes.push_back(static_cast<std::uint8_t>(ids->GetNumberOfIds()));
  }

  // The active scalars first, then every other one-component array in its order.
  vtkPointData* pointData = input->GetPointData();
  std::vector<vtkDataArray*> columns;
  if (vtkDataArray* active = pointData->GetScalars())
  {
    if (active->GetNumberOfComponents() == 1)
    {
      columns.push_back(active);
    }
  }
  for (int a = 0; a < pointData->GetNumberOfArrays(); ++a)
  {
    vtkDataArray* array = pointData->GetArray(a);
    if (!array || (!columns.empty() && array == columns[0]))
    {
      continue;
    }
    if (array->GetNumberOfComponents() == 1)
    {
      columns.push_back(array);
    }
    else
    {
      vtkWarningMacro(<< fileName << ": point array '" << (array->GetName() ? array->GetName() : "")
                      << "' has " << array->GetNumberOfComponents()
                      << " components: not written (the format holds scalars only)");
    }
  }
  const vtkIdType numberOfPoints = input->GetNumberOfPoints();
  if (columns.empty() && numberOfPoints > 0)
  {
    this->Fail(vtkErrorCode::UnknownError,
      fileName +
        ": the grid has no one-component point array; the format needs at least one "
        "scalar per vertex (vtkCellDataToPointData converts cell scalars)");
    return false;
  }
  if (input->GetCellData()->GetNumberOfArrays() > 0)
  {
    vtkWarningMacro(<< fileName << ": cell data not written (the format holds point scalars)");
  }

  file.Points.resize(3 * static_cast<std::size_t>(numberOfPoints));
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    input->GetPoint(i, &file.Points[3 * i]);
  }
  file.NumberOfScalars = static_cast<int>(columns.size());
  file.Scalars.resize(static_cast<std::size_t>(numberOfPoints) * columns.size());
  for (std::size_t k = 0; k < columns.size(); ++k)
  {
    const char* name = columns[k]->GetName();
    file.ScalarNames.push_back(name ? name : "");
    for (vtkIdType i = 0; i < numberOfPoints; ++i)
    {
      file.Scalars[i * columns.size() + k] = columns[k]->GetComponent(i, 0);
    }
  }

  if (!file.WriteFile(fileName, this->WriteArrayNames))
  {
    this->Fail(vtkErrorCode::CannotOpenFileError, fileName + ": " + file.GetErrorMessage());
    return false;
  }
  return true;
}

#if VTK_VERSION_NUMBER >= VTK_VERSION_CHECK(9, 7, 0)
bool vtkMERayOFFWriter::WriteDataAndReturn()
{
  return this->WriteFile();
}
#else
void vtkMERayOFFWriter::WriteData()
{
  this->WriteFile();
}
#endif
