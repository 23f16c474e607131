#include "vtkMERayCameraView.h"

#include "ExactPredicates.h"

#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkVolume.h"

#include <algorithm>
#include <cstddef>
#include <limits>

//------------------------------------------------------------------------------
vtkMERayCameraView::vtkMERayCameraView(vtkCamera* camera, vtkVolume* vol, int width, int height,
  double aspect, double rayOffset, const double* origin)
{
  vtkMatrix4x4::DeepCopy(this->Projection, camera->GetProjectionTransformMatrix(aspect, -1.0, 1.0));
  vtkNew<vtkMatrix4x4> dataToCamera;
  vtkMatrix4x4::Multiply4x4(camera->GetViewTransformMatrix(), vol->GetMatrix(), dataToCamera);
  meray::View& view = this->Frame;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      view.DataToView[4 * r + c] = (r == 2 ? -1.0 : 1.0) * dataToCamera->GetElement(r, c);
    }
  }
  if (origin)
  {
    // Camera space of the point `origin`: R (A origin + b - eye), R the view rotation, A and b
    // the volume's matrix and translation. The world point minus the eye is summed exactly and
    // rounded once, so a mesh of extent 1 at 1e15 keeps its place to ~1e-16 (the view matrix's
    // own translation, -R eye, is off by ~ulp(1e15) = 0.125 and would move it by that).
    vtkMatrix4x4* a = vol->GetMatrix();
    vtkMatrix4x4* v = camera->GetViewTransformMatrix();
    const double* eye = camera->GetPosition();
    double relative[3];
    for (int i = 0; i < 3; ++i)
    {
      const double terms[5][3] = { { a->GetElement(i, 0), origin[0], 1.0 },
        { a->GetElement(i, 1), origin[1], 1.0 }, { a->GetElement(i, 2), origin[2], 1.0 },
        { a->GetElement(i, 3), 1.0, 1.0 }, { -eye[i], 1.0, 1.0 } };
      meray::ExactSignOfSumOfProducts(terms, 5, &relative[i]);
    }
    for (int r = 0; r < 3; ++r)
    {
      const double t = v->GetElement(r, 0) * relative[0] + v->GetElement(r, 1) * relative[1] +
        v->GetElement(r, 2) * relative[2];
      view.DataToView[4 * r + 3] = (r == 2 ? -1.0 : 1.0) * t;
    }
  }
  view.Width = width;
  view.Height = height;
  view.PixelOffset = rayOffset;
  const double* p = this->Projection;
  if (camera->GetParallelProjection())
  {
    // ndc = P00 x + P03  =>  x = (ndc - P03) / P00, with ndc = 2 (i + offset) / W - 1.
    view.Type = meray::Projection::Parallel;
    view.X0 = (-1.0 - p[3]) / p[0];
    view.DX = 2.0 / (width * p[0]);
    view.Y0 = (-1.0 - p[7]) / p[5];
    view.DY = 2.0 / (height * p[5]);
  }
  else
  {
    // ndc = P00 u - P02 for a point (u Z, v Z, -Z) of camera space  =>  u = (ndc + P02) / P00.
    view.Type = meray::Projection::Perspective;
    view.X0 = (-1.0 + p[2]) / p[0];
    view.DX = 2.0 / (width * p[0]);
    view.Y0 = (-1.0 + p[6]) / p[5];
    view.DY = 2.0 / (height * p[5]);
  }
}

//------------------------------------------------------------------------------
double vtkMERayCameraView::WindowDepthToT(double depth) const
{
  if (depth >= 1.0)
  {
    return std::numeric_limits<double>::infinity();
  }
  const double* p = this->Projection;
  const double ndc = 2.0 * depth - 1.0;
  if (this->Frame.Type == meray::Projection::Parallel)
  {
    return -(ndc - p[11]) / p[10]; // ndc = P22 z_c + P23, t = -z_c
  }
  return p[11] / (ndc + p[10]); // ndc = -P22 + P23 / Z
}

//------------------------------------------------------------------------------
void vtkMERayCameraView::ComputeDepthLimits(const float* zbuffer, int windowWidth, int windowHeight,
  float sampleDistance, std::vector<double>& limits) const
{
  const int w = this->Frame.Width, h = this->Frame.Height;
  const double offset = this->Frame.PixelOffset;
  limits.resize(static_cast<std::size_t>(w) * h);
  for (int j = 0; j < h; ++j)
  {
    const int y = std::min(windowHeight - 1, static_cast<int>((j + offset) * sampleDistance));
    for (int i = 0; i < w; ++i)
    {
      const int x = std::min(windowWidth - 1, static_cast<int>((i + offset) * sampleDistance));
      limits[static_cast<std::size_t>(j) * w + i] =
        this->WindowDepthToT(zbuffer[static_cast<std::size_t>(y) * windowWidth + x]);
    }
  }
}

//------------------------------------------------------------------------------
float vtkMERayCameraView::NearestWindowDepth(vtkCamera* camera, vtkVolume* vol, double aspect)
{
  double bounds[6];
  vol->GetBounds(bounds);
  vtkNew<vtkMatrix4x4> worldToNdc;
  vtkMatrix4x4::Multiply4x4(camera->GetProjectionTransformMatrix(aspect, 0.0, 1.0),
    camera->GetViewTransformMatrix(), worldToNdc);
  double minimum = 1.0;
  for (int k = 0; k < 8; ++k)
  {
    double corner[4] = { bounds[k & 1], bounds[2 + ((k >> 1) & 1)], bounds[4 + ((k >> 2) & 1)],
      1.0 };
    double out[4];
    worldToNdc->MultiplyPoint(corner, out);
    if (!(out[3] > 0.0))
    {
      // A corner at or behind the eye: the volume may reach the near plane, so test there
      // (geometry in front of the rays still stops them through the depth limits).
      return 0.0f;
    }
    minimum = std::min(minimum, out[2] / out[3]);
  }
  return static_cast<float>(std::max(0.0, minimum));
}
