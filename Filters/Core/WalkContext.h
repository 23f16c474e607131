/**
 * @file WalkContext.h
 * @brief What every ray of a frame reads: the mesh, its points in the view frame, scalars,
 * transfer function and options, behind accessors the walk inlines; and the triangles of a
 * cell as the walk crosses them (internal to the renderer).
 */
#ifndef meray_WalkContext_h
#define meray_WalkContext_h

#include "CompilerHints.h"
#include "ExactPredicates.h"
#include "Integrator.h"
#include "RenderOptions.h"
#include "TransferFunction.h"
#include "UnstructuredMesh.h"
#include "View.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace meray
{
namespace detail
{
struct FaceCache;

// Whether two views put the points at the same place in the view frame.
inline bool SameViewFrame(const View& a, const View& b)
{
  return a.Type == b.Type && std::memcmp(a.DataToView, b.DataToView, sizeof(a.DataToView)) == 0;
}

// Bit `cell` of a per-cell bit mask.
inline bool MaskBit(const std::uint64_t* mask, std::int64_t cell)
{
  return (mask[cell >> 6] >> (cell & 63)) & 1u;
}

// Whether `cell` is walked under the visible-cell mask `visible` (null: every cell is).
inline bool IsVisibleCell(const std::uint64_t* visible, std::int64_t cell)
{
  return !visible || MaskBit(visible, cell);
}

// Everything a ray needs, shared read-only by all threads of a frame (see ContextBuilder).
struct Context
{
  const UnstructuredMesh* Mesh = nullptr;
  const std::int64_t* Connectivity = nullptr;
  const std::uint8_t* PackedNeighbors = nullptr; // UnstructuredMesh::NeighborAt, inlined
  int NeighborWidth = 0, NeighborShift = 0;
  std::int32_t NeighborEscape = 0;
  std::int64_t NumberOfCells = 0;
  int KeyStride = NarrowKeyStride; // of face keys (UnstructuredMesh::GetKeyStride)
  // A point's view-frame coordinates at ViewPoints + ViewStride * id, its scalar at ScalarsF[id]
  // or ScalarsD[ScalarStride * id]: 3 and 1 in the plain arrays; ME's point records hold both,
  // 4 doubles a point, so that a scalar step reads the lines the lanes just read.
  const double* ViewPoints = nullptr;
  const float* ScalarsF = nullptr;
  const double* ScalarsD = nullptr;
  int ViewStride = 3;
  int ScalarStride = 1;
  bool CellScalars = false;
  const TransferFunction* Function = nullptr;
  IntegratorType Integrator = IntegratorType::Linear;
  double MaxOpacity = 1.0;
  FaceCache* Cache = nullptr; // ME only, where it has face records (MEData::Wire)
  // ME in a tetrahedral mesh: 8 int32 per cell, its point ids then its face neighbours (-1:
  // none), 32-byte aligned (MEData::CellRecords); null otherwise.
  const std::int32_t* CellRecords = nullptr;
  // ... and per point its view point and scalar (4 doubles, 32-byte aligned), for the
  // vectorised walk's apex loads; null otherwise.
  const double* PointRecords = nullptr;
  Projection Type = Projection::Parallel;
  bool Tetrahedral = false;     // every cell a tetrahedron: fixed strides, no shape lookups
  bool Native = false;          // native interpolation in non-tetrahedral cells
  double NativeTolerance = 0.0; // in scalar units
  int NativeMaxDepth = 0;
  const PreIntegrationTable* PreIntegration = nullptr; // PreIntegrated only
  const float* DataF = nullptr;  // the input coordinates (float or double), for exact tests that
  const double* DataD = nullptr; // the view transform's rounding must not decide (flat cells)
  const std::uint64_t* Visible = nullptr; // empty-space skipping: bit per cell, or all visible

  bool IsVisible(std::int64_t cell) const { return IsVisibleCell(this->Visible, cell); }
  /// A tetrahedron of zero volume on the input coordinates (the view transform's rounding must
  /// not decide flatness).
  bool IsFlatTetra(std::int64_t cell) const
  {
    const std::int64_t* cp = this->CellPoints(cell);
    double q[4][3];
    for (int k = 0; k < 4; ++k)
    {
      for (int i = 0; i < 3; ++i)
      {
        q[k][i] = this->DataF ? static_cast<double>(this->DataF[3 * cp[k] + i])
                              : this->DataD[3 * cp[k] + i];
      }
    }
    return Orient3DSign(q[0], q[1], q[2], q[3]) == 0;
  }

  double Scalar(std::int64_t k) const
  {
    return this->ScalarsF ? static_cast<double>(this->ScalarsF[k])
                          : this->ScalarsD[this->ScalarStride * k];
  }
  int Shape(std::int64_t cell) const
  {
    return this->Tetrahedral ? static_cast<int>(ShapeTetra) : this->Mesh->GetCellShape(cell);
  }
  const std::int64_t* CellPoints(std::int64_t cell) const
  {
    return this->Tetrahedral ? this->Connectivity + 4 * cell : this->Mesh->GetCellPoints(cell);
  }
  // A tetrahedron's four point ids: from ME's cell record where there is one (the line the walk
  // reads for the cell anyway), else CellPoints().
  const std::int64_t* TetraPoints(std::int64_t cell, std::int64_t (&scratch)[4]) const
  {
    if (!this->CellRecords)
    {
      return this->CellPoints(cell);
    }
    const std::int32_t* r = this->CellRecords + 8 * cell;
    for (int k = 0; k < 4; ++k)
    {
      scratch[k] = r[k];
    }
    return scratch;
  }
  std::int64_t NeighborBase(std::int64_t cell) const
  {
    return this->Tetrahedral ? 4 * cell : this->Mesh->GetNeighborBase(cell);
  }
  const double* ViewPoint(std::int64_t id) const
  {
    return this->ViewPoints + this->ViewStride * id;
  }
  /// Neighbour of `cell` across its local face `face`, or -1: from ME's cell record where
  /// there is one (tetrahedral meshes; the line the walk reads for the cell anyway).
  std::int64_t Neighbor(std::int64_t cell, int face) const
  {
    if (this->CellRecords)
    {
      return this->CellRecords[8 * cell + 4 + face];
    }
    return this->NeighborInSlot(this->NeighborBase(cell) + face, cell);
  }
  /// Neighbor() in a tetrahedral mesh.
  std::int64_t TetraNeighbor(std::int64_t cell, int face) const
  {
    return this->NeighborInSlot(4 * cell + face, cell);
  }
  std::int64_t NeighborInSlot(std::int64_t slot, std::int64_t cell) const
  {
    std::int32_t raw;
    std::memcpy(&raw, this->PackedNeighbors + this->NeighborWidth * slot, sizeof(raw));
    const std::int32_t delta =
      static_cast<std::int32_t>(static_cast<std::uint32_t>(raw) << this->NeighborShift) >>
      this->NeighborShift;
    if (MERAY_UNLIKELY(delta == this->NeighborEscape))
    {
      return this->Mesh->EscapedNeighbor(slot);
    }
    return delta == 0 ? -1 : cell + delta;
  }
};

// Builds a Context by naming what it is made of; what is not given keeps its default (no
// scalars, parallel rays, Linear integrator, no ME data, every cell visible). ME's data is
// wired in by its owner (MEData::Wire), the one place that knows the mode.
class ContextBuilder
{
public:
  // The mesh and its points in the view frame (3 per point).
  ContextBuilder(const UnstructuredMesh& mesh, const double* viewPoints)
  {
    Context& c = this->Ctx;
    c.Mesh = &mesh;
    c.KeyStride = mesh.GetKeyStride();
    c.Connectivity = mesh.GetConnectivity();
    c.PackedNeighbors = mesh.GetPackedNeighbors();
    c.NeighborWidth = mesh.GetPackedNeighborWidth();
    c.NeighborShift = mesh.GetPackedNeighborShift();
    c.NeighborEscape = mesh.GetPackedNeighborEscape();
    c.NumberOfCells = mesh.GetNumberOfCells();
    c.Tetrahedral = mesh.IsTetrahedral();
    c.ViewPoints = viewPoints;
  }
  // The input coordinates (one of the two null).
  ContextBuilder& InputPoints(const float* xyzF, const double* xyzD)
  {
    this->Ctx.DataF = xyzF;
    this->Ctx.DataD = xyzD;
    return *this;
  }
  ContextBuilder& Scalars(const float* valuesF, const double* valuesD, bool perCell)
  {
    this->Ctx.ScalarsF = valuesF;
    this->Ctx.ScalarsD = valuesD;
    this->Ctx.CellScalars = perCell;
    return *this;
  }
  ContextBuilder& Function(const TransferFunction* function)
  {
    this->Ctx.Function = function;
    return *this;
  }
  ContextBuilder& Rays(Projection type)
  {
    this->Ctx.Type = type;
    return *this;
  }
  // How the frame integrates. Needs Function().
  ContextBuilder& Options(const RenderOptions& options)
  {
    Context& c = this->Ctx;
    const std::vector<double>& breakpoints = c.Function->GetBreakpoints();
    const double range = breakpoints.size() > 1 ? breakpoints.back() - breakpoints.front() : 1.0;
    c.Integrator = options.Integrator;
    c.MaxOpacity = options.MaxOpacity;
    c.Native = options.Interpolation == CellInterpolation::Native;
    c.NativeTolerance = std::max(0.0, options.CellTolerance) * (range > 0.0 ? range : 1.0);
    c.NativeMaxDepth = std::max(0, std::min(8, options.CellMaxDepth));
    c.PreIntegration = options.PreIntegration;
    return *this;
  }
  // Empty-space skipping: a bit per cell, or null when every cell is walked.
  ContextBuilder& Visible(const std::uint64_t* mask)
  {
    this->Ctx.Visible = mask;
    return *this;
  }
  const Context& Build() const { return this->Ctx; }

private:
  Context Ctx;
};

// Global point ids of the triangle in slot t of `cell`, in the face's orientation, and
// the local index of a cell vertex off the face on the cell's inner side (for tetrahedra the
// opposite vertex): the sign a ray must cross the triangle with to enter the cell is the
// orientation of (triangle, that vertex). Returns false for a triangle the cell does not have.
inline bool CellTriangleIds(
  const Context& ctx, std::int64_t cell, int t, std::int64_t ids[3], int* inner = nullptr)
{
  const std::int64_t* cp = ctx.CellPoints(cell);
  const int shape = ctx.Shape(cell);
  if (shape == ShapeTetra)
  {
    const int f = t >> 1;
    ids[0] = cp[TetFaceVertices[f][0]];
    ids[1] = cp[TetFaceVertices[f][1]];
    ids[2] = cp[TetFaceVertices[f][2]];
    if (inner)
    {
      *inner = f;
    }
    return (t & 1) == 0 && f < 4;
  }
  const ShapeFaces& faces = *GetShapeFaces(shape);
  int v[3], f, part;
  if (!SlotTriangle(faces, t, f, part) || !GetCellTriangle(faces, cp, t, v))
  {
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    ids[k] = cp[v[k]];
  }
  if (!inner)
  {
    return true;
  }
  // The vertex off the face farthest from the triangle's plane (by the rounded volume; its
  // exact sign is taken by the caller): robust for warped faces of convex cells.
  const double* a = ctx.ViewPoint(ids[0]);
  const double* b = ctx.ViewPoint(ids[1]);
  const double* c = ctx.ViewPoint(ids[2]);
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double wx = c[0] - a[0], wy = c[1] - a[1], wz = c[2] - a[2];
  const double nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
  double best = -1.0;
  *inner = -1;
  for (int k = 0; k < faces.Points; ++k)
  {
    bool onFace = false;
    for (int i = 0; i < faces.Size[f]; ++i)
    {
      onFace = onFace || faces.Vertex[f][i] == k;
    }
    if (onFace)
    {
      continue;
    }
    const double* q = ctx.ViewPoint(cp[k]);
    const double d = std::fabs(nx * (q[0] - a[0]) + ny * (q[1] - a[1]) + nz * (q[2] - a[2]));
    if (d > best)
    {
      best = d;
      *inner = k;
    }
  }
  return *inner >= 0;
}

// Sign a ray crosses the triangles of a non-tetrahedral cell with when it enters the cell:
// minus the sign of the cell's volume, summed over its consistently oriented triangles (the
// sum of their edge sides is d . n, which is negative entering through an outward triangle).
// Exact (SurfaceVolumeSign): a near-flat cell's rounded sum could have either sign. On the
// view points by default; `input` decides on the input coordinates (the view transform's
// rounding must not decide flatness, as for IsFlatTetra).
inline int EnteringSign(const Context& ctx, std::int64_t cell, bool input = false)
{
  const std::int64_t* cp = ctx.CellPoints(cell);
  const ShapeFaces& faces = *GetShapeFaces(ctx.Shape(cell));
  CellTriangle triangles[MaxCellTriangles];
  const int count = GetCellTriangles(faces, cp, triangles);
  double points[MaxCellPoints][3];
  const double* corners[3 * MaxCellTriangles];
  for (int k = 0; k < faces.Points; ++k)
  {
    for (int i = 0; i < 3; ++i)
    {
      points[k][i] = !input ? ctx.ViewPoint(cp[k])[i]
        : ctx.DataF         ? static_cast<double>(ctx.DataF[3 * cp[k] + i])
                            : ctx.DataD[3 * cp[k] + i];
    }
  }
  for (int t = 0; t < count; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      corners[3 * t + k] = points[triangles[t].V[k]];
    }
  }
  double volume;
  return -SurfaceVolumeSign(points[0], corners, count, volume);
}

// A non-tetrahedral cell of zero volume on the input coordinates (all its points in a plane,
// or a cell folded so that its signed parts cancel exactly).
inline bool IsFlatCell(const Context& ctx, std::int64_t cell)
{
  return (ctx.DataF || ctx.DataD) && EnteringSign(ctx, cell, true) == 0;
}

} // namespace detail
} // namespace meray

#endif
