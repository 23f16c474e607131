#include "Renderer.h"

#include "Parallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace meray
{
namespace
{
constexpr double Infinity = std::numeric_limits<double>::infinity();
constexpr int MaxActiveWalks = 8;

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
  // Edge sides are always evaluated from the lower vertex id, so both cells sharing an edge
  // compute bit-identical values, not just identical signs.
  int Side(const double* a, const double* b, std::int64_t ia, std::int64_t ib, double& value,
    PredicateCounters& counters) const
  {
    if (ia < ib)
    {
      return OrthoSide(a, b, ia, ib, this->Ox, this->Oy, value, counters);
    }
    const int sign = OrthoSide(b, a, ib, ia, this->Ox, this->Oy, value, counters);
    value = -value;
    return -sign;
  }
};

// A perspective ray from the eye (origin) with direction (U, V, 1).
struct PerspectiveRay
{
  double U, V;
  double LengthScale() const { return std::sqrt(this->U * this->U + this->V * this->V + 1.0); }
  double MinimumDepth() const { return 0.0; }
  int Side(const double* a, const double* b, std::int64_t ia, std::int64_t ib, double& value,
    PredicateCounters& counters) const
  {
    if (ia < ib)
    {
      return PerspectiveSide(a, b, ia, ib, this->U, this->V, value, counters);
    }
    const int sign = PerspectiveSide(b, a, ib, ia, this->U, this->V, value, counters);
    value = -value;
    return -sign;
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
  FaceEmpty = 0,
  FaceWriting = 1,
  FaceReady = 2,
  FaceDegenerate = 3 // parallel to the rays or behind the eye: use barycentric weights
};
} // namespace

// ---------------------------------------------------------------------------------------------
// ME face cache: a face is numbered by its owner (the lower id of its two cells, or its only
// cell), through a per-cell prefix count of owned faces. Records live in chunks allocated the
// first time a face of the chunk is needed; a one-byte state per face publishes each record.
struct Renderer::FaceCache
{
  static constexpr std::int64_t ChunkSize = 1024;

  const TetMesh* Mesh = nullptr;
  std::vector<std::int32_t> FaceBase;
  std::int64_t NumberOfFaces = 0;
  std::unique_ptr<std::atomic<std::uint8_t>[]> State;
  std::unique_ptr<std::atomic<FaceRecord*>[]> Chunks;
  std::int64_t NumberOfChunks = 0;
  std::atomic<std::int64_t> AllocatedChunks{ 0 };
  std::atomic<std::int64_t> Filled{ 0 };  // faces with a record
  std::atomic<std::int64_t> Touched{ 0 }; // faces with a record or found degenerate
  View RecordsView;                       // the view the stored records were computed for

  ~FaceCache() { this->FreeChunks(); }

  bool Owns(std::int64_t cell, int face) const
  {
    const std::int32_t n = this->Mesh->GetNeighbor(cell, face);
    return n < 0 || n > cell;
  }

  void Build(const TetMesh* mesh)
  {
    this->Mesh = mesh;
    const std::int64_t nCells = mesh->GetNumberOfCells();
    this->FaceBase.resize(nCells);
    std::int64_t count = 0;
    for (std::int64_t c = 0; c < nCells; ++c)
    {
      this->FaceBase[c] = static_cast<std::int32_t>(count);
      for (int f = 0; f < 4; ++f)
      {
        count += this->Owns(c, f) ? 1 : 0;
      }
    }
    this->NumberOfFaces = count;
    this->State.reset(new std::atomic<std::uint8_t>[count]);
    for (std::int64_t k = 0; k < count; ++k)
    {
      this->State[k].store(FaceEmpty, std::memory_order_relaxed);
    }
    this->NumberOfChunks = (count + ChunkSize - 1) / ChunkSize;
    this->Chunks.reset(new std::atomic<FaceRecord*>[this->NumberOfChunks]);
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

  void Clear()
  {
    this->FreeChunks();
    for (std::int64_t k = 0; k < this->NumberOfFaces; ++k)
    {
      this->State[k].store(FaceEmpty, std::memory_order_relaxed);
    }
    this->Filled = 0;
    this->Touched = 0;
  }

  std::int64_t Slot(std::int64_t cell, int face) const
  {
    std::int64_t owner = cell;
    int ownerFace = face;
    const std::int32_t n = this->Mesh->GetNeighbor(cell, face);
    if (n >= 0 && n < cell)
    {
      owner = n;
      for (int f = 0; f < 4; ++f)
      {
        if (this->Mesh->GetNeighbor(n, f) == cell)
        {
          ownerFace = f;
          break;
        }
      }
    }
    std::int64_t slot = this->FaceBase[owner];
    for (int f = 0; f < ownerFace; ++f)
    {
      slot += this->Owns(owner, f) ? 1 : 0;
    }
    return slot;
  }

  FaceRecord* Record(std::int64_t slot)
  {
    std::atomic<FaceRecord*>& chunk = this->Chunks[slot / ChunkSize];
    FaceRecord* records = chunk.load(std::memory_order_acquire);
    if (records == nullptr)
    {
      auto* fresh = new FaceRecord[ChunkSize];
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
    return records + slot % ChunkSize;
  }

  std::size_t Bytes() const
  {
    return this->FaceBase.capacity() * sizeof(std::int32_t) +
      static_cast<std::size_t>(this->NumberOfFaces) +
      static_cast<std::size_t>(this->NumberOfChunks) * sizeof(void*) +
      static_cast<std::size_t>(this->AllocatedChunks.load()) * ChunkSize * sizeof(FaceRecord);
  }
};

// ---------------------------------------------------------------------------------------------
namespace
{
// 16 bytes: cell faces fit 32 bits (TetMesh caps the cell count), pixel indices 16 bits.
struct FrontFace
{
  std::int32_t CellFace;
  std::uint16_t I0, I1, J0, J1; // inclusive pixel bounds
  std::int8_t Omega;            // sign a ray must cross the face with to enter the cell
};

// A ray's crossing of a boundary face into the mesh. Kept small (32 bytes): the walk
// recomputes the face's three edge sides when it starts from it (the same canonical
// evaluations, so the same values).
struct Entry
{
  std::int32_t Pixel;
  std::int32_t Sigma;
  double T, S;
  std::int64_t CellFace; // cell * 4 + local face
};

// Everything a ray needs, shared read-only by all threads of a frame.
struct Context
{
  const std::int64_t* Connectivity;
  const std::int32_t* Neighbors;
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

  double Scalar(std::int64_t k) const
  {
    return this->ScalarsF ? static_cast<double>(this->ScalarsF[k]) : this->ScalarsD[k];
  }
};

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
  // |e1x e2y| + |e1y e2x| over |det|; beyond 1e6 x eps the depths come from the barycentric
  // weights instead (TestRobustness: a 1e-10-wide column was 3.9e-8 too long in ME).
  if (!(std::fabs(det) * 1e6 > std::fabs(e1x * e2y) + std::fabs(e1y * e2x)))
  {
    return FaceDegenerate;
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
    int ExitFace;         // local index of the exit face in Cell
    ScalarSample Sample0; // transfer function at the current position
  };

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
      // The perturbed ray passes through one of them (any, on a shared face or vertex).
      bool started = false;
      for (std::size_t k = 0; k < eyeCells->size() && !started; ++k)
      {
        started = this->StartInside((*eyeCells)[k], walks[0]);
      }
      // The eye on the boundary, looking out: this ray starts outside, at its entries.
      active = started ? 1 : 0;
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
        this->Integrate(w, w.T1, scale, acc, length);
        if (!this->Step(w, ok))
        {
          active = 0;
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

  bool Start(const Entry& e, Walk& w)
  {
    w.Cell = e.CellFace / 4;
    const int face = static_cast<int>(e.CellFace % 4);
    const std::int64_t* cp = this->Ctx.Connectivity + 4 * w.Cell;
    const double* vp = this->Ctx.ViewPoints;
    for (int k = 0; k < 3; ++k)
    {
      w.Ids[k] = cp[TetFaceVertices[face][k]];
    }
    for (int k = 0; k < 3; ++k)
    {
      const std::int64_t a = w.Ids[k], b = w.Ids[(k + 1) % 3];
      this->R.Side(vp + 3 * a, vp + 3 * b, a, b, w.Values[k], this->Counters);
    }
    w.Sigma = e.Sigma;
    w.T0 = e.T;
    w.S0 = e.S;
    w.Sample0.Interval = -1;
    if (!this->Ctx.CellScalars)
    {
      SampleTransferFunction(*this->Ctx.Function, w.S0, -1, w.Sample0);
    }
    return this->FindExit(w);
  }

  // Starts a walk at the eye (the origin of the perspective frame) inside `cell`. The line of
  // the ray crosses two faces of the cell: the one it enters through going forward (its
  // crossing sign equals the cell's orientation seen from that face, exactly as for boundary
  // entry faces) is taken as the entry face, and FindExit chooses the other with the same
  // predicates as every other step. Depths are not compared: with the eye on a vertex both
  // crossings are at t = 0.
  bool StartInside(std::int64_t cell, Walk& w)
  {
    const std::int64_t* cp = this->Ctx.Connectivity + 4 * cell;
    const double* vp = this->Ctx.ViewPoints;
    int best = -1;
    double values[4][3];
    int sigmas[4];
    for (int f = 0; f < 4 && best < 0; ++f)
    {
      const std::int64_t ids[3] = { cp[TetFaceVertices[f][0]], cp[TetFaceVertices[f][1]],
        cp[TetFaceVertices[f][2]] };
      int s[3];
      for (int k = 0; k < 3; ++k)
      {
        const std::int64_t a = ids[k], b = ids[(k + 1) % 3];
        s[k] = this->R.Side(vp + 3 * a, vp + 3 * b, a, b, values[f][k], this->Counters);
      }
      if (s[0] != s[1] || s[1] != s[2])
      {
        continue;
      }
      const int omega =
        Orient3DSign(vp + 3 * ids[0], vp + 3 * ids[1], vp + 3 * ids[2], vp + 3 * cp[f]);
      if (omega != 0 && s[0] == omega)
      {
        sigmas[f] = s[0];
        best = f;
      }
    }
    if (best < 0)
    {
      return false;
    }
    w.Cell = cell;
    for (int k = 0; k < 3; ++k)
    {
      w.Ids[k] = cp[TetFaceVertices[best][k]];
      w.Values[k] = values[best][k];
    }
    w.Sigma = sigmas[best];
    w.T0 = 0.0;
    // The scalar at the eye: barycentric weights are the volumes with the eye replacing each
    // vertex (signed like the cell's own volume).
    w.S0 = 0.0;
    w.Sample0.Interval = -1;
    if (!this->Ctx.CellScalars)
    {
      const double origin[3] = { 0.0, 0.0, 0.0 };
      double weights[4], total = 0.0;
      for (int i = 0; i < 4; ++i)
      {
        const double* q[4];
        for (int k = 0; k < 4; ++k)
        {
          q[k] = k == i ? origin : vp + 3 * cp[k];
        }
        const double* p0 = q[0];
        const double ax = q[1][0] - p0[0], ay = q[1][1] - p0[1], az = q[1][2] - p0[2];
        const double bx = q[2][0] - p0[0], by = q[2][1] - p0[1], bz = q[2][2] - p0[2];
        const double cx = q[3][0] - p0[0], cy = q[3][1] - p0[1], cz = q[3][2] - p0[2];
        weights[i] = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
        total += weights[i];
      }
      for (int i = 0; i < 4; ++i)
      {
        w.S0 += (total != 0.0 ? weights[i] / total : 0.25) * this->Ctx.Scalar(cp[i]);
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
    if (w.Next < 0)
    {
      return false;
    }
    w.Cell = w.Next;
    std::copy(w.NextIds, w.NextIds + 3, w.Ids);
    std::copy(w.NextValues, w.NextValues + 3, w.Values);
    w.T0 = w.T1;
    w.S0 = w.S1;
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
      if (this->Trace && until >= w.T1)
      {
        // Zero-length cells are part of the walk too (adjacency checks need every cell).
        this->Trace->push_back(RaySegment{ w.Cell, w.T0, w.T0, w.S0, w.S0 });
      }
      return;
    }
    const TransferFunction& tf = *this->Ctx.Function;
    double sEnd;
    ScalarSample end;
    if (this->Ctx.CellScalars)
    {
      const double cellScalar = this->Ctx.Scalar(w.Cell);
      if (w.Sample0.Interval < 0 || w.Sample0.S != cellScalar)
      {
        SampleTransferFunction(tf, cellScalar, w.Sample0.Interval, w.Sample0);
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
      SampleTransferFunction(tf, sEnd, w.Sample0.Interval, end);
    }
    const double sBegin = w.Sample0.S;
    const double segment = (until - w.T0) * scale;
    IntegrateSamples(this->Ctx.Integrator, tf, w.Sample0, end, segment, acc);
    w.Sample0 = end;
    length += segment;
    if (this->Trace)
    {
      this->Trace->push_back(RaySegment{ w.Cell, w.T0, until, sBegin, sEnd });
    }
    w.T0 = until;
    w.S0 = sEnd;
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

  // Chooses the exit face of w.Cell for a ray that entered through w.Ids, and the exit point.
  bool FindExit(Walk& w)
  {
    const std::int64_t* cell = this->Ctx.Connectivity + 4 * w.Cell;
    int apex = -1;
    for (int a = 0; a < 4; ++a)
    {
      if (cell[a] != w.Ids[0] && cell[a] != w.Ids[1] && cell[a] != w.Ids[2])
      {
        apex = a;
        break;
      }
    }
    if (apex < 0)
    {
      return false;
    }
    const std::int64_t p = cell[apex];
    const double* vp = this->Ctx.ViewPoints;
    const double* pp = vp + 3 * p;
    int e[3];
    double ve[3];
    for (int k = 0; k < 3; ++k)
    {
      e[k] = this->R.Side(vp + 3 * w.Ids[k], pp, w.Ids[k], p, ve[k], this->Counters);
    }
    // Candidate face k is (X_k, X_k+1, P); its edges X_k->X_k+1 (sign sigma), X_k+1->P and
    // P->X_k. The line crosses it iff all three signs agree: e[k+1] == sigma, e[k] != sigma.
    const int sigma = w.Sigma;
    int k = -1;
    for (int c = 0; c < 3; ++c)
    {
      if (e[(c + 1) % 3] == sigma && e[c] != sigma)
      {
        k = c;
        break;
      }
    }
    if (k < 0)
    {
      return false;
    }
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    const std::int64_t a = w.Ids[k], b = w.Ids[k1];
    // The exit face is opposite the entry vertex left out, X_k+2.
    int exitFace = 0;
    while (exitFace < 4 && cell[exitFace] != w.Ids[k2])
    {
      ++exitFace;
    }
    if (exitFace == 4)
    {
      return false; // the entry face is not a face of this cell: broken topology
    }
    w.ExitFace = exitFace;
    w.Next = this->Ctx.Neighbors[4 * w.Cell + exitFace];
    w.NextIds[0] = a;
    w.NextIds[1] = b;
    w.NextIds[2] = p;
    w.NextValues[0] = w.Values[k];
    w.NextValues[1] = ve[k1];
    w.NextValues[2] = -ve[k];
    const double* pa = vp + 3 * a;
    const double* pb = vp + 3 * b;
    w.TMax = std::max(std::max(pa[2], pb[2]), std::max(pp[2], vp[3 * w.Ids[k2] + 2]));
    // Barycentric weights of the exit point: each vertex weighs the opposite edge's side.
    const double la = std::max(0.0, sigma * ve[k1]);
    const double lb = std::max(0.0, -sigma * ve[k]);
    const double lc = std::max(0.0, sigma * w.Values[k]);
    const double sum = la + lb + lc;
    const bool weighted = sum > 0.0 && std::isfinite(sum);
    const double inverse = weighted ? 1.0 / sum : 0.0;
    if (this->Ctx.CellScalars)
    {
      w.S1 = 0.0;
    }
    else if (weighted)
    {
      w.S1 =
        (la * this->Ctx.Scalar(a) + lb * this->Ctx.Scalar(b) + lc * this->Ctx.Scalar(p)) * inverse;
    }
    else
    {
      w.S1 = w.S0;
    }
    if (!this->Ctx.Cache || !this->CachedExit(w, a, b, p))
    {
      // A face parallel to the ray (crossed only symbolically) adds no length in this cell.
      w.T1 = weighted ? (la * pa[2] + lb * pb[2] + lc * pp[2]) * inverse : w.T0;
    }
    w.T1 = std::min(std::max(w.T1, w.T0), std::max(w.TMax, w.T0));
    return true;
  }

  // ME: exit depth from the cached face record (creating it if needed).
  bool CachedExit(Walk& w, std::int64_t a, std::int64_t b, std::int64_t c)
  {
    Renderer::FaceCache& cache = *this->Ctx.Cache;
    const std::int64_t slot = cache.Slot(w.Cell, w.ExitFace);
    std::atomic<std::uint8_t>& state = cache.State[slot];
    std::uint8_t current = state.load(std::memory_order_acquire);
    FaceRecord local;
    const FaceRecord* record = nullptr;
    const std::int64_t ids[3] = { a, b, c };
    if (current == FaceReady)
    {
      record = cache.Record(slot);
    }
    else if (current == FaceDegenerate)
    {
      return false;
    }
    else
    {
      // Compute it here; publish it unless another thread is already doing so. The values do
      // not depend on which thread computes them, so images are thread-count independent.
      const FaceState computed = ComputeFaceRecord(this->Ctx, ids, local);
      std::uint8_t expected = FaceEmpty;
      if (current == FaceEmpty &&
        state.compare_exchange_strong(expected, FaceWriting, std::memory_order_acq_rel))
      {
        if (computed == FaceReady)
        {
          *cache.Record(slot) = local;
          ++cache.Filled;
        }
        ++cache.Touched;
        state.store(computed, std::memory_order_release);
      }
      if (computed != FaceReady)
      {
        return false;
      }
      record = &local;
    }
    const std::int64_t anchor = std::min(a, std::min(b, c));
    const double* q = this->Ctx.ViewPoints + 3 * anchor;
    if constexpr (std::is_same<Ray, OrthoRay>::value)
    {
      const OrthoRay& ray = this->R;
      w.T1 = q[2] + record->G[0] * (ray.Ox - q[0]) + record->G[1] * (ray.Oy - q[1]);
    }
    else
    {
      const PerspectiveRay& ray = this->R;
      const double inverse =
        1.0 / q[2] + record->G[0] * (ray.U - q[0] / q[2]) + record->G[1] * (ray.V - q[1] / q[2]);
      if (!(inverse > 0.0))
      {
        return false;
      }
      w.T1 = 1.0 / inverse;
    }
    return std::isfinite(w.T1);
  }

private:
  const Context& Ctx;
  const Ray& R;
  PredicateCounters& Counters;
  FrameStatistics& Stats;
  std::vector<RaySegment>* Trace;
};
} // namespace

// ---------------------------------------------------------------------------------------------
struct Renderer::FrameSetup
{
  std::vector<FrontFace> Faces;
  std::vector<std::int32_t> TileOffsets;
  std::vector<std::int32_t> TileFaces;
  int TilesX = 0, TilesY = 0, Tile = 16;
};

Renderer::Renderer()
  : Setup(new FrameSetup)
{
}

Renderer::~Renderer() = default;

void Renderer::SetMesh(const TetMesh* mesh)
{
  this->Mesh = mesh;
  this->ViewValid = false;
  this->Cache.reset();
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
  if (this->Cache)
  {
    this->Cache->Clear();
  }
}

void Renderer::ScalarsModified()
{
  // Face records hold geometry only (exit scalars come from the barycentric weights), so a
  // new scalar array or transfer function keeps them.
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

std::int64_t Renderer::GetCachedFaceCount() const
{
  return this->Cache ? this->Cache->Filled.load() : 0;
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
  const std::int64_t cell = ff.CellFace / 4;
  const int face = static_cast<int>(ff.CellFace % 4);
  const std::int64_t* cp = ctx.Connectivity + 4 * cell;
  const std::int64_t ids[3] = { cp[TetFaceVertices[face][0]], cp[TetFaceVertices[face][1]],
    cp[TetFaceVertices[face][2]] };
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
  const std::int64_t* cp = ctx.Connectivity + 4 * (cellFace / 4);
  const int f = static_cast<int>(cellFace % 4);
  const double* a = ctx.ViewPoints + 3 * cp[TetFaceVertices[f][0]];
  const double* b = ctx.ViewPoints + 3 * cp[TetFaceVertices[f][1]];
  const double* c = ctx.ViewPoints + 3 * cp[TetFaceVertices[f][2]];
  const double* d = ctx.ViewPoints + 3 * cp[f];
  const int omega = Orient3DSign(a, b, c, d);
  if (omega == 0)
  {
    return false; // a flat boundary cell: rays enter through its neighbours
  }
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
  total.Predicates.Evaluations += s.Counters.Evaluations;
  total.Predicates.ExactCalls += s.Counters.ExactCalls;
  total.Predicates.SymbolicTies += s.Counters.SymbolicTies;
  total.EntryBytes += s.PeakEntryBytes;
}
} // namespace

bool Renderer::Prepare(const View& view, const RenderOptions& options)
{
  this->ErrorMessage.clear();
  if (!this->Mesh || this->Mesh->GetNeighbors().empty())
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

  Context ctx{ this->Mesh->GetConnectivity(), this->Mesh->GetNeighbors().data(),
    this->Mesh->GetNumberOfCells(), this->ViewPoints.data(), this->ScalarsF, this->ScalarsD,
    this->CellScalars, this->Function, options.Integrator, options.MaxOpacity,
    options.Mode == TraversalMode::ME ? this->Cache.get() : nullptr, view.Type };

  // ME: a new view updates the parameters of the faces already cached, in place (the cache
  // may also have been left behind by EME frames in between).
  if (ctx.Cache && ctx.Cache->Touched > 0 && !SameView(ctx.Cache->RecordsView, view))
  {
    this->Statistics.UpdatedFaceCache = true;
    FaceCache& cache = *ctx.Cache;
    ParallelForBlocks(this->Mesh->GetNumberOfCells(), threads,
      [&](std::int64_t begin, std::int64_t end, int)
      {
        for (std::int64_t c = begin; c < end; ++c)
        {
          const std::int64_t* cp = ctx.Connectivity + 4 * c;
          std::int64_t slot = cache.FaceBase[c];
          for (int f = 0; f < 4; ++f)
          {
            if (!cache.Owns(c, f))
            {
              continue;
            }
            const std::uint8_t state = cache.State[slot].load(std::memory_order_relaxed);
            if (state == FaceReady || state == FaceDegenerate)
            {
              const std::int64_t ids[3] = { cp[TetFaceVertices[f][0]], cp[TetFaceVertices[f][1]],
                cp[TetFaceVertices[f][2]] };
              FaceRecord record;
              const FaceState computed = ComputeFaceRecord(ctx, ids, record);
              if (computed == FaceReady)
              {
                *cache.Record(slot) = record;
              }
              if (computed != state)
              {
                cache.Filled += computed == FaceReady ? 1 : -1;
              }
              cache.State[slot].store(computed, std::memory_order_relaxed);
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
  const std::vector<std::int32_t>& boundary = this->Mesh->GetBoundaryFaces();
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

  // A perspective eye inside the mesh: every ray starts in the cell holding it.
  const std::vector<std::int64_t> eyeCells =
    view.Type == Projection::Perspective ? this->LocateEye(threads) : std::vector<std::int64_t>();
  this->Statistics.EyeCell = eyeCells.empty() ? -1 : eyeCells.front();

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
  // The cells that contain the eye (exact orientation tests, boundary included), in id order.
  const std::int64_t nCells = this->Mesh->GetNumberOfCells();
  std::vector<std::vector<std::int64_t>> found(threads);
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      const double origin[3] = { 0.0, 0.0, 0.0 };
      for (std::int64_t c = begin; c < end; ++c)
      {
        const std::int64_t* cp = this->Mesh->GetCellPoints(c);
        const double* q[4] = { &this->ViewPoints[3 * cp[0]], &this->ViewPoints[3 * cp[1]],
          &this->ViewPoints[3 * cp[2]], &this->ViewPoints[3 * cp[3]] };
        const int orientation = Orient3DSign(q[0], q[1], q[2], q[3]);
        if (orientation == 0)
        {
          continue;
        }
        bool inside = true;
        for (int i = 0; i < 4 && inside; ++i)
        {
          const double* r[4] = { q[0], q[1], q[2], q[3] };
          r[i] = origin;
          const int sign = Orient3DSign(r[0], r[1], r[2], r[3]);
          inside = sign == 0 || sign == orientation;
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
  Context ctx{ this->Mesh->GetConnectivity(), this->Mesh->GetNeighbors().data(),
    this->Mesh->GetNumberOfCells(), this->ViewPoints.data(), this->ScalarsF, this->ScalarsD,
    this->CellScalars, this->Function, options.Integrator, options.MaxOpacity,
    options.Mode == TraversalMode::ME ? this->Cache.get() : nullptr, view.Type };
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
    for (std::int32_t cellFace : this->Mesh->GetBoundaryFaces())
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
    const std::vector<std::int64_t> eyeCells =
      view.Type == Projection::Perspective ? this->LocateEye(1) : std::vector<std::int64_t>();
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
