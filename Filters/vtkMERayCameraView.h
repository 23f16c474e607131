/**
 * @class   vtkMERayCameraView
 * @brief   A vtkCamera looking at a vtkVolume, as the core's meray::View, and the conversions
 *          between window depths and depths along its rays.
 *
 * The view maps data coordinates (through the volume's matrix and the camera's view
 * transform) into the core's view frame, whose z looks forward (VTK's camera looks down -z),
 * and places one ray per image pixel of the camera's projection, at RayOffset pixels from the
 * pixel's lower-left corner.
 *
 * A plain C++ class, not wrapped: vtkMERayVolumeMapper's private helper.
 *
 * @sa vtkMERayVolumeMapper
 */
#ifndef vtkMERayCameraView_h
#define vtkMERayCameraView_h

#include "Renderer.h"

#include <string>
#include <vector>

class vtkCamera;
class vtkVolume;

class vtkMERayCameraView
{
public:
  /**
   * The view of `vol` by `camera` for an image of width x height rays. `aspect` is the
   * viewport's width / height: with a sample distance the image's own differs by the
   * truncation of both sizes. `origin` (data coordinates, null: none) is subtracted from the
   * points the renderer is given (vtkMERayInputTracker: meshes far from the origin against
   * their extent): the view then maps x - origin, its translation computed from the camera's
   * position without cancellation.
   */
  vtkMERayCameraView(vtkCamera* camera, vtkVolume* vol, int width, int height, double aspect,
    double rayOffset, const double* origin = nullptr);

  const meray::View& GetView() const { return this->Frame; }

  /// Depth t along the view's rays of a window depth in [0, 1]; infinite at 1 (nothing drawn).
  double WindowDepthToT(double depth) const;

  /**
   * `limits` receives, for each ray of the view, WindowDepthToT() of the window depth under it:
   * `zbuffer` holds windowWidth x windowHeight depths, rays are `sampleDistance` window pixels
   * apart.
   */
  void ComputeDepthLimits(const float* zbuffer, int windowWidth, int windowHeight,
    float sampleDistance, std::vector<double>& limits) const;

  /**
   * What is wrong with `camera` looking at `vol` before any view is built: false, with `error`,
   * for a view that does not exist (NaN or infinite matrices, the focal point at the camera's
   * position, a parallel scale of 0); true otherwise, with `blank` naming why the image is
   * blank by construction (a view-up along the direction of view, a volume matrix that flattens
   * the mesh) or empty.
   */
  static bool Diagnose(vtkCamera* camera, vtkVolume* vol, std::string& error, std::string& blank);

  /// Window depth in [0, 1] of the corner of `vol`'s bounds nearest to `camera`.
  static float NearestWindowDepth(vtkCamera* camera, vtkVolume* vol, double aspect);

private:
  meray::View Frame;
  double Projection[16]; // the camera's, row-major, NDC z in [-1, 1]
};

#endif
