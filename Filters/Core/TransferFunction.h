/**
 * @file TransferFunction.h
 * @brief Piecewise-linear colour and attenuation of a scalar, merged into one table.
 *
 * The VTK glue fills it from vtkVolumeProperty with the convention of VTK's unstructured
 * integrators: attenuation = scalar opacity / ScalarOpacityUnitDistance, emission = colour *
 * attenuation, colours front to back and premultiplied. Colour and attenuation nodes are
 * merged, so between two consecutive breakpoints both are linear in the scalar: an
 * integrator that splits a segment at the breakpoints it crosses integrates exactly linear
 * colour and attenuation on each piece. Outside its nodes a function is held at its end value
 * (clamped) or zero (not clamped, as vtkPiecewiseFunction::ClampingOff): then it steps to zero
 * at its end node, and the pieces beyond are zero.
 */
#ifndef meray_TransferFunction_h
#define meray_TransferFunction_h

#include <cstdint>
#include <vector>

namespace meray
{

class TransferFunction
{
public:
  /// Colour nodes: scalar x[i] -> rgb[3 i .. 3 i + 2]; x strictly increasing, at least one node.
  /// With `clamp` the end colours extend beyond the nodes, otherwise colour is 0 there.
  void SetColor(const std::vector<double>& x, const std::vector<double>& rgb, bool clamp);
  /// Attenuation nodes (per unit length, >= 0): scalar x[i] -> tau[i].
  void SetAttenuation(const std::vector<double>& x, const std::vector<double>& tau, bool clamp);

  /// Merges the two functions; call after the setters. Returns false if a function is empty,
  /// not increasing, or has a negative or non-finite value.
  bool Build();

  /// Index of the linear piece holding scalar s: 0 below the first breakpoint, Size() above
  /// the last, k in between breakpoints k-1 and k. A breakpoint belongs to the piece above it,
  /// except the last node of a function that is not clamped (zero beyond it): that one closes
  /// the piece below, so the node has its value (as in vtkPiecewiseFunction).
  int FindInterval(double s) const;
  /// FindInterval, starting from a nearby interval (the previous sample of the same ray).
  int FindInterval(double s, int hint) const
  {
    const int n = this->Size();
    // The common case first: s strictly inside the hint's inner piece.
    if (hint > 0 && hint < n && this->Breakpoints[hint - 1] < s && s < this->Breakpoints[hint])
    {
      return hint;
    }
    // Valid when FindInterval(s) would return it: s within the piece, its ends assigned as
    // there (a breakpoint belongs to the piece above it unless it closes the one below).
    if (hint >= 0 && hint <= n &&
      (hint == 0 || this->Breakpoints[hint - 1] < s ||
        (this->Breakpoints[hint - 1] == s && !this->ClosesBelow[hint - 1])) &&
      (hint == n || s < this->Breakpoints[hint] ||
        (s == this->Breakpoints[hint] && this->ClosesBelow[hint])))
    {
      return hint;
    }
    return this->FindInterval(s);
  }
  /// Colour and attenuation at s on piece `interval` (extrapolating that piece's line).
  void EvaluateOn(int interval, double s, double rgb[3], double& tau) const
  {
    double w;
    this->EvaluateOn(interval, s, rgb, tau, w);
  }
  /// The same, and w: where s lies on the piece, rgb = a + (b - a) w with a, b the piece's
  /// end colours (PieceEnds; w = 0 on the two outer, constant pieces).
  void EvaluateOn(int interval, double s, double rgb[3], double& tau, double& w) const
  {
    const int n = this->Size();
    if (interval <= 0 || interval >= n)
    {
      const double* v = interval <= 0 ? this->Below : this->Above;
      rgb[0] = v[0];
      rgb[1] = v[1];
      rgb[2] = v[2];
      tau = v[3];
      w = 0.0;
      return;
    }
    // (s - x0) / (x1 - x0), the reciprocal width precomputed: monotone in s like the quotient,
    // so each piece's largest attenuation on an interval is still at one of its ends. (Pieces
    // narrower than 1 / DBL_MAX, whose reciprocal overflows, divide.)
    const double x0 = this->Breakpoints[interval - 1];
    w = this->NarrowPieces ? (s - x0) / (this->Breakpoints[interval] - x0)
                           : (s - x0) * this->InverseWidths[interval - 1];
    const double* a = this->Values.data() + 8 * (interval - 1);
    const double* b = a + 4;
    rgb[0] = a[0] + (b[0] - a[0]) * w;
    rgb[1] = a[1] + (b[1] - a[1]) * w;
    rgb[2] = a[2] + (b[2] - a[2]) * w;
    const double t = a[3] + (b[3] - a[3]) * w;
    tau = t > 0.0 ? t : 0.0;
  }
  /// The attenuation alone at s on piece `interval`, and w (EvaluateOn, without the colour).
  double AttenuationOn(int interval, double s, double& w) const
  {
    const int n = this->Size();
    if (interval <= 0 || interval >= n)
    {
      w = 0.0;
      return (interval <= 0 ? this->Below : this->Above)[3];
    }
    const double x0 = this->Breakpoints[interval - 1];
    w = this->NarrowPieces ? (s - x0) / (this->Breakpoints[interval] - x0)
                           : (s - x0) * this->InverseWidths[interval - 1];
    const double* a = this->Values.data() + 8 * (interval - 1);
    const double t = a[3] + (a[7] - a[3]) * w;
    return t > 0.0 ? t : 0.0;
  }
  void Evaluate(double s, double rgb[3], double& tau) const
  {
    this->EvaluateOn(this->FindInterval(s), s, rgb, tau);
  }
  /// Piece `interval`'s ends: r, g, b, tau at w = 0, then at w = 1 (EvaluateOn); the outer
  /// pieces are constant (both ends alike).
  const double* PieceEnds(int interval) const
  {
    return interval <= 0
      ? this->BelowEnds
      : (interval >= this->Size() ? this->AboveEnds : this->Values.data() + 8 * (interval - 1));
  }

  const std::vector<double>& GetBreakpoints() const { return this->Breakpoints; }
  /// 1 / (breakpoint k+1 - breakpoint k), as EvaluateOn uses it; null when some piece is too
  /// narrow for its reciprocal (EvaluateOn divides then).
  const double* GetInverseWidths() const
  {
    return this->NarrowPieces ? nullptr : this->InverseWidths.data();
  }
  int Size() const { return static_cast<int>(this->Breakpoints.size()); }
  /// True when the attenuation is zero everywhere (nothing to integrate).
  bool IsTransparent() const { return this->MaxAttenuation <= 0.0; }
  /// True when the attenuation, as EvaluateOn() gives it on each piece, is zero on all of
  /// [lo, hi]; false for NaN or reversed bounds. Emission is colour times attenuation: a cell
  /// whose scalars lie in such a range adds nothing to any ray, with any integrator.
  bool IsTransparentOn(double lo, double hi) const;
  /// Changes at every successful Build() (unique across all functions): lets derived state
  /// (e.g. the renderer's visible cells) know whether the function changed in place.
  std::uint64_t GetVersion() const { return this->Version; }

private:
  std::vector<double> ColorX, ColorRGB, OpacityX, OpacityTau;
  bool ClampColor = true, ClampOpacity = true;
  // Merged table: piece k (between breakpoints k-1 and k) is linear from Values[8 (k-1) ..
  // 8 (k-1) + 3] (r, g, b, tau at its left end) to the next four (at its right end). Ends are
  // per piece: a function that is not clamped drops to zero at its end node (a step).
  std::vector<double> Breakpoints, Values;
  std::vector<double> InverseWidths; // 1 / (Breakpoints[k + 1] - Breakpoints[k])
  bool NarrowPieces = false;         // some reciprocal width overflows: divide instead
  double Below[4] = { 0, 0, 0, 0 }, Above[4] = { 0, 0, 0, 0 };
  double BelowEnds[8] = { 0, 0, 0, 0, 0, 0, 0, 0 }, AboveEnds[8] = { 0, 0, 0, 0, 0, 0, 0, 0 };
  double MaxAttenuation = 0.0;
  // ZeroPieces[p]: how many of the pieces 0 .. p-1 (FindInterval's numbering, Size() + 1
  // pieces) have zero attenuation throughout (at both ends: they are linear).
  std::vector<int> ZeroPieces;
  // ClosesBelow[k]: breakpoint k belongs to piece k (below it), not k + 1.
  std::vector<char> ClosesBelow;
  std::uint64_t Version = 0;
};

} // namespace meray

#endif
