#include "vtkMERayUnstructuredGridVolumeRepresentation.h"

#include "vtkAbstractArray.h"
#include "vtkAlgorithm.h"
#include "vtkAlgorithmOutput.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSet.h"
#include "vtkDataSetAttributes.h"
#include "vtkInformation.h"
#include "vtkMERayRankRegion.h"
#include "vtkMERayVolumeMapper.h"
#include "vtkObjectFactory.h"
#include "vtkPVRenderView.h"
#include "vtkPVView.h"
#include "vtkPointData.h"

#include <sstream>

vtkStandardNewMacro(vtkMERayUnstructuredGridVolumeRepresentation);

//------------------------------------------------------------------------------
vtkMERayUnstructuredGridVolumeRepresentation::vtkMERayUnstructuredGridVolumeRepresentation() =
  default;

//------------------------------------------------------------------------------
vtkMERayUnstructuredGridVolumeRepresentation::~vtkMERayUnstructuredGridVolumeRepresentation() =
  default;

//------------------------------------------------------------------------------
int vtkMERayUnstructuredGridVolumeRepresentation::ProcessViewRequest(
  vtkInformationRequestKey* request_type, vtkInformation* inInfo, vtkInformation* outInfo)
{
  const int result = this->Superclass::ProcessViewRequest(request_type, inInfo, outInfo);
  auto* mapper = vtkMERayVolumeMapper::SafeDownCast(this->GetActiveVolumeMapper());
  if (result && mapper && request_type == vtkPVView::REQUEST_UPDATE())
  {
    // Every cell that reaches into a rank's region goes to that rank (the superclass assigns
    // each to one region): the rank's rays then cross whole cells up to its region's faces.
    vtkPVRenderView::SetRedistributionModeToDuplicateBoundaryCells(inInfo, this);
  }
  if (result && mapper && request_type == vtkPVView::REQUEST_RENDER())
  {
    double region[6];
    const bool clip =
      vtkMERayRankRegion::Get(vtkPVRenderView::SafeDownCast(inInfo->Get(vtkPVView::VIEW())), region);
    mapper->SetRayClipping(clip ? 1 : 0);
    if (clip)
    {
      mapper->SetRayClipBox(region);
    }
  }
  if (result && request_type == vtkPVView::REQUEST_RENDER() && mapper)
  {
    vtkMTimeType dataTime = 0;
    const std::string report = this->CheckScalars(inInfo, dataTime);
    // Once per dataset version and problem, not at every render.
    const std::string key = report + "@" + std::to_string(dataTime);
    if (!report.empty() && key != this->LastReport)
    {
      vtkErrorMacro(<< report);
    }
    this->LastReport = key;
  }
  return result;
}

//------------------------------------------------------------------------------
std::string vtkMERayUnstructuredGridVolumeRepresentation::CheckScalars(
  vtkInformation* inInfo, vtkMTimeType& dataTime)
{
  vtkAlgorithmOutput* port = vtkPVRenderView::GetPieceProducer(inInfo, this);
  vtkDataSet* data = (port && port->GetProducer())
    ? vtkDataSet::SafeDownCast(port->GetProducer()->GetOutputDataObject(port->GetIndex()))
    : nullptr;
  if (!data || data->GetNumberOfCells() == 0)
  {
    return std::string(); // nothing to draw on this process: not an error
  }
  dataTime = data->GetMTime();
  std::ostringstream message;
  vtkInformation* array = this->GetInputArrayInformation(0);
  const char* name = (array && array->Has(vtkDataObject::FIELD_NAME()))
    ? array->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (!name || !*name || !array->Has(vtkDataObject::FIELD_ASSOCIATION()))
  {
    message << "ME-Ray: nothing to render: the grid (" << data->GetNumberOfCells()
            << " cells) is not coloured by an array; volume rendering needs a numeric point or "
               "cell array (Coloring)";
    return message.str();
  }
  const int association = array->Get(vtkDataObject::FIELD_ASSOCIATION());
  vtkDataSetAttributes* attributes = association == vtkDataObject::FIELD_ASSOCIATION_CELLS
    ? static_cast<vtkDataSetAttributes*>(data->GetCellData())
    : static_cast<vtkDataSetAttributes*>(data->GetPointData());
  vtkAbstractArray* values = attributes->GetAbstractArray(name);
  if (!values)
  {
    message << "ME-Ray: nothing to render: the grid has no "
            << (association == vtkDataObject::FIELD_ASSOCIATION_CELLS ? "cell" : "point")
            << " array '" << name << "'";
    return message.str();
  }
  if (!vtkDataArray::SafeDownCast(values))
  {
    message << "ME-Ray: nothing to render: array '" << name << "' is not numeric ("
            << values->GetClassName() << "); volume rendering needs numeric scalars";
    return message.str();
  }
  return std::string();
}

//------------------------------------------------------------------------------
void vtkMERayUnstructuredGridVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
