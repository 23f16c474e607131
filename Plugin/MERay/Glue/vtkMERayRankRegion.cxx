#include "vtkMERayRankRegion.h"

#include "vtkBoundingBox.h"
#include "vtkMultiProcessController.h"
#include "vtkPVRenderView.h"
#include "vtkPVRenderViewDataDeliveryManager.h"

#include <limits>
#include <vector>

namespace
{
// Whether two boxes share interior points (touching faces do not count).
bool Overlap(const vtkBoundingBox& a, const vtkBoundingBox& b)
{
  for (int k = 0; k < 3; ++k)
  {
    if (a.GetMaxPoint()[k] <= b.GetMinPoint()[k] || b.GetMaxPoint()[k] <= a.GetMinPoint()[k])
    {
      return false;
    }
  }
  return true;
}
}

//------------------------------------------------------------------------------
bool vtkMERayRankRegion::Get(vtkPVRenderView* view, double bounds[6])
{
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  auto* delivery = view ? vtkPVRenderViewDataDeliveryManager::SafeDownCast(view->GetDeliveryManager())
                        : nullptr;
  if (!controller || controller->GetNumberOfProcesses() < 2 || !delivery)
  {
    return false;
  }
  const std::vector<vtkBoundingBox>& cuts = delivery->GetCuts();
  const int rank = controller->GetLocalProcessId();
  if (static_cast<int>(cuts.size()) != controller->GetNumberOfProcesses() ||
    !cuts[rank].IsValid())
  {
    return false;
  }
  // Overlapping regions would integrate some segments twice: leave the rays whole then.
  vtkBoundingBox all;
  for (std::size_t a = 0; a < cuts.size(); ++a)
  {
    all.AddBox(cuts[a]);
    for (std::size_t b = a + 1; b < cuts.size(); ++b)
    {
      if (Overlap(cuts[a], cuts[b]))
      {
        return false;
      }
    }
  }
  const double infinity = std::numeric_limits<double>::infinity();
  cuts[rank].GetBounds(bounds);
  for (int k = 0; k < 3; ++k)
  {
    if (bounds[2 * k] <= all.GetMinPoint()[k])
    {
      bounds[2 * k] = -infinity;
    }
    if (bounds[2 * k + 1] >= all.GetMaxPoint()[k])
    {
      bounds[2 * k + 1] = infinity;
    }
  }
  return true;
}
