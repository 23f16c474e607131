/**
 * @file RayWalker.h
 * @brief The walk of one ray through the mesh: from its sorted entries (and from the eye when
 * it is inside), cell by cell to face neighbours, several walks at once where unconnected parts
 * overlap, until the ray is opaque, at its depth limit or out of entries (internal to the
 * renderer).
 */
#ifndef meray_RayWalker_h
#define meray_RayWalker_h

#include "CellExits.h"
#include "CompilerHints.h"
#include "FrameSetup.h"
#include "SegmentIntegration.h"
#include "Walk.h"
#include "WalkContext.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace meray
{
namespace detail
{

// Walks at once along one ray (unconnected parts overlapping in depth) held without
// allocating; a ray through more overlapping parts moves its walks to the heap.
constexpr int InlineWalks = 8;

// Whether a walk goes on into `next` (-1: out of the mesh) given the visible-cell mask.
MERAY_ALWAYS_INLINE bool IsWalkable(const std::uint64_t* visible, std::int64_t next)
{
  return next >= 0 && IsVisibleCell(visible, next);
}

// Integrate(w, w.T1, ...) for a tetrahedron, RunTetra's step: the scalar is linear up to the
// exit. The vectorised walk's lanes call it too, each with its own sample and accumulator.
MERAY_ALWAYS_INLINE void IntegrateTetraCell(const TransferFunction& tf, IntegratorType integrator,
  const PreIntegrationTable* table, double t0, double t1, double s1, double scale,
  ScalarSample& sample, RayAccumulator& acc, double& walked)
{
  if (t1 > t0)
  {
    const double segment = (t1 - t0) * scale;
    IntegrateLinearScalar(tf, integrator, table, s1, segment, sample, acc);
    walked += segment;
  }
  else
  {
    JumpToScalar(tf, s1, sample);
  }
}

// The state of Run's loop for one ray (its walks, next entry, budget), so that the loop can
// stop and go on (RayWalker::Begin, Continue, Resume). Not copyable: Walks may point into it.
struct RunState
{
  RunState() = default;
  RunState(const RunState&) = delete;
  RunState& operator=(const RunState&) = delete;
  const Entry* Entries = nullptr;
  int Count = 0;
  double TStart = 0.0, TLimit = 0.0, Scale = 1.0;
  std::int64_t Budget = 0;
  Walk Inline[InlineWalks];
  std::vector<Walk> HeapWalks;
  Walk* Walks = Inline;
  int Capacity = InlineWalks;
  int Active = 0, Next = 0;
  bool Ok = true;
};

// Room for one more walk, kept where it was: only the storage moves.
inline void ReserveOne(RunState& s)
{
  if (s.Active < s.Capacity)
  {
    return;
  }
  std::vector<Walk> grown(2 * static_cast<std::size_t>(s.Capacity));
  std::copy(s.Walks, s.Walks + s.Active, grown.begin());
  s.HeapWalks.swap(grown);
  s.Walks = s.HeapWalks.data();
  s.Capacity *= 2;
}

template <class Ray>
class RayWalker
{
public:
  // `trace`, if not null, receives the ray's segments in compositing order.
  RayWalker(const Context& ctx, const Ray& ray, PredicateCounters& counters, FrameStatistics& stats,
    std::vector<RaySegment>* trace)
    : Ctx(ctx)
    , R(ray)
    , Counters(counters)
    , Stats(stats)
    , Trace(trace)
    , Exits(ctx, ray, counters)
    , Segments(ctx, ray, stats, trace)
  {
  }

  // Walks the ray from its sorted entries; returns false if a walk was lost. Only [tStart,
  // tLimit) is integrated: the cells in front of tStart are walked (the walk must reach it
  // through them) but add nothing, as if the ray began there.
  // `eyeCells`: with a perspective eye inside the mesh, the cells holding it (one, or several
  // when it lies exactly on a face, edge or vertex); every ray then starts at t = 0.
  bool Run(const Entry* entries, int count, double tStart, double tLimit, RayAccumulator& acc,
    double& length, const std::vector<std::int64_t>* eyeCells = nullptr)
  {
    RunState s;
    this->Begin(s, entries, count, tStart, tLimit, length, eyeCells);
    this->Continue(s, acc, length, false);
    return s.Ok;
  }

  // Run in parts, for the vectorised walk: Begin starts the ray's walks (at the eye when it is
  // inside); Continue walks on until the ray is done (false), or, with `handOff`, until it
  // stands where Run would call RunTetra (true): walks[0] is then the one walk, and the caller
  // runs RunTetra's loop on it and calls Resume with what RunTetra would have returned.
  void Begin(RunState& s, const Entry* entries, int count, double tStart, double tLimit,
    double& length, const std::vector<std::int64_t>* eyeCells)
  {
    length = 0.0;
    s.Entries = entries;
    // Nothing to integrate: the ray is done before its first entry.
    s.Count = tStart < tLimit ? count : 0;
    s.TStart = tStart;
    s.TLimit = tLimit;
    s.Scale = this->R.LengthScale();
    // A walk visits each cell at most once per entry; anything longer is a stuck walk.
    s.Budget = 4 * this->Ctx.NumberOfCells + 64;
    s.Walks = s.Inline;
    s.Capacity = InlineWalks;
    s.Active = 0;
    s.Next = 0;
    s.Ok = true;
    if (eyeCells && !eyeCells->empty() && tStart < tLimit)
    {
      // Per group of face-connected eye cells (one per part of the mesh holding the eye, -1
      // between groups) the perturbed ray passes through one of them (any, on a shared face
      // or vertex); the eye on a part's boundary, looking out: that part starts at entries.
      bool started = false;
      for (std::size_t k = 0; k <= eyeCells->size(); ++k)
      {
        if (k == eyeCells->size() || (*eyeCells)[k] < 0)
        {
          s.Active += started ? 1 : 0;
          started = false;
          continue;
        }
        if (!started)
        {
          ReserveOne(s);
          started = this->StartInside((*eyeCells)[k], s.Walks[s.Active]);
        }
      }
    }
  }

  bool Continue(RunState& s, RayAccumulator& acc, double& length, bool handOff)
  {
    const Entry* entries = s.Entries;
    const int count = s.Count;
    const double tStart = s.TStart, tLimit = s.TLimit, scale = s.Scale;
    std::int64_t& budget = s.Budget;
    int& active = s.Active;
    int& next = s.Next;
    bool& ok = s.Ok;
    while (acc.Alpha < this->Ctx.MaxOpacity)
    {
      if (--budget < 0)
      {
        ok = false;
        break;
      }
      Walk* walks = s.Walks;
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
        if (w.T0 < tStart)
        {
          // In front of the start (a distributed render's region begins further on).
          if (w.T1 <= tStart && w.T1 < tLimit)
          {
            this->Segments.Skip(w, w.T1);
            active = this->Step(w, ok) ? 1 : 0;
            if (!ok)
            {
              break;
            }
            continue;
          }
          this->Segments.Skip(w, std::min(tStart, tLimit));
        }
        if (w.T1 >= tLimit)
        {
          this->Segments.Integrate(w, tLimit, scale, acc, length);
          break;
        }
        if (this->Ctx.Tetrahedral && !this->Ctx.CellScalars && !this->Trace)
        {
          if (handOff)
          {
            return true;
          }
          active = this->RunTetra(w, tEntry, tLimit, scale, acc, length, budget, ok) ? 1 : 0;
        }
        else
        {
          this->Segments.Integrate(w, w.T1, scale, acc, length);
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
      bool skipping = false;
      for (int k = 0; k < active; ++k)
      {
        tEvent = std::min(tEvent, walks[k].T1);
        skipping = skipping || walks[k].T0 < tStart;
      }
      if (skipping)
      {
        // The walks stand at one depth (each started at an event): up to the start together.
        const double to = std::min(tEvent, tStart);
        for (int k = 0; k < active; ++k)
        {
          this->Segments.Skip(walks[k], to);
        }
        if (to < tEvent)
        {
          continue;
        }
      }
      else if (active == 1)
      {
        this->Segments.Integrate(walks[0], tEvent, scale, acc, length);
      }
      else
      {
        this->Segments.IntegrateOverlap(walks, active, tEvent, scale, acc, length);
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
        ReserveOne(s);
        if (!this->Start(entries[next++], s.Walks[active]))
        {
          ok = false;
          break;
        }
        ++active;
      }
    }
    ClosePiece(acc);
    if (!ok)
    {
      ++this->Stats.LostRays;
    }
    return false;
  }

  // After the caller ran RunTetra's loop on a handed-off walk: `inside` is what RunTetra
  // returned (with s.Ok false if the walk was lost). Goes on as Continue.
  bool Resume(RunState& s, bool inside, RayAccumulator& acc, double& length, bool handOff)
  {
    s.Active = inside ? 1 : 0;
    if (!s.Ok)
    {
      ClosePiece(acc);
      ++this->Stats.LostRays;
      return false;
    }
    return this->Continue(s, acc, length, handOff);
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
    const double maxOpacity = this->Ctx.MaxOpacity;
    const std::uint64_t* visible = this->Ctx.Visible;
    const std::int32_t* records = this->Ctx.CellRecords;
    // The current cell's exit, the next cell's entry, the transfer function where the ray is.
    std::int64_t cell = w.Cell, next = w.Next;
    double t0 = w.T0, s0 = w.S0, t1 = w.T1, s1 = w.S1, tMax = w.TMax;
    int face = w.ExitFace;
    std::int64_t ids[3] = { w.NextIds[0], w.NextIds[1], w.NextIds[2] };
    double values[3] = { w.NextValues[0], w.NextValues[1], w.NextValues[2] };
    RayPoint points[3];
    for (int k = 0; k < 3; ++k)
    {
      points[k] = w.NextPValid ? w.NextP[k] : this->R.Project(this->Ctx.ViewPoint(ids[k]));
    }
    const int sigma = w.NextSigma;
    ScalarSample sample = w.Sample0;
    RayAccumulator accumulated = acc;
    double walked = length;
    std::uint64_t steps = 0;
    bool inside = true;
    for (;;)
    {
      IntegrateTetraCell(tf, integrator, table, t0, t1, s1, scale, sample, accumulated, walked);
      // Step(w, ok).
      ++steps;
      if (!IsWalkable(visible, next))
      {
        inside = false;
        break;
      }
      cell = next;
      t0 = t1;
      s0 = s1;
      TetraExit exit;
      std::int64_t recordPoints[4];
      if (!this->Exits.TetraStep(cell, this->Ctx.TetraPoints(cell, recordPoints), ids, points,
            values, sigma, t0, s0, exit, t1, s1, tMax))
      {
        ok = false;
        inside = false;
        break;
      }
      const int k = exit.K, k1 = Next1[k], k2 = Next2[k];
      face = exit.Face;
      if (records)
      {
        // Fetched while the cell is integrated: the next step's one line.
        next = records[8 * cell + 4 + face];
        __builtin_prefetch(records + 8 * next);
      }
      else
      {
        next = this->Ctx.TetraNeighbor(cell, face);
      }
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
    w.Cell = e.CellFace / this->Ctx.KeyStride;
    const int t = static_cast<int>(e.CellFace % this->Ctx.KeyStride);
    if (!CellTriangleIds(this->Ctx, w.Cell, t, w.Ids))
    {
      return false;
    }
    for (int k = 0; k < 3; ++k)
    {
      w.P[k] = this->R.Project(this->Ctx.ViewPoint(w.Ids[k]));
    }
    w.PValid = true;
    for (int k = 0; k < 3; ++k)
    {
      const int k1 = (k + 1) % 3;
      const std::int64_t a = w.Ids[k], b = w.Ids[k1];
      this->R.Side(w.P[k], w.P[k1], this->Ctx.ViewPoint(a), this->Ctx.ViewPoint(b), a, b,
        w.Values[k], this->Counters);
    }
    w.Sigma = e.Sigma;
    w.T0 = e.T;
    w.S0 = e.S;
    w.RValid = false;
    if (!this->Ctx.Tetrahedral)
    {
      this->Exits.RecordCrossing(w.Ids, w.Cell);
    }
    w.Sample0.Interval = -1;
    if (!this->Ctx.CellScalars)
    {
      SampleTransferFunction(*this->Ctx.Function, w.S0, -1, w.Sample0);
    }
    return this->Exits.FindExit(w);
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
    bool found = false;
    // Other cells may be non-convex: the entry is the entering crossing behind the eye (or at
    // it) nearest to it; the line's crossings alternate, so it exists when the eye is inside.
    const int entering = shape == ShapeTetra ? 0 : EnteringSign(this->Ctx, cell);
    double nearest = -Infinity;
    for (int t = 0; t < TriangleSlots(faces) && (!found || shape != ShapeTetra); ++t)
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
        s[k] = this->R.Side(
          this->Ctx.ViewPoint(a), this->Ctx.ViewPoint(b), a, b, values[k], this->Counters);
      }
      if (s[0] != s[1] || s[1] != s[2])
      {
        continue;
      }
      if (shape != ShapeTetra)
      {
        // Behind the eye: the crossing's depth det(a, b, c) / (d . n) is not positive.
        double det;
        const int detSign = Det3Sign(this->Ctx.ViewPoint(ids[0]), this->Ctx.ViewPoint(ids[1]),
          this->Ctx.ViewPoint(ids[2]), det);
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
        const int omega = Orient3DSign(this->Ctx.ViewPoint(ids[0]), this->Ctx.ViewPoint(ids[1]),
          this->Ctx.ViewPoint(ids[2]), this->Ctx.ViewPoint(cp[inner]));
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
      this->Exits.RecordCrossing(w.Ids, w.Cell);
    }
    w.Sample0.Interval = -1;
    if (!this->Ctx.CellScalars)
    {
      // The scalar at the eye, by the cell's own interpolation (barycentric for tetrahedra).
      const double origin[3] = { 0.0, 0.0, 0.0 };
      const double* points[MaxCellPoints];
      for (int k = 0; k < faces.Points; ++k)
      {
        points[k] = this->Ctx.ViewPoint(cp[k]);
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
    return this->Exits.FindExit(w);
  }

  // Moves the walk into its next cell; false when it leaves the mesh (or, with ok = false,
  // when it is lost).
  bool Step(Walk& w, bool& ok)
  {
    ++this->Stats.Steps;
    // Leaving the mesh, or its visible cells: the ray goes on at its next entry.
    if (!IsWalkable(this->Ctx.Visible, w.Next))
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
    if (!this->Exits.FindExit(w))
    {
      ok = false;
      return false;
    }
    return true;
  }

private:
  const Context& Ctx;
  const Ray& R;
  PredicateCounters& Counters;
  FrameStatistics& Stats;
  std::vector<RaySegment>* Trace;
  CellExits<Ray> Exits;
  SegmentIntegrator<Ray> Segments;
};

} // namespace detail
} // namespace meray

#endif
