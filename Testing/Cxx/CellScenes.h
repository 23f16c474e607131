/**
 * @file CellScenes.h
 * @brief A renderer of any cell mesh, single cells by their reference shape, box chords and the
 * view helpers that aim a one-pixel ray: what TestCells, TestCellShapes and TestCellImages share.
 */
#ifndef meray_CellScenes_h
#define meray_CellScenes_h

#include "TestHelpers.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace meraytest
{
struct CellRenderer
{
  CellMesh Cells;
  std::vector<double> CellScalars;
  meray::TransferFunction Function;
  meray::UnstructuredMesh Mesh;
  meray::Renderer Render;
  bool Built = false;

  CellRenderer(
    CellMesh cells, const meray::TransferFunction& tf, std::vector<double> cellScalars = {})
    : Cells(std::move(cells))
    , CellScalars(std::move(cellScalars))
    , Function(tf)
  {
    this->Mesh.SetCells(this->Cells.Connectivity.data(), this->Cells.Offsets.data(),
      this->Cells.Shapes.data(), this->Cells.NumberOfCells());
    this->Mesh.SetNumberOfPoints(static_cast<std::int64_t>(this->Cells.Points.size() / 3));
    this->Built = this->Mesh.Build();
    MERAY_CHECK(this->Built);
    if (!this->Built)
    {
      std::printf("  build error: %s\n", this->Mesh.Error().c_str());
    }
    this->Render.SetMesh(&this->Mesh);
    this->Render.SetPoints(this->Cells.Points.data());
    if (this->CellScalars.empty())
    {
      this->Render.SetScalars(this->Cells.Scalars.data(), false);
    }
    else
    {
      this->Render.SetScalars(this->CellScalars.data(), true);
    }
    this->Render.SetTransferFunction(&this->Function);
  }
};

// Reference geometry of every shape: its parametric corners (VTK's vertex order), mapped.
inline CellMesh SingleCell(int shape, const double transform[12])
{
  const int n = meray::GetShapeFaces(shape)->Points;
  CellMesh m;
  for (int k = 0; k < n; ++k)
  {
    const double* t = transform;
    double p[3];
    meray::ShapeCorner(shape, k, p);
    m.AddPoint(t[0] * p[0] + t[1] * p[1] + t[2] * p[2] + t[3],
      t[4] * p[0] + t[5] * p[1] + t[6] * p[2] + t[7],
      t[8] * p[0] + t[9] * p[1] + t[10] * p[2] + t[11], p[0] + 2 * p[1]);
  }
  m.Connectivity.resize(n);
  for (int k = 0; k < n; ++k)
  {
    m.Connectivity[k] = k;
  }
  m.Offsets.push_back(n);
  m.Shapes.push_back(static_cast<std::uint8_t>(shape));
  return m;
}

// Entry and exit parameters of the line p + t d through the box [lo, hi]; false if it misses.
inline bool BoxInterval(const double lo[3], const double hi[3], const double p[3],
  const double d[3], double& t0, double& t1)
{
  t0 = -1e300;
  t1 = 1e300;
  for (int a = 0; a < 3; ++a)
  {
    if (d[a] == 0.0)
    {
      if (p[a] < lo[a] || p[a] > hi[a])
      {
        return false;
      }
      continue;
    }
    double ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0;
}

// Length of the line p + t d inside the box [lo, hi].
inline double BoxChord(const double lo[3], const double hi[3], const double p[3], const double d[3])
{
  double t0, t1;
  return BoxInterval(lo, hi, p, d, t0, t1) ? t1 - t0 : 0.0;
}

// A rotation (row-major 3x3) from two angles.
inline void Rotation(double yaw, double pitch, double r[9])
{
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  const double m[9] = { cy, 0, sy, sy * sp, cp, -cy * sp, -sy * cp, sp, cy * cp };
  std::copy(m, m + 9, r);
}

// Sets the rotation part of a view's data-to-view transform (row-major 3x3 r).
inline void SetRotation(meray::View& view, const double r[9])
{
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      view.DataToView[4 * a + b] = r[3 * a + b];
    }
  }
}

// View-space position of data point q, computed exactly as the renderer does.
inline void ToView(const meray::View& v, const double* q, double out[3])
{
  const double* m = v.DataToView;
  out[0] = m[0] * q[0] + m[1] * q[1] + m[2] * q[2] + m[3];
  out[1] = m[4] * q[0] + m[5] * q[1] + m[6] * q[2] + m[7];
  out[2] = m[8] * q[0] + m[9] * q[1] + m[10] * q[2] + m[11];
}

// Makes `view` (a parallel view) a single pixel whose ray passes through data point `target`.
inline void AimParallelPixel(meray::View& view, const double* target)
{
  double q[3];
  ToView(view, target, q);
  view.Width = view.Height = 1;
  view.PixelOffset = 0.0;
  view.X0 = q[0];
  view.Y0 = q[1];
}

inline meray::RenderOptions Options(meray::TraversalMode mode)
{
  meray::RenderOptions o;
  o.Mode = mode;
  o.NumberOfThreads = 1;
  return o;
}
} // namespace meraytest

#endif
