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
  const std::size_t nodes = this->Breakpoints.size();
  this->Values.assign(8 * (nodes > 1 ? nodes - 1 : 0), 0.0);
  this->MaxAttenuation = 0.0;
  // Channel c (0-2 colour, 3 attenuation) just inside a piece [lo, hi], at its end s: pieces
  // lie entirely inside or outside a function's node range (its ends are breakpoints).
  auto channel = [this](int c, double lo, double hi, double s)
  {
    const std::vector<double>& x = c < 3 ? this->ColorX : this->OpacityX;
    const double* y = c < 3 ? this->ColorRGB.data() + c : this->OpacityTau.data();
    const int stride = c < 3 ? 3 : 1;
    const bool inside = lo >= x.front() && hi <= x.back();
    return (inside || (c < 3 ? this->ClampColor : this->ClampOpacity))
      ? Interpolate(x, y, stride, s)
      : 0.0;
  };
  this->InverseWidths.assign(nodes > 1 ? nodes - 1 : 0, 0.0);
  this->NarrowPieces = false;
  for (std::size_t k = 0; k + 1 < nodes; ++k)
  {
    const double lo = this->Breakpoints[k], hi = this->Breakpoints[k + 1];
    this->InverseWidths[k] = 1.0 / (hi - lo);
    this->NarrowPieces = this->NarrowPieces || !std::isfinite(this->InverseWidths[k]);
    for (int c = 0; c < 4; ++c)
    {
      this->Values[8 * k + c] = channel(c, lo, hi, lo);
      this->Values[8 * k + 4 + c] = channel(c, lo, hi, hi);
    }
    this->MaxAttenuation =
      std::max(this->MaxAttenuation, std::max(this->Values[8 * k + 3], this->Values[8 * k + 7]));
  }
  for (int c = 0; c < 4; ++c)
  {
    const bool clamp = c < 3 ? this->ClampColor : this->ClampOpacity;
    const std::vector<double>& x = c < 3 ? this->ColorX : this->OpacityX;
    const double* y = c < 3 ? this->ColorRGB.data() + c : this->OpacityTau.data();
    const int stride = c < 3 ? 3 : 1;
    // Below the first breakpoint / above the last: held only by a clamped function whose
    // node range reaches that far.
    this->Below[c] = clamp ? Interpolate(x, y, stride, this->Breakpoints.front()) : 0.0;
    this->Above[c] = clamp ? Interpolate(x, y, stride, this->Breakpoints.back()) : 0.0;
    this->BelowEnds[c] = this->BelowEnds[4 + c] = this->Below[c];
    this->AboveEnds[c] = this->AboveEnds[4 + c] = this->Above[c];
  }
  this->MaxAttenuation = std::max(this->MaxAttenuation, std::max(this->Below[3], this->Above[3]));
  const int n = this->Size();
  this->ClosesBelow.assign(n, 0);
  for (int k = 0; k < n; ++k)
  {
    const double x = this->Breakpoints[k];
    this->ClosesBelow[k] = k > 0 &&
      ((!this->ClampColor && x == this->ColorX.back()) ||
        (!this->ClampOpacity && x == this->OpacityX.back()));
  }
  this->ZeroPieces.assign(n + 2, 0);
  for (int p = 0; p <= n; ++p)
  {
    const bool zero = p == 0
      ? this->Below[3] <= 0.0
      : (p == n ? this->Above[3] <= 0.0
                : this->Values[8 * (p - 1) + 3] <= 0.0 && this->Values[8 * (p - 1) + 7] <= 0.0);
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
  const int k =
    static_cast<int>(std::upper_bound(this->Breakpoints.begin(), this->Breakpoints.end(), s) -
      this->Breakpoints.begin());
  // The last node of an unclamped function closes the piece below it: the function has its
  // node value there and is zero only beyond (its first node is the lower end of the piece
  // above, as every breakpoint).
  return (k > 0 && s == this->Breakpoints[k - 1] && this->ClosesBelow[k - 1]) ? k - 1 : k;
}

} // namespace meray
