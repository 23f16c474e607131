#include "vtkPVMERayVolumeMapper.h"

#include "vtkObjectFactory.h"
#include "vtkTimerLog.h"
#include "vtkUnstructuredGridBase.h"

#ifdef __linux__
#include <sys/resource.h>
#endif

namespace
{
/// The process's peak resident set size in KiB, or -1 where unknown.
long long PeakResidentKiB()
{
#ifdef __linux__
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0)
  {
    return static_cast<long long>(usage.ru_maxrss); // KiB on Linux
  }
#endif
  return -1;
}
}

vtkStandardNewMacro(vtkPVMERayVolumeMapper);

//------------------------------------------------------------------------------
vtkPVMERayVolumeMapper::vtkPVMERayVolumeMapper()
{
  this->AutoAdjustSampleDistancesOn();
  this->SetMaximumImageSampleDistance(4.0f);
}

//------------------------------------------------------------------------------
vtkPVMERayVolumeMapper::~vtkPVMERayVolumeMapper() = default;

//------------------------------------------------------------------------------
void vtkPVMERayVolumeMapper::SetStillImageSampleDistance(double distance)
{
  this->SetImageSampleDistance(static_cast<float>(distance));
  this->SetMinimumImageSampleDistance(static_cast<float>(distance));
}

//------------------------------------------------------------------------------
void vtkPVMERayVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  this->Superclass::Render(ren, vol);
  const char* error = this->GetLastErrorMessage();
  if (!vtkTimerLog::GetLogging() || (error && *error))
  {
    return; // a failed render's statistics are those of an earlier frame
  }
  vtkTimerLog::InsertTimedEvent("ME-Ray preprocess", this->GetLastPreprocessSeconds(), 0);
  vtkTimerLog::InsertTimedEvent("ME-Ray setup", this->GetLastSetupSeconds(), 0);
  vtkTimerLog::InsertTimedEvent("ME-Ray rays", this->GetLastRaySeconds(), 0);
  vtkTimerLog::InsertTimedEvent("ME-Ray render", this->GetLastRenderSeconds(), 0);
  vtkUnstructuredGridBase* input = this->GetInput();
  vtkTimerLog::FormatAndMarkEvent(
    "ME-Ray rank: %lld cells, %lld rays, %g px apart, peak memory %lld KiB",
    static_cast<long long>(input ? input->GetNumberOfCells() : 0),
    static_cast<long long>(this->GetLastRayCount()),
    static_cast<double>(this->GetLastImageSampleDistance()), PeakResidentKiB());
}

//------------------------------------------------------------------------------
void vtkPVMERayVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
