#include "vtkMERayTransferFunction.h"

#include "TransferFunction.h"

#include "vtkColorTransferFunction.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace
{
// A transfer function seen node by node: `Node(i, values)` returns node i's position and
// fills its values (followed by midpoint and sharpness), `Value(s, values)` evaluates it.
struct NodeSource
{
  int Size;
  int Components;
  bool LinearSpace; // interpolates linearly in the values' space (RGB for colours)
  const double* Range;
  std::function<double(int, double*)> Node;
  std::function<void(double, double*)> Value;
};

// Node lists of a transfer function, values scaled by `scale`.
void ExtractNodes(
  const NodeSource& src, double scale, std::vector<double>& x, std::vector<double>& values)
{
  x.clear();
  values.clear();
  const int nc = src.Components;
  if (src.Size == 0)
  {
    x = { 0.0 };
    values.assign(nc, 0.0);
    return;
  }
  double node[8];
  bool linear = src.LinearSpace;
  for (int i = 0; i < src.Size && linear; ++i)
  {
    src.Node(i, node);
    linear = node[nc] == 0.5 && node[nc + 1] == 0.0;
  }
  if (linear)
  {
    for (int i = 0; i < src.Size; ++i)
    {
      double position = src.Node(i, node);
      if (!x.empty() && position <= x.back())
      {
        // A repeated position (AllowDuplicateScalars) is a step: the next node one ulp
        // above, as VTK evaluates it (the left value up to the position, the right one past
        // it); the core integrates such a narrow piece exactly.
        position = std::nextafter(x.back(), std::numeric_limits<double>::infinity());
      }
      x.push_back(position);
      for (int c = 0; c < nc; ++c)
      {
        values.push_back(node[c] * scale);
      }
    }
    return;
  }
  const int samples = src.Range[1] > src.Range[0] ? 1025 : 1;
  for (int i = 0; i < samples; ++i)
  {
    const double s = samples == 1
      ? src.Range[0]
      : src.Range[0] + (src.Range[1] - src.Range[0]) * i / (samples - 1);
    src.Value(s, node);
    x.push_back(s);
    for (int c = 0; c < nc; ++c)
    {
      values.push_back(node[c] * scale);
    }
  }
}

void ColorNodes(vtkColorTransferFunction* ctf, std::vector<double>& x, std::vector<double>& rgb)
{
  NodeSource src{ ctf ? ctf->GetSize() : 0, 3, ctf && ctf->GetColorSpace() == VTK_CTF_RGB,
    ctf ? ctf->GetRange() : nullptr,
    [ctf](int i, double* v)
    {
      double node[6];
      ctf->GetNodeValue(i, node);
      std::copy(node + 1, node + 6, v);
      return node[0];
    },
    [ctf](double s, double* v) { ctf->GetColor(s, v); } };
  ExtractNodes(src, 1.0, x, rgb);
}

void PiecewiseNodes(
  vtkPiecewiseFunction* pwf, double scale, std::vector<double>& x, std::vector<double>& y)
{
  NodeSource src{ pwf ? pwf->GetSize() : 0, 1, true, pwf ? pwf->GetRange() : nullptr,
    [pwf](int i, double* v)
    {
      double node[4];
      pwf->GetNodeValue(i, node);
      std::copy(node + 1, node + 4, v);
      return node[0];
    },
    [pwf](double s, double* v) { v[0] = pwf->GetValue(s); } };
  ExtractNodes(src, scale, x, y);
}

// The first node of `function` (`components` values from node[1]) whose position is not finite
// or whose value is outside [0, `top`]: an error naming it, or empty. A NaN colour became 0 and
// a colour of 1e30 flowed into the image.
template <typename Function>
std::string BadNode(Function* function, int components, double top, const char* what)
{
  const int n = function ? function->GetSize() : 0;
  for (int i = 0; i < n; ++i)
  {
    double node[6];
    function->GetNodeValue(i, node);
    bool bad = !std::isfinite(node[0]);
    for (int c = 1; c <= components; ++c)
    {
      bad = bad || !(node[c] >= 0.0 && node[c] <= top);
    }
    if (!bad)
    {
      continue;
    }
    std::ostringstream msg;
    msg << "the " << what << " transfer function's node " << i << " (scalar " << node[0]
        << ") has " << (components > 1 ? "(" : "");
    for (int c = 1; c <= components; ++c)
    {
      msg << (c > 1 ? ", " : "") << node[c];
    }
    msg << (components > 1 ? ")" : "") << ": node scalars must be finite and " << what
        << (top > 1.0 ? " values finite and at least 0" : " values in [0, 1]");
    return msg.str();
  }
  return std::string();
}
} // namespace

//------------------------------------------------------------------------------
bool vtkMERayTransferFunction::Convert(
  vtkVolumeProperty* property, meray::TransferFunction& function, std::string& error)
{
  const double unitDistance = property->GetScalarOpacityUnitDistance(0);
  if (!(unitDistance > 0.0))
  {
    error = "ScalarOpacityUnitDistance must be positive";
    return false;
  }
  vtkPiecewiseFunction* opacity = property->GetScalarOpacity(0);
  const bool gray = property->GetColorChannels(0) == 1;
  error = gray ? BadNode(property->GetGrayTransferFunction(0), 1, 1.0, "gray")
               : BadNode(property->GetRGBTransferFunction(0), 3, 1.0, "colour");
  if (error.empty())
  {
    error = BadNode(opacity, 1, std::numeric_limits<double>::max(), "opacity");
  }
  if (!error.empty())
  {
    return false;
  }
  std::vector<double> cx, crgb, ox, otau;
  bool clampColor = true;
  if (gray)
  {
    vtkPiecewiseFunction* grayFunction = property->GetGrayTransferFunction(0);
    std::vector<double> gy;
    PiecewiseNodes(grayFunction, 1.0, cx, gy);
    for (double g : gy)
    {
      crgb.insert(crgb.end(), { g, g, g });
    }
    clampColor = grayFunction ? grayFunction->GetClamping() != 0 : true;
  }
  else
  {
    vtkColorTransferFunction* color = property->GetRGBTransferFunction(0);
    ColorNodes(color, cx, crgb);
    clampColor = color ? color->GetClamping() != 0 : true;
  }
  PiecewiseNodes(opacity, 1.0 / unitDistance, ox, otau);
  function.SetColor(cx, crgb, clampColor);
  function.SetAttenuation(ox, otau, opacity ? opacity->GetClamping() != 0 : true);
  if (!function.Build())
  {
    error = "invalid transfer function (negative or non-finite values)";
    return false;
  }
  return true;
}
