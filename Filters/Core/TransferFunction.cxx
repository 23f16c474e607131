#include "TransferFunction.h"

#include <algorithm>
#include <cmath>

namespace meray
{

void TransferFunction::SetColor(
  const std::vector<double>& x, const std::vector<double>& rgb, bool clamp)
{
  this->ColorX = x;
  this->ColorRGB = rgb;
  this->ClampColor = clamp;
}

void TransferFunction::SetAttenuation(
  const std::vector<double>& x, const std::vector<double>& tau, bool clamp)
{
  this->OpacityX = x;
  this->OpacityTau = tau;
  this->ClampOpacity = clamp;
}

namespace
{
// Linear interpolation of a node list at s (s inside [x.front(), x.back()]).
double Interpolate(const std::vector<double>& x, const double* y, int stride, double s)
{
  if (x.size() == 1 || s <= x.front())
  {
    return y[0];
  }
  if (s >= x.back())
  {
    return y[stride * (x.size() - 1)];
  }
  const auto k = static_cast<int>(std::upper_bound(x.begin(), x.end(), s) - x.begin());
  const double w = (s - x[k - 1]) / (x[k] - x[k - 1]);
  return y[stride * (k - 1)] * (1.0 - w) + y[stride * k] * w;
}

bool IsIncreasingAndFinite(const std::vector<double>& x)
{
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (!std::isfinite(x[i]) || (i > 0 && !(x[i] > x[i - 1])))
    {
      return false;
    }
  }
  return !x.empty();
}
} // namespace

bool TransferFunction::Build()
{
  if (!IsIncreasingAndFinite(this->ColorX) || !IsIncreasingAndFinite(this->OpacityX) ||
    this->ColorRGB.size() != 3 * this->ColorX.size() ||
    this->OpacityTau.size() != this->OpacityX.size())
  {
    return false;
  }
  for (double tau : this->OpacityTau)
  {
    if (!(tau >= 0.0) || !std::isfinite(tau))
    {
      return false;
    }
  }
  this->Breakpoints = this->ColorX;
  this->Breakpoints.insert(this->Breakpoints.end(), this->OpacityX.begin(), this->OpacityX.end());
  std::sort(this->Breakpoints.begin(), this->Breakpoints.end());
  this->Breakpoints.erase(
    std::unique(this->Breakpoints.begin(), this->Breakpoints.end()), this->Breakpoints.end());
  this->Values.resize(4 * this->Breakpoints.size());
  this->MaxAttenuation = 0.0;
  for (std::size_t k = 0; k < this->Breakpoints.size(); ++k)
  {
    const double s = this->Breakpoints[k];
    // Inside the merged range a function that has ended is held (clamp) or zero.
    for (int c = 0; c < 3; ++c)
    {
      const bool inside = s >= this->ColorX.front() && s <= this->ColorX.back();
      this->Values[4 * k + c] = (inside || this->ClampColor)
        ? Interpolate(this->ColorX, this->ColorRGB.data() + c, 3, s)
        : 0.0;
    }
    const bool inside = s >= this->OpacityX.front() && s <= this->OpacityX.back();
    this->Values[4 * k + 3] =
      (inside || this->ClampOpacity) ? Interpolate(this->OpacityX, this->OpacityTau.data(), 1, s) : 0.0;
    this->MaxAttenuation = std::max(this->MaxAttenuation, this->Values[4 * k + 3]);
  }
  for (int c = 0; c < 4; ++c)
  {
    const bool clamp = c < 3 ? this->ClampColor : this->ClampOpacity;
    this->Below[c] = clamp ? this->Values[c] : 0.0;
    this->Above[c] = clamp ? this->Values[4 * (this->Breakpoints.size() - 1) + c] : 0.0;
  }
  return true;
}

int TransferFunction::FindInterval(double s) const
{
  return static_cast<int>(
    std::upper_bound(this->Breakpoints.begin(), this->Breakpoints.end(), s) -
    this->Breakpoints.begin());
}

void TransferFunction::EvaluateOn(int interval, double s, double rgb[3], double& tau) const
{
  const int n = this->Size();
  const double* v;
  if (interval <= 0 || interval >= n)
  {
    v = interval <= 0 ? this->Below : this->Above;
    rgb[0] = v[0];
    rgb[1] = v[1];
    rgb[2] = v[2];
    tau = v[3];
    return;
  }
  const double x0 = this->Breakpoints[interval - 1], x1 = this->Breakpoints[interval];
  const double w = (s - x0) / (x1 - x0);
  const double* a = this->Values.data() + 4 * (interval - 1);
  const double* b = a + 4;
  rgb[0] = a[0] + (b[0] - a[0]) * w;
  rgb[1] = a[1] + (b[1] - a[1]) * w;
  rgb[2] = a[2] + (b[2] - a[2]) * w;
  tau = std::max(0.0, a[3] + (b[3] - a[3]) * w);
}

} // namespace meray
