#include "TransferFunction.h"

#include <algorithm>
#include <atomic>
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
    this->Values[4 * k + 3] = (inside || this->ClampOpacity)
      ? Interpolate(this->OpacityX, this->OpacityTau.data(), 1, s)
      : 0.0;
    this->MaxAttenuation = std::max(this->MaxAttenuation, this->Values[4 * k + 3]);
  }
  for (int c = 0; c < 4; ++c)
  {
    const bool clamp = c < 3 ? this->ClampColor : this->ClampOpacity;
    this->Below[c] = clamp ? this->Values[c] : 0.0;
    this->Above[c] = clamp ? this->Values[4 * (this->Breakpoints.size() - 1) + c] : 0.0;
  }
  const int n = this->Size();
  this->ZeroPieces.assign(n + 2, 0);
  for (int p = 0; p <= n; ++p)
  {
    const bool zero = p == 0
      ? this->Below[3] <= 0.0
      : (p == n ? this->Above[3] <= 0.0
                : this->Values[4 * (p - 1) + 3] <= 0.0 && this->Values[4 * p + 3] <= 0.0);
    this->ZeroPieces[p + 1] = this->ZeroPieces[p] + (zero ? 1 : 0);
  }
  static std::atomic<std::uint64_t> builds(0);
  this->Version = ++builds;
  return true;
}

bool TransferFunction::IsTransparentOn(double lo, double hi) const
{
  if (!(lo <= hi) || this->ZeroPieces.empty())
  {
    return false;
  }
  // Each piece is linear (the outer ones constant): its largest value on the part of [lo, hi]
  // it covers is at one of that part's ends. Pieces covered whole are looked up.
  const int a = this->FindInterval(lo), b = this->FindInterval(hi);
  auto zeroAt = [this](int piece, double s)
  {
    double rgb[3], tau;
    this->EvaluateOn(piece, s, rgb, tau);
    return !(tau > 0.0);
  };
  if (a == b)
  {
    return zeroAt(a, lo) && zeroAt(a, hi);
  }
  return zeroAt(a, lo) && zeroAt(a, this->Breakpoints[a]) && zeroAt(b, this->Breakpoints[b - 1]) &&
    zeroAt(b, hi) && this->ZeroPieces[b] - this->ZeroPieces[a + 1] == b - a - 1;
}

int TransferFunction::FindInterval(double s) const
{
  return static_cast<int>(std::upper_bound(this->Breakpoints.begin(), this->Breakpoints.end(), s) -
    this->Breakpoints.begin());
}

} // namespace meray
