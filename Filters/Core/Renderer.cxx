#include "Renderer.h"

#include "Parallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

// Keeps rarely taken paths out of the hot functions, so that these stay small enough to inline.
#if defined(__GNUC__) || defined(__clang__)
#define MERAY_NOINLINE __attribute__((noinline))
#define MERAY_ALWAYS_INLINE inline __attribute__((always_inline))
#define MERAY_UNLIKELY(x) __builtin_expect(!!(x), 0)
#else
#define MERAY_NOINLINE
#define MERAY_ALWAYS_INLINE inline
#define MERAY_UNLIKELY(x) (x)
#endif

namespace meray
{
namespace
{
constexpr double Infinity = std::numeric_limits<double>::infinity();
constexpr int MaxActiveWalks = 8;
// The next two corners of a triangle's corner k, cyclically.
constexpr int Next1[3] = { 1, 2, 0 }, Next2[3] = { 2, 0, 1 };

// SampleTransferFunction, always inlined: it runs at every step of every ray.
MERAY_ALWAYS_INLINE void Sample(const TransferFunction& tf, double s, int hint, ScalarSample& out)
{
  out.S = s;
  out.Interval = tf.FindInterval(s, hint);
  tf.EvaluateOn(out.Interval, s, out.Rgb, out.Tau);
}

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A parallel ray: the line x = Ox, y = Oy travelling towards +z.
struct OrthoRay
{
  double Ox, Oy;
  double LengthScale() const { return 1.0; }
  double MinimumDepth() const { return -Infinity; }
  void Point(double t, double x[3]) const
  {
    x[0] = this->Ox;
    x[1] = this->Oy;
    x[2] = t;
  }
  RayPoint Project(const double* a) const { return OrthoRayPoint(a, this->Ox, this->Oy); }
  // Edge sides are bit-identical in both cells sharing an edge (up to their sign), however
  // the edge is directed; the exact path evaluates from the lower vertex id.
  int Side(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
    std::int64_t ia, std::int64_t ib, double& value, PredicateCounters& counters) const
  {
    return OrthoSide(pa, pb, a, b, ia, ib, this->Ox, this->Oy, value, counters);
  }
  int Side(const double* a, const double* b, std::int64_t ia, std::int64_t ib, double& value,
    PredicateCounters& counters) const
  {
    return OrthoSide(a, b, ia, ib, this->Ox, this->Oy, value, counters);
  }
};

// A perspective ray from the eye (origin) with direction (U, V, 1).
struct PerspectiveRay
{
  double U, V;
  double LengthScale() const { return std::sqrt(this->U * this->U + this->V * this->V + 1.0); }
  double MinimumDepth() const { return 0.0; }
  void Point(double t, double x[3]) const
  {
    x[0] = this->U * t;
    x[1] = this->V * t;
    x[2] = t;
  }
  RayPoint Project(const double* a) const { return PerspectiveRayPoint(a, this->U, this->V); }
  int Side(const RayPoint& pa, const RayPoint& pb, const double* a, const double* b,
    std::int64_t ia, std::int64_t ib, double& value, PredicateCounters& counters) const
  {
    return PerspectiveSide(pa, pb, a, b, ia, ib, this->U, this->V, value, counters);
  }
  int Side(const double* a, const double* b, std::int64_t ia, std::int64_t ib, double& value,
    PredicateCounters& counters) const
  {
    return PerspectiveSide(a, b, ia, ib, this->U, this->V, value, counters);
  }
};

// Depth slopes of a face, relative to its lowest-id vertex (the anchor). Parallel:
// t = t_a + G . (x - x_a, y - y_a). Perspective: 1/t is affine in (u, v) = (x/z, y/z) with the
// same layout. Doubles, so ME walks are as exact as EME walks; the scalar at the exit comes from
// the barycentric weights the edge tests produce anyway, in both modes.
struct FaceRecord
{
  double G[2];
};

enum FaceState : std::uint8_t
{
  FaceReady = 0,
  FaceDegenerate = 1 // parallel to the rays or behind the eye: use barycentric weights
};
} // namespace

// ---------------------------------------------------------------------------------------------
// ME face cache: a triangle is numbered by its owner (the lower id of its two cells, or its
// only cell), through a prefix count of owned triangles (a quad owns two): an int64 per block
// of cells plus a byte per cell within its block. Records live in chunks allocated the first
// time a triangle of the chunk is needed, each component an atomic double: NaN = not
// computed, +inf in G[0] = degenerate (use the barycentric weights), finite = ready. A record
// depends only on the view and the face, so threads that compute the same one write the same
// values: a reader that sees a NaN in either component computes it (again); any non-NaN value
// it sees is the right one. No per-triangle state byte, no locks.
struct Renderer::FaceCache
{
  static constexpr std::int64_t ChunkSize = 1024;
  using Component = std::atomic<double>;

  const UnstructuredMesh* Mesh = nullptr;
  int BlockShift = 6;                    // 64 cells per block for tetrahedra, 16 otherwise:
  std::vector<std::int64_t> BlockBase;   // owned triangles before the block
  std::vector<std::uint8_t> BlockOffset; // ... and before the cell within its block (< 256)
  std::int64_t NumberOfFaces = 0;
  std::unique_ptr<std::atomic<Component*>[]> Chunks; // 2 * ChunkSize components each
  std::int64_t NumberOfChunks = 0;
  std::atomic<std::int64_t> AllocatedChunks{ 0 };
  View RecordsView; // the view the stored records were computed for

  ~FaceCache() { this->FreeChunks(); }

  bool Owns(std::int64_t cell, int face) const
  {
    const std::int32_t n = this->Mesh->GetNeighbor(cell, face);
    return n < 0 || n > cell;
  }

  // Triangles of the faces of `cell` before `face` that the cell owns.
  std::int64_t OwnedBefore(std::int64_t cell, int face) const
  {
    const ShapeFaces& faces = *GetShapeFaces(this->Mesh->GetCellShape(cell));
    std::int64_t count = 0;
    for (int f = 0; f < face; ++f)
    {
      count += this->Owns(cell, f) ? (faces.Size[f] == 4 ? 2 : 1) : 0;
    }
    return count;
  }

  std::int64_t FaceBase(std::int64_t cell) const
  {
    return this->BlockBase[cell >> this->BlockShift] + this->BlockOffset[cell];
  }

  void Build(const UnstructuredMesh* mesh)
  {
    this->Mesh = mesh;
    const std::int64_t nCells = mesh->GetNumberOfCells();
    // At most 4 triangles per tetrahedron, 12 per other cell: 63 * 4 and 15 * 12 fit a byte.
    this->BlockShift = mesh->IsTetrahedral() ? 6 : 4;
    this->BlockBase.assign(((nCells - 1) >> this->BlockShift) + 1, 0);
    this->BlockOffset.resize(nCells);
    std::int64_t count = 0;
    for (std::int64_t c = 0; c < nCells; ++c)
    {
      if ((c & ((std::int64_t(1) << this->BlockShift) - 1)) == 0)
      {
        this->BlockBase[c >> this->BlockShift] = count;
      }
      this->BlockOffset[c] =
        static_cast<std::uint8_t>(count - this->BlockBase[c >> this->BlockShift]);
      count += this->OwnedBefore(c, GetShapeFaces(mesh->GetCellShape(c))->Faces);
    }
    this->NumberOfFaces = count;
    this->NumberOfChunks = (count + ChunkSize - 1) / ChunkSize;
    this->Chunks.reset(new std::atomic<Component*>[this->NumberOfChunks]);
    for (std::int64_t k = 0; k < this->NumberOfChunks; ++k)
    {
      this->Chunks[k].store(nullptr, std::memory_order_relaxed);
    }
  }

  void FreeChunks()
  {
    for (std::int64_t k = 0; k < this->NumberOfChunks; ++k)
    {
      delete[] this->Chunks[k].exchange(nullptr);
    }
    this->AllocatedChunks = 0;
  }

  void Clear() { this->FreeChunks(); }

  // The slot of triangle `half` of face `face` of `cell`. Halves are numbered independently of
  // the face's orientation (CellShapes.h), so both cells of a quad name its triangles alike.
  std::int64_t Slot(std::int64_t cell, int face, int half) const
  {
    std::int64_t owner = cell;
    int ownerFace = face;
    const std::int32_t n = this->Mesh->GetNeighbor(cell, face);
    if (n >= 0 && n < cell)
    {
      owner = n;
      ownerFace = this->Mesh->FindSharedFace(cell, n);
    }
    return this->FaceBase(owner) + this->OwnedBefore(owner, ownerFace) + half;
  }

  // The record's two components, or nullptr while its chunk does not exist.
  Component* Find(std::int64_t slot) const
  {
    Component* chunk = this->Chunks[slot / ChunkSize].load(std::memory_order_acquire);
    return chunk ? chunk + 2 * (slot % ChunkSize) : nullptr;
  }

  // The record's components, allocating its chunk (all NaN) if needed.
  Component* Record(std::int64_t slot)
  {
    std::atomic<Component*>& chunk = this->Chunks[slot / ChunkSize];
    Component* records = chunk.load(std::memory_order_acquire);
    if (records == nullptr)
    {
      auto* fresh = new Component[2 * ChunkSize];
      for (std::int64_t k = 0; k < 2 * ChunkSize; ++k)
      {
        fresh[k].store(std::numeric_limits<double>::quiet_NaN(), std::memory_order_relaxed);
      }
      if (chunk.compare_exchange_strong(records, fresh, std::memory_order_acq_rel))
      {
        records = fresh;
        ++this->AllocatedChunks;
      }
      else
      {
        delete[] fresh; // another thread allocated it first; `records` now holds its chunk
      }
    }
    return records + 2 * (slot % ChunkSize);
  }

  static void Store(Component* record, FaceState state, const FaceRecord& values)
  {
    const bool ready = state == FaceReady;
    record[1].store(ready ? values.G[1] : 0.0, std::memory_order_relaxed);
    record[0].store(ready ? values.G[0] : Infinity, std::memory_order_relaxed);
  }

  // Records computed (ready or degenerate), and those ready.
  void Count(std::int64_t& touched, std::int64_t& ready) const
  {
    touched = ready = 0;
    for (std::int64_t slot = 0; slot < this->NumberOfFaces; ++slot)
    {
      const Component* record = this->Find(slot);
      if (record)
      {
        const double g0 = record[0].load(std::memory_order_relaxed);
        const double g1 = record[1].load(std::memory_order_relaxed);
        touched += (g0 == g0 && g1 == g1) ? 1 : 0;
        ready += (std::isfinite(g0) && g1 == g1) ? 1 : 0;
      }
    }
  }

  std::size_t Bytes() const
  {
    return this->BlockBase.capacity() * sizeof(std::int64_t) + this->BlockOffset.capacity() +
      static_cast<std::size_t>(this->NumberOfChunks) * sizeof(void*) +
      static_cast<std::size_t>(this->AllocatedChunks.load()) * 2 * ChunkSize * sizeof(Component);
  }
};

// ---------------------------------------------------------------------------------------------
namespace
{
// 16 bytes: face keys fit 32 bits (UnstructuredMesh caps the cell count), pixel indices 16 bits.
struct FrontFace
{
  std::int32_t CellFace;
  std::uint16_t I0, I1, J0, J1; // inclusive pixel bounds
  std::int8_t Omega;            // sign a ray must cross the face with to enter the cell
};

// A ray's crossing of a boundary triangle into the mesh. Kept small (32 bytes): the walk
// recomputes the triangle's three edge sides when it starts from it (the same canonical
// evaluations, so the same values).
struct Entry
{
  std::int32_t Pixel;
  std::int32_t Sigma;
  double T, S;
  std::int64_t CellFace; // cell * KeyStride + triangle
};

// Bit `cell` of a per-cell bit mask.
inline bool MaskBit(const std::uint64_t* mask, std::int64_t cell)
{
  return (mask[cell >> 6] >> (cell & 63)) & 1u;
}

// Everything a ray needs, shared read-only by all threads of a frame.
struct Context
{
  const UnstructuredMesh* Mesh;
  const std::int64_t* Connectivity;
  const std::uint8_t* PackedNeighbors; // UnstructuredMesh::NeighborAt, inlined
  int NeighborWidth, NeighborShift;
  std::int32_t NeighborEscape;
  std::int64_t NumberOfCells;
  const double* ViewPoints;
  const float* ScalarsF;
  const double* ScalarsD;
  bool CellScalars;
  const TransferFunction* Function;
  IntegratorType Integrator;
  double MaxOpacity;
  Renderer::FaceCache* Cache; // ME only
  Projection Type;
  bool Tetrahedral;       // every cell a tetrahedron: fixed strides, no shape lookups
  bool Native;            // native interpolation in non-tetrahedral cells
  double NativeTolerance; // in scalar units
  int NativeMaxDepth;
  const PreIntegrationTable* PreIntegration; // PreIntegrated only
  const float* DataF;  // the input coordinates (float or double), for exact tests that the
  const double* DataD; // view transform's rounding must not decide (flat cells)
  const std::uint64_t* Visible = nullptr; // empty-space skipping: bit per cell, or all visible

  bool IsVisible(std::int64_t cell) const { return !this->Visible || MaskBit(this->Visible, cell); }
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
    return this->ScalarsF ? static_cast<double>(this->ScalarsF[k]) : this->ScalarsD[k];
  }
  int Shape(std::int64_t cell) const
  {
    return this->Tetrahedral ? static_cast<int>(ShapeTetra) : this->Mesh->GetCellShape(cell);
  }
  const std::int64_t* CellPoints(std::int64_t cell) const
  {
    return this->Tetrahedral ? this->Connectivity + 4 * cell : this->Mesh->GetCellPoints(cell);
  }
  std::int64_t NeighborBase(std::int64_t cell) const
  {
    return this->Tetrahedral ? 4 * cell : this->Mesh->GetNeighborBase(cell);
  }
  const double* ViewPoint(std::int64_t id) const { return this->ViewPoints + 3 * id; }
  /// Neighbour of `cell` across its local face `face`, or -1.
  std::int64_t Neighbor(std::int64_t cell, int face) const
  {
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

Context MakeContext(const UnstructuredMesh* mesh, const double* viewPoints, const float* scalarsF,
  const double* scalarsD, bool cellScalars, const TransferFunction* function,
  const RenderOptions& options, Renderer::FaceCache* cache, Projection type, const float* dataF,
  const double* dataD)
{
  const std::vector<double>& breakpoints = function->GetBreakpoints();
  const double range = breakpoints.size() > 1 ? breakpoints.back() - breakpoints.front() : 1.0;
  return Context{ mesh, mesh->GetConnectivity(), mesh->GetPackedNeighbors(),
    mesh->GetPackedNeighborWidth(), mesh->GetPackedNeighborShift(), mesh->GetPackedNeighborEscape(),
    mesh->GetNumberOfCells(), viewPoints, scalarsF, scalarsD, cellScalars, function,
    options.Integrator, options.MaxOpacity, options.Mode == TraversalMode::ME ? cache : nullptr,
    type, mesh->IsTetrahedral(), options.Interpolation == CellInterpolation::Native,
    std::max(0.0, options.CellTolerance) * (range > 0.0 ? range : 1.0),
    std::max(0, std::min(8, options.CellMaxDepth)), options.PreIntegration, dataF, dataD, nullptr };
}

// Global point ids of triangle t (2 * face + half) of `cell`, in the face's orientation, and
// the local index of a cell vertex off the face on the cell's inner side (for tetrahedra the
// opposite vertex): the sign a ray must cross the triangle with to enter the cell is the
// orientation of (triangle, that vertex). Returns false for a triangle the cell does not have.
bool CellTriangleIds(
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
  int v[3];
  if (!GetCellTriangle(faces, cp, t, v))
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
  const int f = t >> 1;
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

// Computes the record of the face with vertex ids `ids` (any order) for the current view.
FaceState ComputeFaceRecord(const Context& ctx, const std::int64_t ids[3], FaceRecord& record)
{
  std::int64_t v[3] = { ids[0], ids[1], ids[2] };
  std::sort(v, v + 3);
  double x[3], y[3], z[3];
  for (int k = 0; k < 3; ++k)
  {
    const double* p = ctx.ViewPoints + 3 * v[k];
    if (ctx.Type == Projection::Parallel)
    {
      x[k] = p[0];
      y[k] = p[1];
      z[k] = p[2];
    }
    else
    {
      if (!(p[2] > 0.0))
      {
        return FaceDegenerate;
      }
      x[k] = p[0] / p[2];
      y[k] = p[1] / p[2];
      z[k] = 1.0 / p[2];
    }
  }
  const double e1x = x[1] - x[0], e1y = y[1] - y[0], e2x = x[2] - x[0], e2y = y[2] - y[0];
  const double det = e1x * e2y - e1y * e2x;
  // Nearly edge-on faces (needles, slivers): the slopes' relative error is about eps times
  // |e1x e2y| + |e1y e2x| over |det|; beyond 1e3 x eps the depths come from the barycentric
  // weights instead (TestRobustness: a 1e-10-wide column was 3.9e-8 too long in ME; at 1e6 a
  // perspective face of condition ~1e4 was still 1e-5 off, TestRobustnessCells test05).
  if (!(std::fabs(det) * 1e3 > std::fabs(e1x * e2y) + std::fabs(e1y * e2x)))
  {
    return FaceDegenerate;
  }
  if (ctx.Type == Projection::Perspective)
  {
    // The projected coordinates carry a rounding each (eps |x|), which the differences above
    // do not show: a face whose plane passes through the eye projects onto a line, its edge
    // vectors' cross components are rounding noise, and the test above may pass on noise alone
    // (TestRobustness test15: ME 1.91 instead of 1.26 for a ray through such a face). The
    // slopes' relative error is about eps times `noise` over |det|, and 1/t = z_anchor + G . d
    // inherits it on its variation across the face, at most z_max - z_min against 1/t >= z_min:
    // the record is used while that keeps depths within ~1e-10 (relative).
    const double ex1 = std::fabs(x[0]) + std::fabs(x[1]), ey1 = std::fabs(y[0]) + std::fabs(y[1]);
    const double ex2 = std::fabs(x[0]) + std::fabs(x[2]), ey2 = std::fabs(y[0]) + std::fabs(y[2]);
    const double noise =
      ex1 * std::fabs(e2y) + std::fabs(e1x) * ey2 + ey1 * std::fabs(e2x) + std::fabs(e1y) * ex2;
    const double zMin = std::min(z[0], std::min(z[1], z[2]));
    const double zMax = std::max(z[0], std::max(z[1], z[2]));
    if (!(std::fabs(det) * 1e6 * zMin >= noise * (zMax - zMin)))
    {
      return FaceDegenerate;
    }
  }
  const double e1z = z[1] - z[0], e2z = z[2] - z[0];
  const double g0 = (e1z * e2y - e1y * e2z) / det, g1 = (e1x * e2z - e2x * e1z) / det;
  if (!std::isfinite(g0) || !std::isfinite(g1))
  {
    return FaceDegenerate;
  }
  record.G[0] = g0;
  record.G[1] = g1;
  return FaceReady;
}

// Sign a ray crosses the triangles of a non-tetrahedral cell with when it enters the cell:
// minus the sign of the cell's volume, summed over its consistently oriented triangles (the
// sum of their edge sides is d . n, which is negative entering through an outward triangle).
int EnteringSign(const Context& ctx, std::int64_t cell)
{
  const std::int64_t* cp = ctx.CellPoints(cell);
  const ShapeFaces& faces = *GetShapeFaces(ctx.Shape(cell));
  CellTriangle triangles[MaxCellTriangles];
  const int count = GetCellTriangles(faces, cp, triangles);
  const double* o = ctx.ViewPoint(cp[0]);
  double volume = 0.0;
  for (int t = 0; t < count; ++t)
  {
    const double* a = ctx.ViewPoint(cp[triangles[t].V[0]]);
    const double* b = ctx.ViewPoint(cp[triangles[t].V[1]]);
    const double* c = ctx.ViewPoint(cp[triangles[t].V[2]]);
    const double ax = a[0] - o[0], ay = a[1] - o[1], az = a[2] - o[2];
    const double bx = b[0] - o[0], by = b[1] - o[1], bz = b[2] - o[2];
    const double cx = c[0] - o[0], cy = c[1] - o[1], cz = c[2] - o[2];
    volume += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
  }
  return volume > 0.0 ? -1 : (volume < 0.0 ? 1 : 0);
}

template <class Ray>
class RayWalker
{
public:
  struct Walk
  {
    std::int64_t Cell;
    std::int64_t Ids[3];
    double Values[3];
    int Sigma;
    double T0, S0, T1, S1;
    double TMax; // deepest vertex of the cell: exits never go beyond it
    std::int32_t Next;
    std::int64_t NextIds[3];
    double NextValues[3];
    int NextSigma;        // crossing sign of NextIds (differs from Sigma only after non-tetrahedra)
    int ExitFace;         // local index of the exit face in Cell
    int ExitHalf;         // which triangle of a quadrilateral exit face
    ScalarSample Sample0; // transfer function at the current position
    double R[3];          // native interpolation: parametric point at T0, if RValid
    bool RValid;
    double R1[3]; // native interpolation: estimate of the exit's parametric point
    // Tetrahedra: the ray frame coordinates of Ids (and NextIds), if PValid (NextPValid), so
    // that each step projects only the apex.
    RayPoint P[3], NextP[3];
    bool PValid, NextPValid;
  };

  static void SortedIds(const std::int64_t in[3], std::int64_t out[3])
  {
    out[0] = in[0];
    out[1] = in[1];
    out[2] = in[2];
    if (out[0] > out[1])
    {
      std::swap(out[0], out[1]);
    }
    if (out[1] > out[2])
    {
      std::swap(out[1], out[2]);
    }
    if (out[0] > out[1])
    {
      std::swap(out[0], out[1]);
    }
  }

  // Non-tetrahedral meshes: the ray's last triangles crossed (sorted ids and the cell they
  // were crossed into or out of, a ring), over all its walks. A line crosses a triangle at
  // most once, so when a warped cell offers several exits at one depth (the ray through a
  // vertex where a quad folds), or the ray leaves a cell through a fold of its boundary and
  // re-enters it at once, those it already crossed are not candidates. Keyed by cell too:
  // unconnected parts sharing point ids each have their own crossing of such a triangle.
  static constexpr int CrossedRing = 16;
  void RecordCrossing(const std::int64_t ids[3], std::int64_t cell)
  {
    std::int64_t* record = this->Crossed[this->CrossedCount % CrossedRing];
    SortedIds(ids, record);
    record[3] = cell;
    ++this->CrossedCount;
  }
  // An exit from `from` into `to` (-1: out of the mesh): crossed for both cells.
  void RecordExit(const std::int64_t ids[3], std::int64_t from, std::int64_t to)
  {
    this->RecordCrossing(ids, from);
    if (to >= 0)
    {
      this->RecordCrossing(ids, to);
    }
  }

  bool WasCrossed(const std::int64_t ids[3], std::int64_t cell) const
  {
    std::int64_t key[3];
    SortedIds(ids, key);
    const int n = std::min(this->CrossedCount, CrossedRing);
    for (int k = 0; k < n; ++k)
    {
      if (this->Crossed[k][3] == cell && std::equal(key, key + 3, this->Crossed[k]))
      {
        return true;
      }
    }
    return false;
  }

  RayWalker(const Context& ctx, const Ray& ray, PredicateCounters& counters, FrameStatistics& stats,
    std::vector<RaySegment>* trace)
    : Ctx(ctx)
    , R(ray)
    , Counters(counters)
    , Stats(stats)
    , Trace(trace)
  {
  }

  // Walks the ray from its sorted entries; returns false if a walk was lost.
  // `eyeCells`: with a perspective eye inside the mesh, the cells holding it (one, or several
  // when it lies exactly on a face, edge or vertex); every ray then starts at t = 0.
  bool Run(const Entry* entries, int count, double tLimit, RayAccumulator& acc, double& length,
    const std::vector<std::int64_t>* eyeCells = nullptr)
  {
    length = 0.0;
    const double scale = this->R.LengthScale();
    // A walk visits each cell at most once per entry; anything longer is a stuck walk.
    std::int64_t budget = 4 * this->Ctx.NumberOfCells + 64;
    Walk walks[MaxActiveWalks];
    int active = 0;
    int next = 0;
    bool ok = true;
    if (eyeCells && !eyeCells->empty())
    {
      // Per group of face-connected eye cells (one per part of the mesh holding the eye, -1
      // between groups) the perturbed ray passes through one of them (any, on a shared face
      // or vertex); the eye on a part's boundary, looking out: that part starts at entries.
      bool started = false;
      for (std::size_t k = 0; k <= eyeCells->size(); ++k)
      {
        if (k == eyeCells->size() || (*eyeCells)[k] < 0)
        {
          active += started ? 1 : 0;
          started = false;
          continue;
        }
        if (!started && active < MaxActiveWalks)
        {
          started = this->StartInside((*eyeCells)[k], walks[active]);
        }
      }
    }
    while (acc.Alpha < this->Ctx.MaxOpacity)
    {
      if (--budget < 0)
      {
        ok = false;
        break;
      }
      if (active == 0)
      {
        if (next == count || entries[next].T >= tLimit)
        {
          break;
        }
        if (next > 0)
        {
          ++this->Stats.Reentries;
        }
        if (!this->Start(entries[next++], walks[active]))
        {
          ok = false;
          break;
        }
        ++active;
        continue;
      }
      const double tEntry = next < count ? entries[next].T : Infinity;
      if (active == 1 && tEntry >= walks[0].T1)
      {
        // The common case: one walk, nothing in between. Integrate the whole cell.
        Walk& w = walks[0];
        if (w.T1 >= tLimit)
        {
          this->Integrate(w, tLimit, scale, acc, length);
          break;
        }
        if (this->Ctx.Tetrahedral && !this->Ctx.CellScalars && !this->Trace)
        {
          active = this->RunTetra(w, tEntry, tLimit, scale, acc, length, budget, ok) ? 1 : 0;
        }
        else
        {
          this->Integrate(w, w.T1, scale, acc, length);
          active = this->Step(w, ok) ? 1 : 0;
        }
        if (!ok)
        {
          break;
        }
        continue;
      }
      // Several walks (or an entry before the exit): advance all to the next event.
      double tEvent = std::min(tEntry, tLimit);
      for (int k = 0; k < active; ++k)
      {
        tEvent = std::min(tEvent, walks[k].T1);
      }
      if (active == 1)
      {
        this->Integrate(walks[0], tEvent, scale, acc, length);
      }
      else
      {
        this->IntegrateOverlap(walks, active, tEvent, scale, acc, length);
      }
      if (tEvent >= tLimit)
      {
        break;
      }
      for (int k = active - 1; k >= 0; --k)
      {
        if (walks[k].T1 <= tEvent && !this->Step(walks[k], ok))
        {
          walks[k] = walks[--active];
        }
      }
      if (!ok)
      {
        break;
      }
      if (next < count && entries[next].T <= tEvent)
      {
        ++this->Stats.Overlaps;
        if (active == MaxActiveWalks)
        {
          ok = false; // more overlapping parts than walks: report the ray, do not hide it
          break;
        }
        if (!this->Start(entries[next++], walks[active]))
        {
          ok = false;
          break;
        }
        ++active;
      }
    }
    if (!ok)
    {
      ++this->Stats.LostRays;
    }
    return ok;
  }

  // Run's common case in a tetrahedral mesh with point scalars (no trace): one walk and no
  // entry before its exit. Integrates each cell and steps on for as long as that holds, with
  // the walk's state in locals (they alias nothing, so they stay in registers) and the entry
  // updated in place: the exit face (X_k, X_k+1, P) is the entry with P in the slot of X_k+2,
  // a rotation of the same oriented triangle, so the crossing sign and the two kept edges'
  // sides stay where they are. Returns at the first loop head where the common case does not
  // hold, with what Run's loop reads written back (cell, depths, scalars, sample, next cell and
  // its entry in Next*; not Ids / Values / P / Sigma, the current cell's entry, which only the
  // next FindExit would read, and Step replaces from Next*): false when the walk left the
  // visible cells (with ok = false: lost). Decrements the budget for every loop head it passes.
  bool RunTetra(Walk& w, double tEntry, double tLimit, double scale, RayAccumulator& acc,
    double& length, std::int64_t& budget, bool& ok)
  {
    const TransferFunction& tf = *this->Ctx.Function;
    const IntegratorType integrator = this->Ctx.Integrator;
    const PreIntegrationTable* table = this->Ctx.PreIntegration;
    const bool preIntegrated = integrator == IntegratorType::PreIntegrated && table;
    const double maxOpacity = this->Ctx.MaxOpacity;
    const std::uint64_t* visible = this->Ctx.Visible;
    const std::int64_t* connectivity = this->Ctx.Connectivity;
    // The current cell's exit, the next cell's entry, the transfer function where the ray is.
    std::int64_t cell = w.Cell, next = w.Next;
    double t0 = w.T0, s0 = w.S0, t1 = w.T1, s1 = w.S1, tMax = w.TMax;
    int face = w.ExitFace;
    std::int64_t ids[3] = { w.NextIds[0], w.NextIds[1], w.NextIds[2] };
    double values[3] = { w.NextValues[0], w.NextValues[1], w.NextValues[2] };
    RayPoint points[3];
    for (int k = 0; k < 3; ++k)
    {
      points[k] = w.NextPValid ? w.NextP[k] : this->R.Project(this->Ctx.ViewPoints + 3 * ids[k]);
    }
    const int sigma = w.NextSigma;
    ScalarSample sample = w.Sample0;
    RayAccumulator accumulated = acc;
    double walked = length;
    std::uint64_t steps = 0;
    bool inside = true;
    for (;;)
    {
      // Integrate(w, w.T1, ...) for a tetrahedron: the scalar is linear up to the exit.
      if (t1 > t0)
      {
        ScalarSample end;
        Sample(tf, s1, sample.Interval, end);
        const double segment = (t1 - t0) * scale;
        if (preIntegrated && sample.Interval == end.Interval)
        {
          // IntegrateSamples' first case, without its dispatch.
          double color[3], alpha;
          IntegratePreIntegratedPiece(
            *table, segment, sample.Rgb, sample.Tau, end.Rgb, end.Tau, color, alpha);
          Composite(accumulated, color, alpha);
        }
        else
        {
          IntegrateSamples(integrator, tf, sample, end, segment, accumulated, table);
        }
        sample = end;
        walked += segment;
      }
      else if (sample.S != s1)
      {
        Sample(tf, s1, sample.Interval, sample); // a zero-length cell: see Integrate
      }
      // Step(w, ok).
      ++steps;
      if (next < 0 || (visible && !MaskBit(visible, next)))
      {
        inside = false;
        break;
      }
      cell = next;
      t0 = t1;
      s0 = s1;
      TetraExit exit;
      if (!this->ChooseTetraExit(connectivity + 4 * cell, ids, points, sigma, exit))
      {
        ok = false;
        inside = false;
        break;
      }
      const int k = exit.K, k1 = Next1[k], k2 = Next2[k];
      face = exit.Face;
      next = this->Ctx.TetraNeighbor(cell, face);
      const double la = std::max(0.0, sigma * exit.SideK1);
      const double lb = std::max(0.0, -sigma * exit.SideK);
      const double lc = std::max(0.0, sigma * values[k]);
      this->TetraExitPoint(
        cell, face, ids[k], ids[k1], exit.Apex, ids[k2], la, lb, lc, t0, s0, t1, s1, tMax);
      ids[k2] = exit.Apex;
      values[k1] = exit.SideK1;
      values[k2] = -exit.SideK;
      points[k2] = exit.ApexPoint;
      // Run's loop head: leave whatever is not the common case to it.
      if (!(accumulated.Alpha < maxOpacity) || budget < 1 || tEntry < t1 || t1 >= tLimit)
      {
        break;
      }
      --budget;
    }
    this->Stats.Steps += steps;
    acc = accumulated;
    length = walked;
    w.Sample0 = sample;
    if (inside)
    {
      w.Cell = cell;
      w.T0 = t0;
      w.S0 = s0;
      w.T1 = t1;
      w.S1 = s1;
      w.TMax = tMax;
      w.Next = next;
      w.ExitFace = face;
      w.ExitHalf = 0;
      w.RValid = false;
      std::copy(ids, ids + 3, w.NextIds);
      std::copy(values, values + 3, w.NextValues);
      std::copy(points, points + 3, w.NextP);
      w.NextPValid = true;
      w.NextSigma = sigma;
    }
    return inside;
  }

  bool Start(const Entry& e, Walk& w)
  {
    w.Cell = e.CellFace / KeyStride;
    const int t = static_cast<int>(e.CellFace % KeyStride);
    if (!CellTriangleIds(this->Ctx, w.Cell, t, w.Ids))
    {
      return false;
    }
    const double* vp = this->Ctx.ViewPoints;
    for (int k = 0; k < 3; ++k)
    {
      w.P[k] = this->R.Project(vp + 3 * w.Ids[k]);
    }
    w.PValid = true;
    for (int k = 0; k < 3; ++k)
    {
      const int k1 = (k + 1) % 3;
      const std::int64_t a = w.Ids[k], b = w.Ids[k1];
      this->R.Side(w.P[k], w.P[k1], vp + 3 * a, vp + 3 * b, a, b, w.Values[k], this->Counters);
    }
    w.Sigma = e.Sigma;
    w.T0 = e.T;
    w.S0 = e.S;
    w.RValid = false;
    if (!this->Ctx.Tetrahedral)
    {
      this->RecordCrossing(w.Ids, w.Cell);
    }
    w.Sample0.Interval = -1;
    if (!this->Ctx.CellScalars)
    {
      SampleTransferFunction(*this->Ctx.Function, w.S0, -1, w.Sample0);
    }
    return this->FindExit(w);
  }

  // Starts a walk at the eye (the origin of the perspective frame) inside `cell`. The line of
  // the ray crosses two triangles of the cell: the one it enters through going forward (its
  // crossing sign equals the cell's orientation seen from that triangle, exactly as for
  // boundary entry faces) is taken as the entry, and FindExit chooses the exit with the same
  // predicates as every other step. Depths are not compared: with the eye on a vertex both
  // crossings are at t = 0.
  bool StartInside(std::int64_t cell, Walk& w)
  {
    const std::int64_t* cp = this->Ctx.CellPoints(cell);
    const int shape = this->Ctx.Shape(cell);
    const ShapeFaces& faces = *GetShapeFaces(shape);
    const double* vp = this->Ctx.ViewPoints;
    bool found = false;
    // Other cells may be non-convex: the entry is the entering crossing behind the eye (or at
    // it) nearest to it; the line's crossings alternate, so it exists when the eye is inside.
    const int entering = shape == ShapeTetra ? 0 : EnteringSign(this->Ctx, cell);
    double nearest = -Infinity;
    for (int t = 0; t < 2 * faces.Faces && (!found || shape != ShapeTetra); ++t)
    {
      std::int64_t ids[3];
      int inner;
      if (!CellTriangleIds(this->Ctx, cell, t, ids, shape == ShapeTetra ? &inner : nullptr))
      {
        continue;
      }
      int s[3];
      double values[3];
      for (int k = 0; k < 3; ++k)
      {
        const std::int64_t a = ids[k], b = ids[(k + 1) % 3];
        s[k] = this->R.Side(vp + 3 * a, vp + 3 * b, a, b, values[k], this->Counters);
      }
      if (s[0] != s[1] || s[1] != s[2])
      {
        continue;
      }
      if (shape != ShapeTetra)
      {
        // Behind the eye: the crossing's depth det(a, b, c) / (d . n) is not positive.
        double det;
        const int detSign = Det3Sign(vp + 3 * ids[0], vp + 3 * ids[1], vp + 3 * ids[2], det);
        const double sum = values[0] + values[1] + values[2];
        const double depth = sum != 0.0 ? det / sum : 0.0;
        if (s[0] != entering || (detSign == s[0] && detSign != 0) || (found && !(depth > nearest)))
        {
          continue;
        }
        nearest = depth;
      }
      else
      {
        const int omega =
          Orient3DSign(vp + 3 * ids[0], vp + 3 * ids[1], vp + 3 * ids[2], vp + 3 * cp[inner]);
        if (omega == 0 || s[0] != omega)
        {
          continue;
        }
      }
      found = true;
      std::copy(ids, ids + 3, w.Ids);
      std::copy(values, values + 3, w.Values);
      w.Sigma = s[0];
    }
    if (!found)
    {
      return false;
    }
    w.Cell = cell;
    w.T0 = 0.0;
    w.S0 = 0.0;
    w.RValid = false;
    w.PValid = false;
    if (!this->Ctx.Tetrahedral)
    {
      this->RecordCrossing(w.Ids, w.Cell);
    }
    w.Sample0.Interval = -1;
    if (!this->Ctx.CellScalars)
    {
      // The scalar at the eye, by the cell's own interpolation (barycentric for tetrahedra).
      const double origin[3] = { 0.0, 0.0, 0.0 };
      const double* points[MaxCellPoints];
      for (int k = 0; k < faces.Points; ++k)
      {
        points[k] = vp + 3 * cp[k];
      }
      double r[3], weights[MaxCellPoints];
      ShapeCenter(shape, r);
      if (!InverseMap(shape, points, faces.Points, origin, r))
      {
        ++this->Stats.InverseMapFailures;
      }
      ShapeFunctions(shape, r, weights, nullptr);
      for (int k = 0; k < faces.Points; ++k)
      {
        w.S0 += weights[k] * this->Ctx.Scalar(cp[k]);
      }
      SampleTransferFunction(*this->Ctx.Function, w.S0, -1, w.Sample0);
    }
    return this->FindExit(w);
  }

  // Moves the walk into its next cell; false when it leaves the mesh (or, with ok = false,
  // when it is lost).
  bool Step(Walk& w, bool& ok)
  {
    ++this->Stats.Steps;
    // Leaving the mesh, or its visible cells: the ray goes on at its next entry.
    if (w.Next < 0 || !this->Ctx.IsVisible(w.Next))
    {
      return false;
    }
    w.Cell = w.Next;
    std::copy(w.NextIds, w.NextIds + 3, w.Ids);
    std::copy(w.NextValues, w.NextValues + 3, w.Values);
    w.Sigma = w.NextSigma;
    w.T0 = w.T1;
    w.S0 = w.S1;
    w.RValid = false;
    w.PValid = w.NextPValid;
    if (w.PValid)
    {
      std::copy(w.NextP, w.NextP + 3, w.P);
    }
    if (!this->FindExit(w))
    {
      ok = false;
      return false;
    }
    return true;
  }

  // Integrates walk w from its current depth to `until` (<= its exit) and moves it there.
  void Integrate(Walk& w, double until, double scale, RayAccumulator& acc, double& length)
  {
    if (!(until > w.T0))
    {
      if (until >= w.T1 && !this->Ctx.CellScalars && w.Sample0.S != w.S1)
      {
        // A cell of zero length along the ray (flat, or crossed at a vertex or an edge) adds
        // nothing, but the scalar jumps across it to its exit's: the next cell starts there.
        Sample(*this->Ctx.Function, w.S1, w.Sample0.Interval, w.Sample0);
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
    double sEnd;
    ScalarSample end;
    if (this->Ctx.CellScalars)
    {
      const double cellScalar = this->Ctx.Scalar(w.Cell);
      if (w.Sample0.Interval < 0 || w.Sample0.S != cellScalar)
      {
        Sample(tf, cellScalar, w.Sample0.Interval, w.Sample0);
      }
      sEnd = cellScalar;
      end = w.Sample0;
    }
    else
    {
      if (until >= w.T1 || !(w.T1 > w.T0))
      {
        sEnd = w.S1;
      }
      else
      {
        sEnd = w.S0 + (w.S1 - w.S0) * ((until - w.T0) / (w.T1 - w.T0));
      }
      Sample(tf, sEnd, w.Sample0.Interval, end);
    }
    const double sBegin = w.Sample0.S;
    const double segment = (until - w.T0) * scale;
    IntegrateSamples(
      this->Ctx.Integrator, tf, w.Sample0, end, segment, acc, this->Ctx.PreIntegration);
    w.Sample0 = end;
    length += segment;
    if (this->Trace)
    {
      this->Trace->push_back(RaySegment{ w.Cell, w.T0, until, sBegin, sEnd });
    }
    w.T0 = until;
    w.S0 = sEnd;
  }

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
      IntegrateSamples(this->Ctx.Integrator, tf, w.Sample0, end, (to.T - a.T) * scale, acc,
        this->Ctx.PreIntegration);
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

  // Chooses the exit triangle of w.Cell for a ray that entered through w.Ids, and the exit
  // point.
  bool FindExit(Walk& w)
  {
    if (this->Ctx.Tetrahedral)
    {
      return this->FindExitTetra(w);
    }
    const int shape = this->Ctx.Mesh->GetCellShape(w.Cell);
    switch (shape)
    {
      case ShapeTetra:
        return this->FindExitTetra(w);
      case ShapeHexahedron:
      case ShapeVoxel:
        return this->FindExitPolyhedron<8, 6, true>(w, shape);
      case ShapeWedge:
        return this->FindExitPolyhedron<6, 5, false>(w, shape);
      default:
        return this->FindExitPolyhedron<5, 5, false>(w, shape);
    }
  }

  // A tetrahedron: the entry triangle and the apex P span three candidate faces, and the three
  // sides of the edges X_k -> P decide which one the ray leaves through.
  struct TetraExit
  {
    std::int64_t Apex;    // P
    RayPoint ApexPoint;   // its ray point
    int K;                // the exit face is (X_k, X_k+1, P), opposite X_k+2 ...
    int Face;             // ... its local index in the cell
    double SideK1, SideK; // sides of X_k+1 -> P and X_k -> P
  };

  // The exit of tetrahedron `cell` (its four point ids) for a ray that entered through `ids`
  // (crossed with sign `sigma`, vertices' ray points `points`); false: no exit (a lost walk).
  MERAY_ALWAYS_INLINE bool ChooseTetraExit(const std::int64_t* cell, const std::int64_t ids[3],
    const RayPoint points[3], int sigma, TetraExit& out)
  {
    const std::int64_t c0 = cell[0], c1 = cell[1], c2 = cell[2], c3 = cell[3];
    // The apex: a cell's four ids are distinct and its faces are its neighbours' faces
    // (UnstructuredMesh::Build rejects anything else), so the exclusive or of the cell's ids and
    // the entry's is the fourth. Checked only so that a broken invariant cannot read out of
    // bounds (as the exit face's vertex below).
    const std::int64_t p = c0 ^ c1 ^ c2 ^ c3 ^ ids[0] ^ ids[1] ^ ids[2];
    if (p != c0 && p != c1 && p != c2 && p != c3)
    {
      return false; // the entry face is not a face of this cell: broken topology
    }
    const double* vp = this->Ctx.ViewPoints;
    const double* pp = vp + 3 * p;
    const RayPoint rp = this->R.Project(pp);
    int e[3];
    double ve[3];
    for (int k = 0; k < 3; ++k)
    {
      e[k] = this->R.Side(points[k], rp, vp + 3 * ids[k], pp, ids[k], p, ve[k], this->Counters);
    }
    // Candidate face k is (X_k, X_k+1, P); its edges X_k->X_k+1 (sign sigma), X_k+1->P and
    // P->X_k. The line crosses it iff all three signs agree: e[k+1] == sigma, e[k] != sigma.
    // Around a cycle of three signs that are not all equal exactly one k has that pattern:
    // looked up from the bits e[c] == sigma (all equal: no exit, a lost walk).
    static constexpr int ExitOfPattern[8] = { -1, 2, 0, 2, 1, 1, 0, -1 };
    const int k = ExitOfPattern[(e[0] == sigma) | ((e[1] == sigma) << 1) | ((e[2] == sigma) << 2)];
    if (k < 0)
    {
      return false;
    }
    const std::int64_t x = ids[Next2[k]];
    out.Face = x == c0 ? 0 : (x == c1 ? 1 : (x == c2 ? 2 : (x == c3 ? 3 : -1)));
    out.Apex = p;
    out.ApexPoint = rp;
    out.K = k;
    out.SideK1 = ve[Next1[k]];
    out.SideK = ve[k];
    return out.Face >= 0;
  }

  // Where the ray leaves a tetrahedron through (a, b, p): the barycentric weights of the exit
  // point are the sides of the opposite edges (la: b -> p, lb: p -> a, lc: a -> b, each times
  // the crossing sign); depth and scalar interpolate the vertices'. ME: the depth from the
  // face's cached record where there is one. Depths never go back nor beyond the cell's deepest
  // vertex (`x` the fourth).
  MERAY_ALWAYS_INLINE void TetraExitPoint(std::int64_t cell, int face, std::int64_t a,
    std::int64_t b, std::int64_t p, std::int64_t x, double la, double lb, double lc, double t0,
    double s0, double& t1, double& s1, double& tMax)
  {
    const double* vp = this->Ctx.ViewPoints;
    const double za = vp[3 * a + 2], zb = vp[3 * b + 2], zp = vp[3 * p + 2];
    tMax = std::max(std::max(za, zb), std::max(zp, vp[3 * x + 2]));
    const double sum = la + lb + lc;
    const bool weighted = sum > 0.0 && std::isfinite(sum);
    const double inverse = weighted ? 1.0 / sum : 0.0;
    if (this->Ctx.CellScalars)
    {
      s1 = 0.0;
    }
    else if (weighted)
    {
      s1 =
        (la * this->Ctx.Scalar(a) + lb * this->Ctx.Scalar(b) + lc * this->Ctx.Scalar(p)) * inverse;
    }
    else
    {
      s1 = s0;
    }
    if (!this->Ctx.Cache || !this->CachedExit(cell, face, 0, a, b, p, t1))
    {
      // A face parallel to the ray (crossed only symbolically) adds no length in this cell.
      t1 = weighted ? (la * za + lb * zb + lc * zp) * inverse : t0;
    }
    t1 = std::min(std::max(t1, t0), std::max(tMax, t0));
  }

  bool FindExitTetra(Walk& w)
  {
    if (!w.PValid)
    {
      for (int k = 0; k < 3; ++k)
      {
        w.P[k] = this->R.Project(this->Ctx.ViewPoints + 3 * w.Ids[k]);
      }
      w.PValid = true;
    }
    TetraExit exit;
    if (!this->ChooseTetraExit(this->Ctx.CellPoints(w.Cell), w.Ids, w.P, w.Sigma, exit))
    {
      return false;
    }
    const int k = exit.K, k1 = Next1[k], k2 = Next2[k];
    const std::int64_t a = w.Ids[k], b = w.Ids[k1], p = exit.Apex;
    w.ExitFace = exit.Face;
    w.ExitHalf = 0;
    w.Next = this->Ctx.Neighbor(w.Cell, exit.Face);
    w.NextSigma = w.Sigma;
    w.NextIds[0] = a;
    w.NextIds[1] = b;
    w.NextIds[2] = p;
    w.NextValues[0] = w.Values[k];
    w.NextValues[1] = exit.SideK1;
    w.NextValues[2] = -exit.SideK;
    w.NextP[0] = w.P[k];
    w.NextP[1] = w.P[k1];
    w.NextP[2] = exit.ApexPoint;
    w.NextPValid = true;
    if (!this->Ctx.Tetrahedral)
    {
      this->RecordExit(w.NextIds, w.Cell, w.Next);
    }
    const int sigma = w.Sigma;
    this->TetraExitPoint(w.Cell, exit.Face, a, b, p, w.Ids[k2], std::max(0.0, sigma * exit.SideK1),
      std::max(0.0, -sigma * exit.SideK), std::max(0.0, sigma * w.Values[k]), w.T0, w.S0, w.T1,
      w.S1, w.TMax);
    return true;
  }

  // Any other cell: its surface is a closed, consistently oriented set of triangles (quads
  // split by the global diagonal rule). The perturbed line crosses it an even number of times,
  // entering and leaving alternately; the entry triangle's crossing sign in the cell's own
  // orientation tells the leaving sign. The sides of all the edges in use are evaluated once
  // per visit, with the canonical predicate, so the cell and its neighbours agree on every
  // crossing. Cells with non-planar faces are rarely convex (a quad's fold is convex for one of
  // its two cells and concave for the other), so every triangle is tested: usually one is
  // left through; near a fold several, and then the nearest beyond the entry depth not
  // crossed before is the one the ray meets first.
  // Points, faces and whether all faces are quads are template arguments, so the loops over
  // them unroll (hexahedra and voxels: 8, 6, all quads).
  template <int Points, int Faces, bool Quads>
  bool FindExitPolyhedron(Walk& w, int shape)
  {
    const std::int64_t* cp = this->Ctx.CellPoints(w.Cell);
    const ShapeFaces& faces = *GetShapeFaces(shape);
    const ShapeEdges& edges = GetShapeEdges(shape);
    constexpr int n = Points;
    const double* vp = this->Ctx.ViewPoints;
    // Local indices of the entry vertices, and the face holding all three.
    int entry[3];
    unsigned entryMask = 0;
    for (int k = 0; k < 3; ++k)
    {
      entry[k] = -1;
      for (int i = 0; i < n; ++i)
      {
        entry[k] = cp[i] == w.Ids[k] ? i : entry[k];
      }
      if (entry[k] < 0)
      {
        return false; // the entry triangle is not part of this cell: broken topology
      }
      entryMask |= 1u << entry[k];
    }
    int entryFace = -1;
    for (int f = 0; f < Faces && entryFace < 0; ++f)
    {
      unsigned faceMask = 0;
      for (int i = 0; i < (Quads ? 4 : faces.Size[f]); ++i)
      {
        faceMask |= 1u << faces.Vertex[f][i];
      }
      entryFace = (faceMask & entryMask) == entryMask ? f : -1;
    }
    if (entryFace < 0)
    {
      return false;
    }
    // Three vertices of a face in its cyclic order form a triangle of the face's orientation.
    const int size = Quads ? 4 : faces.Size[entryFace];
    int position[3] = { 0, 0, 0 };
    for (int k = 0; k < 3; ++k)
    {
      for (int i = 0; i < size; ++i)
      {
        position[k] = faces.Vertex[entryFace][i] == entry[k] ? i : position[k];
      }
    }
    const bool sameOrder =
      (position[1] - position[0] + size) % size < (position[2] - position[0] + size) % size;
    const int leaving = sameOrder ? -w.Sigma : w.Sigma;
    // Edge sides: the faces' boundary edges and the diagonal each quad is split along.
    double value[MaxCellPoints * 3 + 2 * MaxCellFaces];
    int sign[MaxCellPoints * 3 + 2 * MaxCellFaces];
    // The entry triangle's three edges are known (the same canonical evaluations).
    std::uint32_t known = 0;
    for (int k = 0; k < 3; ++k)
    {
      const int i = entry[k], j = entry[(k + 1) % 3], e = edges.Index[i][j];
      sign[e] = i < j ? w.Sigma : -w.Sigma;
      value[e] = i < j ? w.Values[k] : -w.Values[k];
      known |= 1u << e;
    }
    auto evaluate = [&](int e)
    {
      if (known & (1u << e))
      {
        return;
      }
      const std::int64_t a = cp[edges.A[e]], b = cp[edges.B[e]];
      sign[e] = this->R.Side(vp + 3 * a, vp + 3 * b, a, b, value[e], this->Counters);
    };
    for (int e = 0; e < edges.BaseCount; ++e)
    {
      evaluate(e);
    }
    int diagonal[MaxCellFaces];
    for (int f = 0; f < Faces; ++f)
    {
      diagonal[f] = 0;
      if (Quads || faces.Size[f] == 4)
      {
        diagonal[f] = QuadDiagonal(faces.Vertex[f], cp);
        evaluate(edges.Diagonal[f][diagonal[f]]);
      }
    }
    struct Candidate
    {
      int Face, Triangle;
      double Depth, Weights[3], Values[3];
      bool Crossed;
    };
    Candidate candidates[MaxCellTriangles];
    int found = 0;
    for (int f = 0; f < Faces; ++f)
    {
      const int d = diagonal[f];
      for (int t = 0; t < ((Quads || faces.Size[f] == 4) ? 2 : 1); ++t)
      {
        const std::int8_t* v = edges.V[f][d][t];
        const std::int8_t* e = edges.E[f][d][t];
        const std::int8_t* o = edges.O[f][d][t];
        if (sign[e[0]] * o[0] != leaving || sign[e[1]] * o[1] != leaving ||
          sign[e[2]] * o[2] != leaving)
        {
          continue;
        }
        if (f == entryFace && ((1u << v[0]) | (1u << v[1]) | (1u << v[2])) == entryMask)
        {
          continue; // the entry triangle itself (crossed the other way)
        }
        // Barycentric weights: each vertex weighs the side of the opposite edge.
        Candidate& c = candidates[found++];
        const double vab = value[e[0]] * o[0], vbc = value[e[1]] * o[1], vca = value[e[2]] * o[2];
        const double l[3] = { std::max(0.0, leaving * vbc), std::max(0.0, leaving * vca),
          std::max(0.0, leaving * vab) };
        const double sum = l[0] + l[1] + l[2];
        const bool weighted = sum > 0.0 && std::isfinite(sum);
        c.Face = f;
        c.Triangle = t;
        c.Depth = weighted ? (l[0] * vp[3 * cp[v[0]] + 2] + l[1] * vp[3 * cp[v[1]] + 2] +
                               l[2] * vp[3 * cp[v[2]] + 2]) /
            sum
                           : w.T0;
        const double inverse = weighted ? 1.0 / sum : 0.0;
        for (int k = 0; k < 3; ++k)
        {
          c.Weights[k] = l[k] * inverse;
        }
        c.Values[0] = vab;
        c.Values[1] = vbc;
        c.Values[2] = vca;
        c.Crossed = false;
      }
    }
    int fresh = found;
    if (found > 1)
    {
      for (int k = 0; k < found; ++k)
      {
        const Candidate& c = candidates[k];
        const std::int8_t* v = edges.V[c.Face][diagonal[c.Face]][c.Triangle];
        const std::int64_t ids[3] = { cp[v[0]], cp[v[1]], cp[v[2]] };
        candidates[k].Crossed = this->WasCrossed(ids, w.Cell);
        fresh -= candidates[k].Crossed ? 1 : 0;
      }
    }
    // The nearest crossing at or beyond the entry among those not crossed yet; rounding may
    // put all behind the entry, then the farthest. "At" the entry within rounding: a ray
    // entering through a fold of the cell's surface leaves it through the fold's other
    // triangle at the entry's depth, computed from another triangle's weights (or, in ME, the
    // cache), and must take that exit, not a farther one (it re-enters through its entries).
    double scale = std::fabs(w.T0);
    for (int k = 0; k < found; ++k)
    {
      scale = std::max(scale, std::fabs(candidates[k].Depth));
    }
    const double slack = 1e-12 * scale;
    int best = -1;
    for (int k = 0; k < found; ++k)
    {
      const Candidate& c = candidates[k];
      if (fresh > 0 && c.Crossed)
      {
        continue;
      }
      if (best < 0)
      {
        best = k;
        continue;
      }
      const double d = c.Depth, b = candidates[best].Depth;
      const bool ahead = d >= w.T0 - slack, bestAhead = b >= w.T0 - slack;
      if ((ahead && !bestAhead) || (ahead == bestAhead && (ahead ? d < b : d > b)))
      {
        best = k;
      }
    }
    if (best < 0)
    {
      return false;
    }
    const Candidate& chosen = candidates[best];
    const std::int8_t* exit = edges.V[chosen.Face][diagonal[chosen.Face]][chosen.Triangle];
    w.ExitFace = chosen.Face;
    w.ExitHalf = 0;
    if (Quads || faces.Size[chosen.Face] == 4)
    {
      // Half 0 holds the smaller id of the two vertices off the diagonal (CellShapes.h).
      const int* q = faces.Vertex[chosen.Face];
      const int d = diagonal[chosen.Face];
      const std::int64_t first = cp[q[d + 1]], second = cp[q[(d + 3) % 4]];
      w.ExitHalf = (chosen.Triangle == 0) == (first < second) ? 0 : 1;
    }
    w.Next = this->Ctx.Neighbor(w.Cell, chosen.Face);
    w.NextSigma = leaving;
    w.NextPValid = false;
    for (int k = 0; k < 3; ++k)
    {
      w.NextIds[k] = cp[exit[k]];
      w.NextValues[k] = chosen.Values[k];
    }
    this->RecordExit(w.NextIds, w.Cell, w.Next);
    if (this->Ctx.Native)
    {
      // The exit's parametric point, interpolated from its triangle's corners: Newton's start.
      w.R1[0] = w.R1[1] = w.R1[2] = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        double corner[3];
        ShapeCorner(shape, exit[k], corner);
        for (int a = 0; a < 3; ++a)
        {
          w.R1[a] +=
            (chosen.Weights[0] + chosen.Weights[1] + chosen.Weights[2] > 0.0 ? chosen.Weights[k]
                                                                             : 1.0 / 3.0) *
            corner[a];
        }
      }
    }
    w.TMax = -Infinity;
    for (int k = 0; k < n; ++k)
    {
      w.TMax = std::max(w.TMax, vp[3 * cp[k] + 2]);
    }
    const bool weighted = chosen.Weights[0] + chosen.Weights[1] + chosen.Weights[2] > 0.0;
    if (this->Ctx.CellScalars)
    {
      w.S1 = 0.0;
    }
    else if (weighted)
    {
      w.S1 = chosen.Weights[0] * this->Ctx.Scalar(w.NextIds[0]) +
        chosen.Weights[1] * this->Ctx.Scalar(w.NextIds[1]) +
        chosen.Weights[2] * this->Ctx.Scalar(w.NextIds[2]);
    }
    else
    {
      w.S1 = w.S0;
    }
    if (!this->Ctx.Cache ||
      !this->CachedExit(
        w.Cell, w.ExitFace, w.ExitHalf, w.NextIds[0], w.NextIds[1], w.NextIds[2], w.T1))
    {
      w.T1 = weighted ? chosen.Depth : w.T0;
    }
    w.T1 = std::min(std::max(w.T1, w.T0), std::max(w.TMax, w.T0));
    return true;
  }

  // ME: exit depth from the cached face record (creating it if needed).
  bool CachedExit(std::int64_t cell, int face, int half, std::int64_t a, std::int64_t b,
    std::int64_t c, double& t1)
  {
    Renderer::FaceCache& cache = *this->Ctx.Cache;
    const std::int64_t slot = cache.Slot(cell, face, half);
    FaceRecord record;
    const Renderer::FaceCache::Component* stored = cache.Find(slot);
    if (stored)
    {
      record.G[0] = stored[0].load(std::memory_order_relaxed);
      record.G[1] = stored[1].load(std::memory_order_relaxed);
    }
    if (!stored || record.G[0] != record.G[0] || record.G[1] != record.G[1])
    {
      // Not computed yet (or being written): compute and publish it. The values do not
      // depend on which thread computes them, so images are thread-count independent.
      const std::int64_t ids[3] = { a, b, c };
      const FaceState computed = ComputeFaceRecord(this->Ctx, ids, record);
      Renderer::FaceCache::Store(cache.Record(slot), computed, record);
      if (computed != FaceReady)
      {
        return false;
      }
    }
    else if (record.G[0] == Infinity)
    {
      return false; // degenerate
    }
    const std::int64_t anchor = std::min(a, std::min(b, c));
    const double* q = this->Ctx.ViewPoints + 3 * anchor;
    if constexpr (std::is_same<Ray, OrthoRay>::value)
    {
      const OrthoRay& ray = this->R;
      t1 = q[2] + record.G[0] * (ray.Ox - q[0]) + record.G[1] * (ray.Oy - q[1]);
    }
    else
    {
      const PerspectiveRay& ray = this->R;
      const double inverse =
        1.0 / q[2] + record.G[0] * (ray.U - q[0] / q[2]) + record.G[1] * (ray.V - q[1] / q[2]);
      if (!(inverse > 0.0))
      {
        return false;
      }
      t1 = 1.0 / inverse;
    }
    return std::isfinite(t1);
  }

private:
  std::int64_t Crossed[CrossedRing][4];
  int CrossedCount = 0;
  const Context& Ctx;
  const Ray& R;
  PredicateCounters& Counters;
  FrameStatistics& Stats;
  std::vector<RaySegment>* Trace;
};
} // namespace

// ---------------------------------------------------------------------------------------------
struct Renderer::Visibility
{
  bool Valid = false;
  std::uint64_t FunctionVersion = 0;
  const TransferFunction* Function = nullptr;
  std::vector<std::uint64_t> Mask; // bit c: cell c is walked
  std::vector<std::int32_t> Faces; // triangles of visible cells facing skipped cells or none
  std::int64_t Count = 0;          // visible cells
  std::size_t Bytes() const
  {
    return this->Mask.capacity() * sizeof(std::uint64_t) +
      this->Faces.capacity() * sizeof(std::int32_t);
  }
};

struct Renderer::FrameSetup
{
  std::vector<FrontFace> Faces;
  std::vector<std::int32_t> TileOffsets;
  std::vector<std::int32_t> TileFaces;
  int TilesX = 0, TilesY = 0, Tile = 16;
};

Renderer::Renderer()
  : Setup(new FrameSetup)
  , Visible(new Visibility)
{
}

Renderer::~Renderer() = default;

void Renderer::SetMesh(const UnstructuredMesh* mesh)
{
  this->Mesh = mesh;
  this->ViewValid = false;
  this->Cache.reset();
  this->Visible->Valid = false;
}

void Renderer::SetPoints(const float* xyz)
{
  this->PointsF = xyz;
  this->PointsD = nullptr;
  this->PointsModified();
}

void Renderer::SetPoints(const double* xyz)
{
  this->PointsD = xyz;
  this->PointsF = nullptr;
  this->PointsModified();
}

void Renderer::SetScalars(const float* values, bool perCell)
{
  this->ScalarsF = values;
  this->ScalarsD = nullptr;
  this->CellScalars = perCell;
  this->ScalarsModified();
}

void Renderer::SetScalars(const double* values, bool perCell)
{
  this->ScalarsD = values;
  this->ScalarsF = nullptr;
  this->CellScalars = perCell;
  this->ScalarsModified();
}

void Renderer::PointsModified()
{
  this->ViewValid = false;
  this->Visible->Valid = false; // flat cells are skipped
  if (this->Cache)
  {
    this->Cache->Clear();
  }
}

void Renderer::ScalarsModified()
{
  // Face records hold geometry only (exit scalars come from the barycentric weights), so a
  // new scalar array or transfer function keeps them. Visible cells depend on the scalars.
  this->Visible->Valid = false;
}

void Renderer::ReleaseFaceCache()
{
  this->Cache.reset();
}

std::size_t Renderer::GetViewPointBytes() const
{
  return this->ViewPoints.capacity() * sizeof(double);
}

std::size_t Renderer::GetFaceCacheBytes() const
{
  return this->Cache ? this->Cache->Bytes() : 0;
}

std::size_t Renderer::GetVisibilityBytes() const
{
  return this->Visible->Bytes();
}

std::int64_t Renderer::GetCachedFaceCount() const
{
  std::int64_t touched = 0, ready = 0;
  if (this->Cache)
  {
    this->Cache->Count(touched, ready);
  }
  return ready;
}

namespace
{
bool SameView(const View& a, const View& b)
{
  return a.Type == b.Type && std::memcmp(a.DataToView, b.DataToView, sizeof(a.DataToView)) == 0;
}

template <typename T>
void TransformPoints(const T* in, std::int64_t n, const double* m, double* out, int threads)
{
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t i = begin; i < end; ++i)
      {
        const double x = in[3 * i], y = in[3 * i + 1], z = in[3 * i + 2];
        out[3 * i] = m[0] * x + m[1] * y + m[2] * z + m[3];
        out[3 * i + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
        out[3 * i + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
      }
    });
}

// The ray of pixel (i, j).
template <class Ray>
Ray MakeRay(const View& view, int i, int j)
{
  return Ray{ view.X0 + (i + view.PixelOffset) * view.DX,
    view.Y0 + (j + view.PixelOffset) * view.DY };
}

// Tests the ray against boundary face `ff`; on an entering crossing fills `entry`.
template <class Ray>
bool EntryTest(const Context& ctx, const Ray& ray, const FrontFace& ff, Entry& entry,
  PredicateCounters& counters)
{
  std::int64_t ids[3];
  if (ctx.Tetrahedral)
  {
    const std::int64_t* cp = ctx.Connectivity + 4 * (ff.CellFace / KeyStride);
    const int* face = TetFaceVertices[(ff.CellFace % KeyStride) >> 1];
    ids[0] = cp[face[0]], ids[1] = cp[face[1]], ids[2] = cp[face[2]];
  }
  else
  {
    CellTriangleIds(ctx, ff.CellFace / KeyStride, ff.CellFace % KeyStride, ids);
  }
  const double* p[3] = { ctx.ViewPoints + 3 * ids[0], ctx.ViewPoints + 3 * ids[1],
    ctx.ViewPoints + 3 * ids[2] };
  double v[3];
  const int s0 = ray.Side(p[0], p[1], ids[0], ids[1], v[0], counters);
  if (s0 != ff.Omega)
  {
    return false;
  }
  if (ray.Side(p[1], p[2], ids[1], ids[2], v[1], counters) != s0 ||
    ray.Side(p[2], p[0], ids[2], ids[0], v[2], counters) != s0)
  {
    return false;
  }
  const double l0 = std::max(0.0, s0 * v[1]);
  const double l1 = std::max(0.0, s0 * v[2]);
  const double l2 = std::max(0.0, s0 * v[0]);
  const double sum = l0 + l1 + l2;
  double t, s = 0.0;
  if (sum > 0.0 && std::isfinite(sum))
  {
    t = (l0 * p[0][2] + l1 * p[1][2] + l2 * p[2][2]) / sum;
    if (!ctx.CellScalars)
    {
      s = (l0 * ctx.Scalar(ids[0]) + l1 * ctx.Scalar(ids[1]) + l2 * ctx.Scalar(ids[2])) / sum;
    }
  }
  else
  {
    t = std::min(p[0][2], std::min(p[1][2], p[2][2]));
    s = ctx.CellScalars ? 0.0 : ctx.Scalar(ids[0]);
  }
  // A crossing with the entering sign of a face kept by MakeFrontFace is in front of the eye
  // (exactly); only the rounded depth can fall behind it.
  entry.Sigma = s0;
  t = std::max(t, ray.MinimumDepth());
  entry.T = t;
  entry.S = s;
  entry.CellFace = ff.CellFace;
  return true;
}

// Whether boundary face `cellFace` can be entered by some ray of this view, and if so its
// entry record: the sign a ray must cross it with (the cell's orientation seen from the face)
// and, when `bounded`, its pixel bounds (else the whole image).
bool MakeFrontFace(
  const Context& ctx, const View& view, std::int32_t cellFace, bool bounded, FrontFace& ff)
{
  const std::int64_t cell = cellFace / KeyStride;
  std::int64_t ids[3];
  int inner;
  if (!CellTriangleIds(ctx, cell, cellFace % KeyStride, ids, &inner))
  {
    return false;
  }
  const double* a = ctx.ViewPoint(ids[0]);
  const double* b = ctx.ViewPoint(ids[1]);
  const double* c = ctx.ViewPoint(ids[2]);
  // The sign a ray crosses the triangle with when it enters the cell. A tetrahedron's inner
  // vertex tells; other cells may be non-convex (a warped quad folds towards its cell), so
  // one vertex off the face can lie on its outer side: their triangles are consistently
  // oriented, and the cell's volume tells for all of them (as for StartInside).
  int omega = ctx.Shape(cell) == ShapeTetra
    ? Orient3DSign(a, b, c, ctx.ViewPoint(ctx.CellPoints(cell)[inner]))
    : EnteringSign(ctx, cell);
  // Rays cross the face with the sign of its projected orientation; back faces go.
  double unused;
  int projected;
  if (view.Type == Projection::Parallel)
  {
    projected = Orient2DSign(a, b, c, unused);
  }
  else
  {
    projected = Det3Sign(a, b, c, unused);
  }
  // Flatness is decided on the input coordinates: the view transform's rounding turns a flat
  // cell into a sliver of arbitrary orientation, whose "front" faces may then be the ones it
  // shares with the mesh below it (no entry: the mesh behind it was missed).
  // (With empty-space skipping flat tetrahedra are skipped cells: none is asked about.)
  if (omega != 0 && ctx.Shape(cell) == ShapeTetra && !ctx.Visible && (ctx.DataF || ctx.DataD) &&
    ctx.IsFlatTetra(cell))
  {
    omega = 0;
  }
  if (omega == 0)
  {
    // A flat (zero-volume) boundary cell has no inside: a ray crossing its face passes at
    // once through its other face covering that point, into what lies behind (or out again).
    // Every ray crossing the face enters it; the walk then leaves it at the same depth
    // (spurious walks of rays leaving the mesh there add no length). Skipping it instead hid
    // the mesh behind a flat boundary layer. Not yet right for every flat cell: see
    // docs/robustness.md.
    if (projected == 0)
    {
      return false;
    }
    omega = projected;
  }
  if (projected != 0 && projected != omega)
  {
    return false;
  }
  // Perspective: a plane through the eye is crossed by no perturbed ray away from the eye
  // (a ray starting on it is LocateEye's business), so such faces are never entries.
  if (view.Type == Projection::Perspective && projected == 0)
  {
    return false;
  }
  double xmin, xmax, ymin, ymax;
  bool full = !bounded;
  if (full)
  {
    xmin = xmax = ymin = ymax = 0.0;
  }
  else if (view.Type == Projection::Parallel)
  {
    xmin = std::min(a[0], std::min(b[0], c[0]));
    xmax = std::max(a[0], std::max(b[0], c[0]));
    ymin = std::min(a[1], std::min(b[1], c[1]));
    ymax = std::max(a[1], std::max(b[1], c[1]));
  }
  else if (a[2] > 0.0 && b[2] > 0.0 && c[2] > 0.0)
  {
    const double ua = a[0] / a[2], ub = b[0] / b[2], uc = c[0] / c[2];
    const double va = a[1] / a[2], vb = b[1] / b[2], vc = c[1] / c[2];
    xmin = std::min(ua, std::min(ub, uc));
    xmax = std::max(ua, std::max(ub, uc));
    ymin = std::min(va, std::min(vb, vc));
    ymax = std::max(va, std::max(vb, vc));
  }
  else if (a[2] <= 0.0 && b[2] <= 0.0 && c[2] <= 0.0)
  {
    return false; // entirely behind the eye
  }
  else
  {
    full = true; // crosses the eye plane: test every pixel
    xmin = xmax = ymin = ymax = 0.0;
  }
  ff.CellFace = cellFace;
  ff.Omega = static_cast<std::int8_t>(omega);
  if (full)
  {
    ff.I0 = 0;
    ff.I1 = static_cast<std::uint16_t>(view.Width - 1);
    ff.J0 = 0;
    ff.J1 = static_cast<std::uint16_t>(view.Height - 1);
  }
  else
  {
    // Pixel bounds, padded by one: the exact test decides, this only limits work.
    double fi0 = (xmin - view.X0) / view.DX - view.PixelOffset;
    double fi1 = (xmax - view.X0) / view.DX - view.PixelOffset;
    double fj0 = (ymin - view.Y0) / view.DY - view.PixelOffset;
    double fj1 = (ymax - view.Y0) / view.DY - view.PixelOffset;
    if (fi0 > fi1)
    {
      std::swap(fi0, fi1);
    }
    if (fj0 > fj1)
    {
      std::swap(fj0, fj1);
    }
    if (fi1 < -1.0 || fj1 < -1.0 || fi0 > view.Width || fj0 > view.Height)
    {
      return false;
    }
    const int i0 = std::max(0, static_cast<int>(std::ceil(fi0)) - 1);
    const int i1 = std::min(view.Width - 1, static_cast<int>(std::floor(fi1)) + 1);
    const int j0 = std::max(0, static_cast<int>(std::ceil(fj0)) - 1);
    const int j1 = std::min(view.Height - 1, static_cast<int>(std::floor(fj1)) + 1);
    if (i0 > i1 || j0 > j1)
    {
      return false;
    }
    ff.I0 = static_cast<std::uint16_t>(i0);
    ff.I1 = static_cast<std::uint16_t>(i1);
    ff.J0 = static_cast<std::uint16_t>(j0);
    ff.J1 = static_cast<std::uint16_t>(j1);
  }
  return true;
}

bool EntryLess(const Entry& a, const Entry& b)
{
  if (a.Pixel != b.Pixel)
  {
    return a.Pixel < b.Pixel;
  }
  if (a.T != b.T)
  {
    return a.T < b.T;
  }
  return a.CellFace < b.CellFace;
}

// Per-thread scratch, allocated once per frame and reused for every tile. Cache-line aligned:
// its counters are bumped on every step, and sharing a line between threads (false sharing)
// made two threads no faster than one.
struct alignas(64) ThreadScratch
{
  std::vector<Entry> Entries;
  PredicateCounters Counters;
  FrameStatistics Stats;
  std::size_t PeakEntryBytes = 0;
  char Padding[64];
};

template <class Ray>
void RenderTile(const Context& ctx, const View& view, const RenderOptions& options,
  const std::vector<FrontFace>& faces, const std::int32_t* tileFaces, std::int32_t tileFaceCount,
  int i0, int i1, int j0, int j1, const std::vector<std::int64_t>& eyeCells, ThreadScratch& scratch,
  float* rgba, float* pathLength)
{
  std::vector<Entry>& entries = scratch.Entries;
  entries.clear();
  const int tileWidth = i1 - i0;
  for (std::int32_t k = 0; k < tileFaceCount; ++k)
  {
    const FrontFace& ff = faces[tileFaces[k]];
    const int ja = std::max<int>(j0, ff.J0), jb = std::min<int>(j1 - 1, ff.J1);
    const int ia = std::max<int>(i0, ff.I0), ib = std::min<int>(i1 - 1, ff.I1);
    for (int j = ja; j <= jb; ++j)
    {
      for (int i = ia; i <= ib; ++i)
      {
        Entry entry;
        if (EntryTest(ctx, MakeRay<Ray>(view, i, j), ff, entry, scratch.Counters))
        {
          entry.Pixel = (j - j0) * tileWidth + (i - i0);
          entries.push_back(entry);
        }
      }
    }
  }
  scratch.PeakEntryBytes = std::max(scratch.PeakEntryBytes, entries.capacity() * sizeof(Entry));
  std::sort(entries.begin(), entries.end(), EntryLess);
  scratch.Stats.Entries += entries.size();
  // Each pixel with entries is walked; with the eye inside the mesh, every pixel is.
  const int tilePixels = tileWidth * (j1 - j0);
  std::size_t first = 0;
  for (int local = 0; local < tilePixels; ++local)
  {
    std::size_t last = first;
    while (last < entries.size() && entries[last].Pixel == local)
    {
      ++last;
    }
    if (last == first && eyeCells.empty())
    {
      continue;
    }
    const int i = i0 + local % tileWidth, j = j0 + local / tileWidth;
    const std::int64_t pixel = static_cast<std::int64_t>(j) * view.Width + i;
    const double tLimit = options.DepthLimit ? options.DepthLimit[pixel] : Infinity;
    const Ray ray = MakeRay<Ray>(view, i, j);
    RayWalker<Ray> walker(ctx, ray, scratch.Counters, scratch.Stats, nullptr);
    RayAccumulator acc;
    double length = 0.0;
    walker.Run(
      entries.data() + first, static_cast<int>(last - first), tLimit, acc, length, &eyeCells);
    ++scratch.Stats.Rays;
    float* out = rgba + 4 * pixel;
    out[0] = static_cast<float>(acc.Color[0]);
    out[1] = static_cast<float>(acc.Color[1]);
    out[2] = static_cast<float>(acc.Color[2]);
    out[3] = static_cast<float>(acc.Alpha);
    if (pathLength)
    {
      pathLength[pixel] = static_cast<float>(length);
    }
    first = last;
  }
}

void AddStatistics(FrameStatistics& total, const ThreadScratch& s)
{
  total.Rays += s.Stats.Rays;
  total.Entries += s.Stats.Entries;
  total.Steps += s.Stats.Steps;
  total.LostRays += s.Stats.LostRays;
  total.Reentries += s.Stats.Reentries;
  total.Overlaps += s.Stats.Overlaps;
  total.CellPieces += s.Stats.CellPieces;
  total.InverseMapFailures += s.Stats.InverseMapFailures;
  total.Predicates.Evaluations += s.Counters.Evaluations;
  total.Predicates.ExactCalls += s.Counters.ExactCalls;
  total.Predicates.SymbolicTies += s.Counters.SymbolicTies;
  total.Predicates.RefinedValues += s.Counters.RefinedValues;
  total.EntryBytes += s.PeakEntryBytes;
}
} // namespace

bool Renderer::Prepare(const View& view, const RenderOptions& options)
{
  this->ErrorMessage.clear();
  if (!this->Mesh || !this->Mesh->HasTopology())
  {
    this->ErrorMessage = "no mesh (or its topology was not built)";
    return false;
  }
  if (!this->PointsF && !this->PointsD)
  {
    this->ErrorMessage = "no points";
    return false;
  }
  if (!this->ScalarsF && !this->ScalarsD)
  {
    this->ErrorMessage = "no scalars";
    return false;
  }
  if (!this->Function)
  {
    this->ErrorMessage = "no transfer function";
    return false;
  }
  if (options.Integrator == IntegratorType::PreIntegrated &&
    (!options.PreIntegration || options.PreIntegration->GetSize() < 2))
  {
    this->ErrorMessage = "the PreIntegrated integrator needs a built pre-integration table";
    return false;
  }
  if (view.Width <= 0 || view.Height <= 0 || view.Width > 65536 || view.Height > 65536 ||
    !(view.DX != 0.0) || !(view.DY != 0.0) || !std::isfinite(view.X0 + view.Y0 + view.DX + view.DY))
  {
    this->ErrorMessage = "invalid image size or pixel mapping";
    return false;
  }
  for (double m : view.DataToView)
  {
    if (!std::isfinite(m))
    {
      this->ErrorMessage = "the view transform is not finite";
      return false;
    }
  }
  this->Statistics = FrameStatistics();
  const int threads = ResolveThreadCount(options.NumberOfThreads);
  const std::int64_t nPoints = this->Mesh->GetNumberOfPoints();
  if (!this->ViewValid || !SameView(view, this->LastView))
  {
    this->ViewPoints.resize(3 * nPoints);
    if (this->PointsF)
    {
      TransformPoints(this->PointsF, nPoints, view.DataToView, this->ViewPoints.data(), threads);
    }
    else
    {
      TransformPoints(this->PointsD, nPoints, view.DataToView, this->ViewPoints.data(), threads);
    }
    // The predicates are exact while products of three coordinates neither overflow nor
    // become subnormal: keep view-space coordinates within [1e-60, 1e60] in magnitude.
    double largest = 0.0, lo[3] = { Infinity, Infinity, Infinity };
    double hi[3] = { -Infinity, -Infinity, -Infinity };
    for (std::int64_t k = 0; k < 3 * nPoints; ++k)
    {
      const double x = this->ViewPoints[k];
      largest = std::max(largest, std::fabs(x));
      lo[k % 3] = std::min(lo[k % 3], x);
      hi[k % 3] = std::max(hi[k % 3], x);
    }
    const double extent = std::max(hi[0] - lo[0], std::max(hi[1] - lo[1], hi[2] - lo[2]));
    if (!(largest <= 1e60) || !(extent >= 1e-60))
    {
      this->ViewValid = false;
      this->ErrorMessage = "the mesh's view-space coordinates are outside [1e-60, 1e60] in "
                           "magnitude, where the exact predicates hold: rescale the data";
      return false;
    }
    this->Statistics.TransformedPoints = true;
    this->ViewValid = true;
    this->LastView = view;
  }
  if (options.Mode == TraversalMode::ME && !this->Cache)
  {
    this->Cache.reset(new FaceCache);
    this->Cache->Build(this->Mesh);
  }
  return true;
}

bool Renderer::Render(
  const View& view, const RenderOptions& options, float* rgba, float* pathLength)
{
  if (!this->Prepare(view, options))
  {
    return false;
  }
  const int threads = ResolveThreadCount(options.NumberOfThreads);
  const auto setupStart = Clock::now();
  const std::int64_t pixels = static_cast<std::int64_t>(view.Width) * view.Height;
  std::fill(rgba, rgba + 4 * pixels, 0.0f);
  if (pathLength)
  {
    std::fill(pathLength, pathLength + pixels, 0.0f);
  }

  Context ctx = MakeContext(this->Mesh, this->ViewPoints.data(), this->ScalarsF, this->ScalarsD,
    this->CellScalars, this->Function, options, this->Cache.get(), view.Type, this->PointsF,
    this->PointsD);
  ctx.Visible = this->UpdateVisibility(options.SkipEmptyCells && !pathLength, threads);
  // A perspective eye inside the mesh: every ray starts in the cell holding it (located
  // before the entry faces: an eye in a skipped cell suspends skipping for the frame).
  const std::vector<std::int64_t> eyeCells = this->LocateEyeFor(view, threads, ctx.Visible);

  // ME: a new view updates the parameters of the faces already cached, in place (the cache
  // may also have been left behind by EME frames in between).
  if (ctx.Cache && ctx.Cache->AllocatedChunks > 0 && !SameView(ctx.Cache->RecordsView, view))
  {
    this->Statistics.UpdatedFaceCache = true;
    FaceCache& cache = *ctx.Cache;
    ParallelForBlocks(this->Mesh->GetNumberOfCells(), threads,
      [&](std::int64_t begin, std::int64_t end, int)
      {
        for (std::int64_t c = begin; c < end; ++c)
        {
          const ShapeFaces& faces = *GetShapeFaces(ctx.Shape(c));
          std::int64_t slot = cache.FaceBase(c);
          for (int t = 0; t < 2 * faces.Faces; ++t)
          {
            std::int64_t ids[3];
            if (!cache.Owns(c, t >> 1) || !CellTriangleIds(ctx, c, t, ids))
            {
              continue;
            }
            FaceCache::Component* record = cache.Find(slot);
            if (record &&
              record[0].load(std::memory_order_relaxed) ==
                record[0].load(std::memory_order_relaxed))
            {
              FaceRecord values;
              FaceCache::Store(record, ComputeFaceRecord(ctx, ids, values), values);
            }
            ++slot;
          }
        }
      });
  }
  if (ctx.Cache)
  {
    ctx.Cache->RecordsView = view;
  }

  // Entry faces: boundary faces some ray may enter, with their pixel bounds.
  FrameSetup& setup = *this->Setup;
  setup.Faces.clear();
  const std::vector<std::int32_t>& boundary = this->EntryFaces(ctx.Visible);
  {
    std::vector<std::vector<FrontFace>> perThread(threads);
    ParallelForBlocks(static_cast<std::int64_t>(boundary.size()), threads,
      [&](std::int64_t begin, std::int64_t end, int thread)
      {
        for (std::int64_t k = begin; k < end; ++k)
        {
          FrontFace ff;
          if (!MakeFrontFace(ctx, view, boundary[k], true, ff))
          {
            continue;
          }
          perThread[thread].push_back(ff);
        }
      });
    for (auto& list : perThread)
    {
      setup.Faces.insert(setup.Faces.end(), list.begin(), list.end());
    }
  }
  this->Statistics.FrontFaces = setup.Faces.size();

  // Bin the entry faces into tiles (CSR: count, prefix sum, fill).
  const int tile = std::max(4, options.TileSize);
  setup.Tile = tile;
  setup.TilesX = (view.Width + tile - 1) / tile;
  setup.TilesY = (view.Height + tile - 1) / tile;
  const std::int64_t tiles = static_cast<std::int64_t>(setup.TilesX) * setup.TilesY;
  setup.TileOffsets.assign(tiles + 1, 0);
  for (const FrontFace& ff : setup.Faces)
  {
    for (int ty = ff.J0 / tile; ty <= ff.J1 / tile; ++ty)
    {
      for (int tx = ff.I0 / tile; tx <= ff.I1 / tile; ++tx)
      {
        ++setup.TileOffsets[static_cast<std::int64_t>(ty) * setup.TilesX + tx + 1];
      }
    }
  }
  for (std::int64_t t = 0; t < tiles; ++t)
  {
    setup.TileOffsets[t + 1] += setup.TileOffsets[t];
  }
  setup.TileFaces.resize(setup.TileOffsets[tiles]);
  {
    std::vector<std::int32_t> fill(setup.TileOffsets.begin(), setup.TileOffsets.end() - 1);
    for (std::size_t k = 0; k < setup.Faces.size(); ++k)
    {
      const FrontFace& ff = setup.Faces[k];
      for (int ty = ff.J0 / tile; ty <= ff.J1 / tile; ++ty)
      {
        for (int tx = ff.I0 / tile; tx <= ff.I1 / tile; ++tx)
        {
          setup.TileFaces[fill[static_cast<std::int64_t>(ty) * setup.TilesX + tx]++] =
            static_cast<std::int32_t>(k);
        }
      }
    }
  }
  this->Statistics.SetupSeconds = SecondsSince(setupStart);

  // The tiles, in parallel; each pixel is written by exactly one thread.
  const auto rayStart = Clock::now();
  std::vector<ThreadScratch> scratch(threads);
  ParallelForDynamic(tiles, threads,
    [&](std::int64_t t, int thread)
    {
      const int tx = static_cast<int>(t % setup.TilesX), ty = static_cast<int>(t / setup.TilesX);
      const int i0 = tx * tile, j0 = ty * tile;
      const int i1 = std::min(view.Width, i0 + tile), j1 = std::min(view.Height, j0 + tile);
      const std::int32_t* list = setup.TileFaces.data() + setup.TileOffsets[t];
      const std::int32_t count = setup.TileOffsets[t + 1] - setup.TileOffsets[t];
      if (view.Type == Projection::Parallel)
      {
        RenderTile<OrthoRay>(ctx, view, options, setup.Faces, list, count, i0, i1, j0, j1, eyeCells,
          scratch[thread], rgba, pathLength);
      }
      else
      {
        RenderTile<PerspectiveRay>(ctx, view, options, setup.Faces, list, count, i0, i1, j0, j1,
          eyeCells, scratch[thread], rgba, pathLength);
      }
    });
  this->Statistics.RaySeconds = SecondsSince(rayStart);
  for (const ThreadScratch& s : scratch)
  {
    AddStatistics(this->Statistics, s);
  }
  this->Statistics.EntryBytes += setup.Faces.capacity() * sizeof(FrontFace) +
    (setup.TileOffsets.capacity() + setup.TileFaces.capacity()) * sizeof(std::int32_t);
  return true;
}

const std::vector<std::int32_t>& Renderer::EntryFaces(const std::uint64_t* visible) const
{
  return visible ? this->Visible->Faces : this->Mesh->GetBoundaryFaces();
}

const std::uint64_t* Renderer::UpdateVisibility(bool skip, int threads)
{
  Visibility& v = *this->Visible;
  if (!skip)
  {
    return nullptr;
  }
  if (v.Valid && v.Function == this->Function && v.FunctionVersion == this->Function->GetVersion())
  {
    this->Statistics.VisibleCells = v.Count;
    return v.Mask.empty() ? nullptr : v.Mask.data();
  }
  const std::int64_t nCells = this->Mesh->GetNumberOfCells();
  const std::int64_t words = (nCells + 63) / 64;
  v.Mask.assign(words, 0);
  const Context ctx = MakeContext(this->Mesh, this->ViewPoints.data(), this->ScalarsF,
    this->ScalarsD, this->CellScalars, this->Function, RenderOptions(), nullptr,
    Projection::Parallel, this->PointsF, this->PointsD);
  const TransferFunction& tf = *this->Function;
  // A cell adds nothing when the attenuation is zero over its scalar range: every
  // interpolation used (barycentric, linear between faces, trilinear) stays within the range
  // of its vertices' values. Flat tetrahedra (zero volume on the input coordinates) add no
  // length either, and skipping them keeps their faces out of the entry faces (their
  // orientation is not defined).
  std::vector<std::int64_t> counts(threads, 0);
  ParallelForBlocks(words, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      for (std::int64_t word = begin; word < end; ++word)
      {
        std::uint64_t bits = 0;
        const std::int64_t last = std::min(nCells, 64 * word + 64);
        for (std::int64_t c = 64 * word; c < last; ++c)
        {
          double lo, hi;
          const std::int64_t* cp = ctx.CellPoints(c);
          const int points = ctx.Tetrahedral ? 4 : GetShapeFaces(ctx.Shape(c))->Points;
          if (ctx.CellScalars)
          {
            lo = hi = ctx.Scalar(c);
          }
          else
          {
            lo = hi = ctx.Scalar(cp[0]);
            for (int k = 1; k < points; ++k)
            {
              const double x = ctx.Scalar(cp[k]);
              lo = std::min(lo, x);
              hi = std::max(hi, x);
              if (x != x)
              {
                lo = hi = x; // NaN: never skipped
                break;
              }
            }
          }
          if (tf.IsTransparentOn(lo, hi))
          {
            continue;
          }
          if (points == 4 && ctx.Shape(c) == ShapeTetra && ctx.IsFlatTetra(c))
          {
            continue;
          }
          bits |= std::uint64_t(1) << (c & 63);
        }
        v.Mask[word] = bits;
        counts[thread] += __builtin_popcountll(bits);
      }
    });
  v.Count = 0;
  for (std::int64_t n : counts)
  {
    v.Count += n;
  }
  // The faces rays enter the visible cells through: theirs that are on the mesh's boundary or
  // shared with a skipped cell (both triangles of a quadrilateral), in increasing order.
  std::vector<std::vector<std::int32_t>> perThread(threads);
  const std::uint64_t* mask = v.Mask.data();
  Context visibleCtx = ctx;
  visibleCtx.Visible = mask;
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      std::vector<std::int32_t>& faces = perThread[thread];
      for (std::int64_t c = begin; c < end; ++c)
      {
        if (!visibleCtx.IsVisible(c))
        {
          continue;
        }
        const ShapeFaces& shape = *GetShapeFaces(ctx.Shape(c));
        for (int f = 0; f < shape.Faces; ++f)
        {
          const std::int64_t n = ctx.Neighbor(c, f);
          if (n < 0 || !visibleCtx.IsVisible(n))
          {
            faces.push_back(static_cast<std::int32_t>(c * KeyStride + 2 * f));
            if (shape.Size[f] == 4)
            {
              faces.push_back(static_cast<std::int32_t>(c * KeyStride + 2 * f + 1));
            }
          }
        }
      }
    });
  v.Faces.clear();
  for (const auto& list : perThread)
  {
    v.Faces.insert(v.Faces.end(), list.begin(), list.end());
  }
  v.Faces.shrink_to_fit();
  if (v.Count == nCells)
  {
    // Nothing to skip: walk with the mesh's own boundary and no mask test.
    v.Mask = std::vector<std::uint64_t>();
    v.Faces = std::vector<std::int32_t>();
  }
  v.Valid = true;
  v.Function = this->Function;
  v.FunctionVersion = this->Function->GetVersion();
  this->Statistics.RebuiltVisibility = true;
  this->Statistics.VisibleCells = v.Count;
  return v.Mask.empty() ? nullptr : v.Mask.data();
}

std::vector<std::int64_t> Renderer::LocateEyeFor(
  const View& view, int threads, const std::uint64_t*& visible)
{
  if (view.Type != Projection::Perspective)
  {
    this->Statistics.EyeCell = -1;
    return {};
  }
  std::vector<std::int64_t> found = this->LocateEye(threads);
  this->Statistics.EyeCell = found.empty() ? -1 : found.front();
  // Group them by face adjacency: cells of one part around the eye (on a face, edge or
  // vertex) are face-connected through cells holding it; unconnected parts overlapping at the
  // eye form separate groups, and each gets its walk. Groups are separated by -1.
  const std::size_t n = found.size();
  std::vector<std::size_t> root(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    root[k] = k;
  }
  auto find = [&root](std::size_t k)
  {
    while (root[k] != k)
    {
      k = root[k] = root[root[k]];
    }
    return k;
  };
  for (std::size_t k = 0; k < n; ++k)
  {
    const int faces = GetShapeFaces(this->Mesh->GetCellShape(found[k]))->Faces;
    for (int f = 0; f < faces; ++f)
    {
      const std::int64_t other = this->Mesh->GetNeighbor(found[k], f);
      const auto it = std::lower_bound(found.begin(), found.end(), other);
      if (other >= 0 && it != found.end() && *it == other)
      {
        root[find(k)] = find(static_cast<std::size_t>(it - found.begin()));
      }
    }
  }
  std::vector<std::int64_t> cells;
  for (std::size_t g = 0; g < n; ++g)
  {
    if (find(g) != g)
    {
      continue;
    }
    if (!cells.empty())
    {
      cells.push_back(-1);
    }
    for (std::size_t k = 0; k < n; ++k)
    {
      if (find(k) == g)
      {
        cells.push_back(found[k]);
      }
    }
  }
  // An eye in (or on the boundary of) a skipped cell: the rays start there, in cells the walk
  // may not enter, and reach the visible ones through faces through the eye, which are never
  // entries. Skip nothing this frame (the image is the same).
  for (std::int64_t c : cells)
  {
    if (visible && c >= 0 && !MaskBit(visible, c))
    {
      visible = nullptr;
      this->Statistics.VisibleCells = -1;
      break;
    }
  }
  return cells;
}

std::vector<std::int64_t> Renderer::LocateEye(int threads) const
{
  // Cheap rejection first: outside the points' bounding box the eye is in no cell.
  const std::int64_t nPoints = this->Mesh->GetNumberOfPoints();
  double lo[3] = { Infinity, Infinity, Infinity }, hi[3] = { -Infinity, -Infinity, -Infinity };
  for (std::int64_t p = 0; p < nPoints; ++p)
  {
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = std::min(lo[k], this->ViewPoints[3 * p + k]);
      hi[k] = std::max(hi[k], this->ViewPoints[3 * p + k]);
    }
  }
  for (int k = 0; k < 3; ++k)
  {
    if (!(lo[k] <= 0.0 && 0.0 <= hi[k]))
    {
      return {};
    }
  }
  // The cells that contain the eye (exact tests, boundary included), in id order. A
  // tetrahedron holds it when it is on the inner side of (or on) each face. Other cells may be
  // non-convex: the forward ray from the eye (u = v = 0, the walk's predicates) crosses
  // their surface an odd number of times in front of the eye when it is inside, and meets it
  // at depth 0 when it is on the surface.
  const Context ctx = MakeContext(this->Mesh, this->ViewPoints.data(), this->ScalarsF,
    this->ScalarsD, this->CellScalars, this->Function, RenderOptions(), nullptr,
    Projection::Perspective, this->PointsF, this->PointsD);
  const std::int64_t nCells = this->Mesh->GetNumberOfCells();
  std::vector<std::vector<std::int64_t>> found(threads);
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      const double origin[3] = { 0.0, 0.0, 0.0 };
      PredicateCounters counters;
      for (std::int64_t c = begin; c < end; ++c)
      {
        const std::int64_t* cp = ctx.CellPoints(c);
        const int shape = ctx.Shape(c);
        const ShapeFaces& faces = *GetShapeFaces(shape);
        bool inside = true;
        for (int a = 0; a < 3 && inside; ++a)
        {
          double lo = Infinity, hi = -Infinity;
          for (int k = 0; k < faces.Points; ++k)
          {
            lo = std::min(lo, ctx.ViewPoint(cp[k])[a]);
            hi = std::max(hi, ctx.ViewPoint(cp[k])[a]);
          }
          inside = lo <= 0.0 && 0.0 <= hi;
        }
        if (inside && shape == ShapeTetra)
        {
          for (int f = 0; f < 4 && inside; ++f)
          {
            const double* a = ctx.ViewPoint(cp[TetFaceVertices[f][0]]);
            const double* b = ctx.ViewPoint(cp[TetFaceVertices[f][1]]);
            const double* d = ctx.ViewPoint(cp[TetFaceVertices[f][2]]);
            const int orientation = Orient3DSign(a, b, d, ctx.ViewPoint(cp[f]));
            const int sign = Orient3DSign(a, b, d, origin);
            inside = orientation != 0 && (sign == 0 || sign == orientation);
          }
        }
        else if (inside)
        {
          int ahead = 0;
          bool onSurface = false;
          for (int t = 0; t < 2 * faces.Faces && !onSurface; ++t)
          {
            std::int64_t ids[3];
            if (!CellTriangleIds(ctx, c, t, ids))
            {
              continue;
            }
            int s[3];
            for (int k = 0; k < 3; ++k)
            {
              const std::int64_t a = ids[k], b = ids[(k + 1) % 3];
              double value;
              s[k] = PerspectiveRay{ 0.0, 0.0 }.Side(
                ctx.ViewPoint(a), ctx.ViewPoint(b), a, b, value, counters);
            }
            if (s[0] != s[1] || s[1] != s[2])
            {
              continue;
            }
            double det;
            const int detSign =
              Det3Sign(ctx.ViewPoint(ids[0]), ctx.ViewPoint(ids[1]), ctx.ViewPoint(ids[2]), det);
            onSurface = detSign == 0;
            ahead += detSign == s[0] ? 1 : 0;
          }
          inside = onSurface || ahead % 2 == 1;
        }
        if (inside)
        {
          found[thread].push_back(c);
        }
      }
    });
  std::vector<std::int64_t> cells;
  for (const auto& list : found)
  {
    cells.insert(cells.end(), list.begin(), list.end());
  }
  return cells;
}

bool Renderer::TraceRay(const View& view, const RenderOptions& options, int i, int j,
  std::vector<RaySegment>& segments, double rgba[4], double& pathLength)
{
  segments.clear();
  pathLength = 0.0;
  if (!this->Prepare(view, options))
  {
    return false;
  }
  if (i < 0 || j < 0 || i >= view.Width || j >= view.Height)
  {
    this->ErrorMessage = "pixel outside the image";
    return false;
  }
  Context ctx = MakeContext(this->Mesh, this->ViewPoints.data(), this->ScalarsF, this->ScalarsD,
    this->CellScalars, this->Function, options, this->Cache.get(), view.Type, this->PointsF,
    this->PointsD);
  ctx.Visible = this->UpdateVisibility(options.SkipEmptyCells, 1);
  const std::vector<std::int64_t> eyeCells = this->LocateEyeFor(view, 1, ctx.Visible);
  if (ctx.Cache && !SameView(ctx.Cache->RecordsView, view))
  {
    ctx.Cache->Clear();
    ctx.Cache->RecordsView = view;
  }
  ThreadScratch scratch;
  RayAccumulator acc;
  bool ok = true;
  auto trace = [&](auto rayTag)
  {
    using Ray = decltype(rayTag);
    const Ray ray = MakeRay<Ray>(view, i, j);
    std::vector<Entry> entries;
    for (std::int32_t cellFace : this->EntryFaces(ctx.Visible))
    {
      FrontFace ff;
      Entry entry;
      if (MakeFrontFace(ctx, view, cellFace, false, ff) &&
        EntryTest(ctx, ray, ff, entry, scratch.Counters))
      {
        entry.Pixel = 0;
        entries.push_back(entry);
      }
    }
    std::sort(entries.begin(), entries.end(), EntryLess);
    scratch.Stats.Entries = entries.size();
    const double tLimit = options.DepthLimit
      ? options.DepthLimit[static_cast<std::int64_t>(j) * view.Width + i]
      : Infinity;
    RayWalker<Ray> walker(ctx, ray, scratch.Counters, scratch.Stats, &segments);
    ok = walker.Run(
      entries.data(), static_cast<int>(entries.size()), tLimit, acc, pathLength, &eyeCells);
  };
  if (view.Type == Projection::Parallel)
  {
    trace(OrthoRay{ 0, 0 });
  }
  else
  {
    trace(PerspectiveRay{ 0, 0 });
  }
  AddStatistics(this->Statistics, scratch);
  rgba[0] = acc.Color[0];
  rgba[1] = acc.Color[1];
  rgba[2] = acc.Color[2];
  rgba[3] = acc.Alpha;
  if (!ok)
  {
    this->ErrorMessage = "the ray was lost";
  }
  return ok;
}

} // namespace meray
