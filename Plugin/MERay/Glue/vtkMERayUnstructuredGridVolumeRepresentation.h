/**
 * @class vtkMERayUnstructuredGridVolumeRepresentation
 * @brief ParaView's Volume representation of unstructured grids, which says why ME-Ray draws
 * nothing.
 *
 * ParaView does not call the volume mapper when the grid has no array to colour by (or the
 * chosen array is not numeric): the grid silently disappears, with any mapper. With ME-Ray
 * selected, this subclass reports that as an error (once per dataset and array), so the user
 * sees it in ParaView's output window. With ME-Ray on several ranks it also asks for the cells
 * that straddle the ranks' regions on both sides (duplicated boundary cells) and clips each
 * rank's rays to its region (vtkMERayRankRegion), so that the composited picture is the serial
 * one at the seams too. Everything else is vtkUnstructuredGridVolumeRepresentation.
 *
 * @sa vtkSIMERayVolumeRepresentationProxy vtkPVMERayVolumeMapper
 */
#ifndef vtkMERayUnstructuredGridVolumeRepresentation_h
#define vtkMERayUnstructuredGridVolumeRepresentation_h

#include "merayParaViewModule.h" // for the export macro
#include "vtkUnstructuredGridVolumeRepresentation.h"

#include <string> // for std::string

class MERAYPARAVIEW_EXPORT vtkMERayUnstructuredGridVolumeRepresentation
  : public vtkUnstructuredGridVolumeRepresentation
{
public:
  static vtkMERayUnstructuredGridVolumeRepresentation* New();
  vtkTypeMacro(
    vtkMERayUnstructuredGridVolumeRepresentation, vtkUnstructuredGridVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  int ProcessViewRequest(vtkInformationRequestKey* request_type, vtkInformation* inInfo,
    vtkInformation* outInfo) override;

protected:
  vtkMERayUnstructuredGridVolumeRepresentation();
  ~vtkMERayUnstructuredGridVolumeRepresentation() override;

private:
  vtkMERayUnstructuredGridVolumeRepresentation(
    const vtkMERayUnstructuredGridVolumeRepresentation&) = delete;
  void operator=(const vtkMERayUnstructuredGridVolumeRepresentation&) = delete;

  /// What is wrong with the scalars ME-Ray would render, or "" when nothing is.
  std::string CheckScalars(vtkInformation* inInfo, vtkMTimeType& dataTime);

  std::string LastReport; // reported once, until the data or the choice of array change
};

#endif
