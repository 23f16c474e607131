#include "vtkMERayCameraView.h"

#include "ExactPredicates.h"

#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkVolume.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>

namespace
{
bool AllFinite(vtkMatrix4x4* m)
{
  const double* e = m->GetData();
  return std::all_of(e, e + 16, [](double v) { return std::isfinite(v); });
}

bool RowIsZero(vtkMatrix4x4* m, int row)
{
  return m->GetElement(row, 0) == 0.0 && m->GetElement(row, 1) == 0.0 &&
    m->GetElement(row, 2) == 0.0;
}

std::string Point(const double* p)
{
  std::ostringstream out;
  out << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return out.str();
}
} // namespace

//------------------------------------------------------------------------------
bool vtkMERayCameraView::Diagnose(
  vtkCamera* camera, vtkVolume* vol, std::string& error, std::string& blank)
{
  blank.clear();
  vtkMatrix4x4* volume = vol->GetMatrix();
  if (!AllFinite(volume))
  {
    error = "the volume's matrix (its position, orientation, scale, origin or user matrix) "
            "holds NaN or an infinity";
    return false;
  }
  vtkMatrix4x4* viewMatrix = camera->GetViewTransformMatrix();
  const double* eye = camera->GetPosition();
  const double* up = camera->GetViewUp();
  if (!std::isfinite(eye[0] + eye[1] + eye[2]) || !AllFinite(viewMatrix) ||
    !std::isfinite(up[0] + up[1] + up[2]))
  {
    error = "the camera's position, focal point or view-up holds NaN or an infinity (a camera "
            "fitted to coordinates beyond ~1e150 overflows: then rescale the data)";
    return false;
  }
  // vtkCamera leaves the view matrix's rotation zero where its frame is undefined: all of it
  // when the focal point is the position, the first two rows when the view-up lies along the
  // direction of view.
  if (RowIsZero(viewMatrix, 2))
  {
    error = "the camera's focal point is its position " + Point(eye) +
      ": it has no direction of view. Set the focal point elsewhere or reset the camera "
      "(vtkRenderer::ResetCamera)";
    return false;
  }
  if (camera->GetParallelProjection() && !(camera->GetParallelScale() > 0.0))
  {
    std::ostringstream msg;
    msg << "the camera's ParallelScale is " << camera->GetParallelScale()
        << ": a parallel view needs a positive height (vtkCamera::SetParallelScale)";
    error = msg.str();
    return false;
  }
  if (RowIsZero(viewMatrix, 0) || RowIsZero(viewMatrix, 1))
  {
    blank = "the camera's view-up " + Point(up) + " lies along its direction of view " +
      Point(camera->GetDirectionOfProjection()) +
      ", so the image has no up and no side: the view is undefined and the image blank. Set a "
      "view-up across the direction of view (vtkCamera::OrthogonalizeViewUp after SetViewUp)";
    return true;
  }
  if (volume->Determinant() == 0.0)
  {
    blank = "the volume's matrix is singular (scaled by 0 along some direction?): it flattens "
            "the mesh to a plane, a line or a point, which has no inside to integrate, so the "
            "image is blank";
  }
  return true;
}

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
