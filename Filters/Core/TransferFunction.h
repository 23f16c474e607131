/**
 * @file TransferFunction.h
 * @brief Piecewise-linear colour and attenuation of a scalar, merged into one table.
 *
 * The VTK glue fills it from vtkVolumeProperty with the convention of VTK's unstructured
 * integrators: attenuation = scalar opacity / ScalarOpacityUnitDistance, emission = colour *
 * attenuation, colours front to back and premultiplied. Colour and attenuation nodes are
 * merged, so between two consecutive breakpoints both are linear in the scalar: an
 * integrator that splits a segment at the breakpoints it crosses integrates exactly linear
 * colour and attenuation on each piece.
 */
#ifndef meray_TransferFunction_h
#define meray_TransferFunction_h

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
  /// the last, k in between breakpoints k-1 and k.
  int FindInterval(double s) const;
  /// Colour and attenuation at s on piece `interval` (extrapolating that piece's line).
  void EvaluateOn(int interval, double s, double rgb[3], double& tau) const;
  void Evaluate(double s, double rgb[3], double& tau) const
  {
    this->EvaluateOn(this->FindInterval(s), s, rgb, tau);
  }

  const std::vector<double>& GetBreakpoints() const { return this->Breakpoints; }
  int Size() const { return static_cast<int>(this->Breakpoints.size()); }
  /// True when the attenuation is zero everywhere (nothing to integrate).
  bool IsTransparent() const { return this->MaxAttenuation <= 0.0; }

private:
  std::vector<double> ColorX, ColorRGB, OpacityX, OpacityTau;
  bool ClampColor = true, ClampOpacity = true;
  // Merged table: at breakpoint k, Values[4 k .. 4 k + 3] = r, g, b, tau.
  std::vector<double> Breakpoints, Values;
  double Below[4] = { 0, 0, 0, 0 }, Above[4] = { 0, 0, 0, 0 };
  double MaxAttenuation = 0.0;
};

} // namespace meray

#endif
