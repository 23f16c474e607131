/**
 * @class vtkMERayRankRegion
 * @brief The box of space this rank integrates in a distributed ParaView render.
 *
 * ParaView's render view sorts the ranks' images by a k-d tree of space (the delivery
 * manager's cuts, one box per rank) and composites them in that order. Each rank's data,
 * redistributed with duplicated boundary cells, covers its box; ME-Ray then integrates only the
 * part of each ray inside the box (vtkMERayVolumeMapper::RayClipping), so every segment of a
 * ray is integrated by exactly one rank and the seams are exact. The box's faces on the outside
 * of all the cuts are pushed to infinity: there the mesh's own boundary ends the rays.
 *
 * A plain C++ class, not wrapped: vtkMERayUnstructuredGridVolumeRepresentation's helper.
 */
#ifndef vtkMERayRankRegion_h
#define vtkMERayRankRegion_h

class vtkPVRenderView;

class vtkMERayRankRegion
{
public:
  /// This rank's box in `view` (data coordinates, infinite outer faces); false when there is
  /// nothing to clip to: one rank, no cuts (no ordered compositing), or cuts that do not
  /// partition space into one box per rank.
  static bool Get(vtkPVRenderView* view, double bounds[6]);
};

#endif
