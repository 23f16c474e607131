/**
 * @class vtkPVMERayVolumeMapper
 * @brief vtkMERayVolumeMapper as ParaView's Volume representation uses it.
 *
 * ParaView asks for about 1/5 s per interactive render and 500 s per still render
 * (vtkPVRenderView's desired update rates), so the mapper's AutoAdjustSampleDistances is on
 * here: interactive renders cast fewer rays, still renders cast one per
 * StillImageSampleDistance pixels.
 *
 * Every render adds the mapper's own times to ParaView's timer log, which ParaView gathers
 * from every rank (Tools > Timer Log, paraview.benchmark): "ME-Ray preprocess", "ME-Ray
 * setup", "ME-Ray rays" and "ME-Ray render" (the whole mapper render, texture included) as
 * timed events, and an event "ME-Ray rank: N cells, N rays, peak memory N KiB" (the
 * process's peak resident size so far). Inside a parallel render they sit beside IceT's
 * render and compositing times, which is what says where a rank's frame time goes.
 *
 * @sa vtkMERayVolumeMapper vtkSIMERayVolumeRepresentationProxy
 */
#ifndef vtkPVMERayVolumeMapper_h
#define vtkPVMERayVolumeMapper_h

#include "merayParaViewModule.h" // for the export macro
#include "vtkMERayVolumeMapper.h"

class MERAYPARAVIEW_EXPORT vtkPVMERayVolumeMapper : public vtkMERayVolumeMapper
{
public:
  static vtkPVMERayVolumeMapper* New();
  vtkTypeMacro(vtkPVMERayVolumeMapper, vtkMERayVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Distance between rays in pixels for still renders (default 1): sets both the mapper's
   * ImageSampleDistance and MinimumImageSampleDistance, which a still render returns to.
   */
  void SetStillImageSampleDistance(double distance);

  /// Renders, then logs the frame's statistics to vtkTimerLog (see the class description).
  void Render(vtkRenderer* ren, vtkVolume* vol) override;

protected:
  vtkPVMERayVolumeMapper();
  ~vtkPVMERayVolumeMapper() override;

private:
  vtkPVMERayVolumeMapper(const vtkPVMERayVolumeMapper&) = delete;
  void operator=(const vtkPVMERayVolumeMapper&) = delete;
};

#endif
