/**
 * @file SegmentIntegration.h
 * @brief What a walk adds to its ray between two depths: the segment in one cell (scalar
 * linear along it, or the cell's native interpolation, sub-stepped), and several unconnected
 * parts overlapping in depth (internal to the renderer).
 */
#ifndef meray_SegmentIntegration_h
#define meray_SegmentIntegration_h

#include "CompilerHints.h"
#include "Integrator.h"
#include "Walk.h"
#include "WalkContext.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace meray
{
namespace detail
{

// A piece along which the scalar is linear, from `sample` to s1 over `length` (> 0): integrated
// into `acc`, and `sample` moved to s1. The step of Integrate and of Run's fused tetrahedral
// loop, which passes the context's fields it keeps in registers.
MERAY_ALWAYS_INLINE void IntegrateLinearScalar(const TransferFunction& tf, IntegratorType type,
  const PreIntegrationTable* table, double s1, double length, ScalarSample& sample,
  RayAccumulator& acc)
{
  ScalarSample end;
  SampleAttenuation(tf, s1, sample.Interval, end);
  if (!IntegrateRegrouped(type, tf, sample, end, length, acc, table))
  {
    const bool regrouped =
      (type == IntegratorType::PreIntegrated && table) || type == IntegratorType::Linear;
    if (regrouped && sample.Interval != end.Interval && length > 0.0)
    {
      IntegrateCrossingRegrouped(type, tf, sample.S, s1, length, acc, table);
    }
    else
    {
      IntegrateSamples(type, tf, sample, end, length, acc, table);
    }
  }
  sample = end;
}

// A cell of zero length along the ray (flat, or crossed at a vertex or an edge) adds nothing,
// but the scalar jumps across it to its exit's: the next cell starts there.
MERAY_ALWAYS_INLINE void JumpToScalar(const TransferFunction& tf, double s1, ScalarSample& sample)
{
  if (sample.S != s1)
  {
    SampleTransferFunction(tf, s1, sample.Interval, sample);
  }
}

template <class Ray>
class SegmentIntegrator
{
public:
  // `trace`, if not null, receives every segment integrated.
  SegmentIntegrator(
    const Context& ctx, const Ray& ray, FrameStatistics& stats, std::vector<RaySegment>* trace)
    : Ctx(ctx)
    , R(ray)
    , Stats(stats)
    , Trace(trace)
  {
  }

  // Integrates walk w from its current depth to `until` (<= its exit) and moves it there.
  void Integrate(Walk& w, double until, double scale, RayAccumulator& acc, double& length)
  {
    if (!(until > w.T0))
    {
      if (until >= w.T1 && !this->Ctx.CellScalars)
      {
        JumpToScalar(*this->Ctx.Function, w.S1, w.Sample0);
      }
      if (this->Trace && until >= w.T1)
      {
        // Zero-length cells are part of the walk too (adjacency checks need every cell).
        this->Trace->push_back(RaySegment{ w.Cell, w.T0, w.T0, w.S0, w.S1 });
      }
      return;
    }
    if (this->Ctx.Native && !this->Ctx.CellScalars && !this->Ctx.Tetrahedral)
    {
      const int shape = this->Ctx.Mesh->GetCellShape(w.Cell);
      if (shape != ShapeTetra)
      {
        this->IntegrateNative(w, shape, until, scale, acc, length);
        return;
      }
    }
    const TransferFunction& tf = *this->Ctx.Function;
    const double segment = (until - w.T0) * scale;
    double sBegin, sEnd;
    if (this->Ctx.CellScalars)
    {
      sBegin = sEnd = this->Ctx.Scalar(w.Cell);
      if (w.Sample0.Interval < 0 || w.Sample0.S != sEnd || !w.Sample0.HasRgb)
      {
        SampleTransferFunction(tf, sEnd, w.Sample0.Interval, w.Sample0);
      }
      IntegrateSamples(
        this->Ctx.Integrator, tf, w.Sample0, w.Sample0, segment, acc, this->Ctx.PreIntegration);
    }
    else
    {
      sBegin = w.Sample0.S;
      sEnd = until >= w.T1 || !(w.T1 > w.T0)
        ? w.S1
        : w.S0 + (w.S1 - w.S0) * ((until - w.T0) / (w.T1 - w.T0));
      IntegrateLinearScalar(
        tf, this->Ctx.Integrator, this->Ctx.PreIntegration, sEnd, segment, w.Sample0, acc);
    }
    length += segment;
    if (this->Trace)
    {
      this->Trace->push_back(RaySegment{ w.Cell, w.T0, until, sBegin, sEnd });
    }
    w.T0 = until;
    w.S0 = sEnd;
  }

  // Moves walk w from its current depth to `until` (<= its exit) without integrating: the
  // part of its ray in front of where the ray's integration starts. Only ever before the first
  // integrated segment, so no accumulated piece is open; the transfer function is sampled where
  // the walk stops, as at an entry.
  void Skip(Walk& w, double until)
  {
    if (!(until > w.T0))
    {
      return;
    }
    if (!this->Ctx.CellScalars)
    {
      const double s = until >= w.T1 || !(w.T1 > w.T0)
        ? w.S1
        : w.S0 + (w.S1 - w.S0) * ((until - w.T0) / (w.T1 - w.T0));
      SampleTransferFunction(*this->Ctx.Function, s, w.Sample0.Interval, w.Sample0);
      w.S0 = s;
    }
    w.T0 = until;
    w.RValid = false;
  }

  // Several unconnected parts overlap on [T0, until]: their media add up (attenuations and
  // emissions sum), so integrate the combined medium on sub-intervals, on each of which the
  // summed attenuation is exactly linear and the emission-weighted colour nearly so.
  void IntegrateOverlap(
    Walk* walks, int active, double until, double scale, RayAccumulator& acc, double& length)
  {
    const double from = walks[0].T0;
    if (!(until > from))
    {
      for (int k = 0; k < active; ++k)
      {
        this->Integrate(walks[k], until, scale, acc, length);
      }
      return;
    }
    const TransferFunction& tf = *this->Ctx.Function;
    auto medium = [&](double t, double rgb[3], double& tau)
    {
      double emission[3] = { 0.0, 0.0, 0.0 };
      tau = 0.0;
      for (int k = 0; k < active; ++k)
      {
        double c[3], tk;
        tf.Evaluate(this->ScalarAt(walks[k], t), c, tk);
        tau += tk;
        for (int i = 0; i < 3; ++i)
        {
          emission[i] += c[i] * tk;
        }
      }
      for (int i = 0; i < 3; ++i)
      {
        rgb[i] = tau > 0.0 ? emission[i] / tau : 0.0;
      }
    };
    double c0[3], tau0, c1[3], tau1;
    medium(from, c0, tau0);
    medium(until, c1, tau1);
    const double depth = std::max(tau0, tau1) * (until - from) * scale;
    const int pieces = static_cast<int>(std::min(256.0, 8.0 + std::ceil(8.0 * depth)));
    const double h = (until - from) / pieces;
    for (int p = 1; p <= pieces; ++p)
    {
      if (p < pieces)
      {
        medium(from + p * h, c1, tau1);
      }
      else
      {
        medium(until, c1, tau1);
      }
      double color[3], alpha;
      IntegrateLinearPiece(h * scale, c0, tau0, c1, tau1, color, alpha);
      Composite(acc, color, alpha);
      std::copy(c1, c1 + 3, c0);
      tau0 = tau1;
    }
    for (int k = 0; k < active; ++k)
    {
      Walk& w = walks[k];
      const double sEnd = this->ScalarAt(w, until);
      length += (until - w.T0) * scale;
      if (this->Trace)
      {
        this->Trace->push_back(RaySegment{ w.Cell, w.T0, until, this->ScalarAt(w, w.T0), sEnd });
      }
      w.S0 = sEnd;
      w.T0 = until;
      SampleTransferFunction(tf, sEnd, w.Sample0.Interval, w.Sample0);
    }
  }

private:
  // Native interpolation in a non-tetrahedral cell, from w.T0 to `until`: the scalar at a
  // depth comes from the cell's interpolation functions at the parametric point of the ray's
  // point there (Newton, started from the interpolated parametric points of the neighbouring
  // samples). Each interval is sampled at its thirds: when both samples are within the
  // tolerance of the chord (which no cubic, and so no trilinear field along a straight
  // parametric path, passes with a non-zero deviation) it is integrated as three linear
  // pieces, otherwise it is split in three. On a planar face the interpolation depends on the
  // face's vertices only, so neighbours agree on the entry and exit values; on a warped quad
  // the ray crosses the split triangles, slightly off the bilinear surface, and the two cells
  // may differ there by the cell's curvature (a jump of the order of the quad's warp). Where
  // unconnected parts overlap (IntegrateOverlap) the scalar is linear between entry and exit.
  MERAY_NOINLINE void IntegrateNative(
    Walk& w, int shape, double until, double scale, RayAccumulator& acc, double& length)
  {
    const std::int64_t* cp = this->Ctx.CellPoints(w.Cell);
    const int n = GetShapeFaces(shape)->Points;
    const double* points[MaxCellPoints];
    double values[MaxCellPoints];
    for (int k = 0; k < n; ++k)
    {
      points[k] = this->Ctx.ViewPoint(cp[k]);
      values[k] = this->Ctx.Scalar(cp[k]);
    }
    struct Node
    {
      double T, S, R[3];
      int Depth; // of the interval ending here
    };
    // Hexahedra and voxels (most non-tetrahedral cells): the map in monomial form.
    const bool trilinear = shape == ShapeHexahedron || shape == ShapeVoxel;
    Trilinear map;
    if (trilinear)
    {
      map.Build(shape, points, values);
    }
    auto evaluate = [&](Node& node)
    {
      double x[3];
      this->R.Point(node.T, x);
      if (trilinear)
      {
        if (!map.Inverse(x, node.R))
        {
          ++this->Stats.InverseMapFailures;
        }
        node.S = map.Value(node.R);
        return;
      }
      if (!InverseMap(shape, points, n, x, node.R))
      {
        ++this->Stats.InverseMapFailures;
      }
      double weights[MaxCellPoints] = {};
      ShapeFunctions(shape, node.R, weights, nullptr);
      double value = 0.0;
      for (int k = 0; k < n; ++k)
      {
        value += weights[k] * values[k];
      }
      node.S = value;
    };
    auto between = [](const Node& a, const Node& b, double f, int depth)
    {
      return Node{ a.T + (b.T - a.T) * f, 0.0,
        { a.R[0] + (b.R[0] - a.R[0]) * f, a.R[1] + (b.R[1] - a.R[1]) * f,
          a.R[2] + (b.R[2] - a.R[2]) * f },
        depth };
    };
    const TransferFunction& tf = *this->Ctx.Function;
    Node a{ w.T0, w.S0, { w.R[0], w.R[1], w.R[2] }, 0 };
    if (!w.RValid)
    {
      // Newton's start: the entry triangle's corners weighted by the crossing's barycentric
      // weights (each vertex weighs the side of the opposite edge).
      ShapeCenter(shape, a.R);
      const double l[3] = { std::max(0.0, w.Sigma * w.Values[1]),
        std::max(0.0, w.Sigma * w.Values[2]), std::max(0.0, w.Sigma * w.Values[0]) };
      const double sum = l[0] + l[1] + l[2];
      if (sum > 0.0 && std::isfinite(sum))
      {
        a.R[0] = a.R[1] = a.R[2] = 0.0;
        for (int k = 0; k < 3; ++k)
        {
          int local = 0;
          while (local < n - 1 && cp[local] != w.Ids[k])
          {
            ++local;
          }
          double corner[3];
          ShapeCorner(shape, local, corner);
          for (int i = 0; i < 3; ++i)
          {
            a.R[i] += l[k] / sum * corner[i];
          }
        }
      }
      evaluate(a);
      w.S0 = a.S;
      w.RValid = true;
      SampleTransferFunction(tf, w.S0, w.Sample0.Interval, w.Sample0);
    }
    const double sBegin = w.S0;
    auto emit = [&](const Node& to)
    {
      ScalarSample end;
      SampleTransferFunction(tf, to.S, w.Sample0.Interval, end);
      const double piece = (to.T - a.T) * scale;
      if (!IntegrateRegrouped(
            this->Ctx.Integrator, tf, w.Sample0, end, piece, acc, this->Ctx.PreIntegration))
      {
        IntegrateSamples(
          this->Ctx.Integrator, tf, w.Sample0, end, piece, acc, this->Ctx.PreIntegration);
      }
      w.Sample0 = end;
      a = to;
      ++this->Stats.CellPieces;
    };
    // Right ends of the intervals still to integrate, nearest on top.
    Node stack[2 * 9 + 2];
    int top = 0;
    stack[top] = until >= w.T1 ? Node{ until, 0.0, { w.R1[0], w.R1[1], w.R1[2] }, 0 }
                               : Node{ until, 0.0, { a.R[0], a.R[1], a.R[2] }, 0 };
    evaluate(stack[top++]);
    const int maxDepth = this->Ctx.NativeMaxDepth;
    const double tolerance = this->Ctx.NativeTolerance;
    while (top > 0)
    {
      const Node b = stack[--top];
      Node p = between(a, b, 1.0 / 3.0, b.Depth + 1), q = between(a, b, 2.0 / 3.0, b.Depth + 1);
      evaluate(p);
      evaluate(q);
      const bool linear = std::fabs(p.S - (2.0 * a.S + b.S) / 3.0) <= tolerance &&
        std::fabs(q.S - (a.S + 2.0 * b.S) / 3.0) <= tolerance;
      if (linear || b.Depth >= maxDepth)
      {
        emit(p);
        emit(q);
        emit(b);
        continue;
      }
      Node right = b;
      right.Depth = b.Depth + 1;
      stack[top++] = right;
      stack[top++] = q;
      stack[top++] = p;
    }
    length += (until - w.T0) * scale;
    if (this->Trace)
    {
      this->Trace->push_back(RaySegment{ w.Cell, w.T0, until, sBegin, a.S });
    }
    w.T0 = until;
    w.S0 = a.S;
    std::copy(a.R, a.R + 3, w.R);
    if (until >= w.T1)
    {
      w.S1 = a.S;
    }
  }

  // Scalar of walk w at depth t (linear between its entry and exit in the current cell).
  double ScalarAt(const Walk& w, double t) const
  {
    if (this->Ctx.CellScalars)
    {
      return this->Ctx.Scalar(w.Cell);
    }
    if (!(w.T1 > w.T0) || t >= w.T1)
    {
      return w.S1;
    }
    return w.S0 + (w.S1 - w.S0) * ((t - w.T0) / (w.T1 - w.T0));
  }

  const Context& Ctx;
  const Ray& R;
  FrameStatistics& Stats;
  std::vector<RaySegment>* Trace;
};

} // namespace detail
} // namespace meray

#endif
