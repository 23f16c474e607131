/**
 * @file CellExits.h
 * @brief Where a ray leaves the cell it is in: the exit triangle, chosen with the exact edge
 * sides, and the exit's depth and scalar; for tetrahedra, for the other (possibly warped)
 * cells, and the ring of triangles a ray already crossed (internal to the renderer).
 */
#ifndef meray_CellExits_h
#define meray_CellExits_h

#include "CompilerHints.h"
#include "FaceCache.h"
#include "RoundOff.h"
#include "Walk.h"
#include "WalkContext.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace meray
{
namespace detail
{

// The next two corners of a triangle's corner k, cyclically.
constexpr int Next1[3] = { 1, 2, 0 }, Next2[3] = { 2, 0, 1 };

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

template <class Ray>
class CellExits
{
public:
  CellExits(const Context& ctx, const Ray& ray, PredicateCounters& counters)
    : Ctx(ctx)
    , R(ray)
    , Counters(counters)
  {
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
      case ShapePentagonalPrism:
        return this->FindExitPolyhedron<10, 7, false>(w, shape);
      case ShapeHexagonalPrism:
        return this->FindExitPolyhedron<12, 8, false>(w, shape);
      default:
        return this->FindExitPolyhedron<5, 5, false>(w, shape);
    }
  }

  // The exit of tetrahedron `cell` (its four point ids `cellPoints`) for a ray that entered it
  // through `ids` (ray points `points`, edge sides `values`, crossing sign `sigma`) at depth t0
  // with scalar s0: the exit face and apex, and the exit's depth and scalar (t1, s1; tMax the
  // cell's deepest vertex). The one step of a tetrahedron, for FindExit and Run's fused loop.
  MERAY_ALWAYS_INLINE bool TetraStep(std::int64_t cell, const std::int64_t* cellPoints,
    const std::int64_t ids[3], const RayPoint points[3], const double values[3], int sigma,
    double t0, double s0, TetraExit& exit, double& t1, double& s1, double& tMax)
  {
    if (!this->ChooseTetraExit(cellPoints, ids, points, sigma, exit))
    {
      return false;
    }
    const int k = exit.K;
    this->TetraExitPoint(cell, exit.Face, ids[k], ids[Next1[k]], exit.Apex, ids[Next2[k]],
      std::max(0.0, sigma * exit.SideK1), std::max(0.0, -sigma * exit.SideK),
      std::max(0.0, sigma * values[k]), t0, s0, t1, s1, tMax);
    return true;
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

private:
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
    const double* pp = this->Ctx.ViewPoint(p);
    const RayPoint rp = this->R.Project(pp);
    int e[3];
    double ve[3];
    for (int k = 0; k < 3; ++k)
    {
      e[k] = this->R.Side(
        points[k], rp, this->Ctx.ViewPoint(ids[k]), pp, ids[k], p, ve[k], this->Counters);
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
    const double za = this->Ctx.ViewPoint(a)[2], zb = this->Ctx.ViewPoint(b)[2],
                 zp = this->Ctx.ViewPoint(p)[2];
    tMax = std::max(std::max(za, zb), std::max(zp, this->Ctx.ViewPoint(x)[2]));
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
    if (!this->Ctx.Cache || !CachedExitDepth(this->Ctx, this->R, cell, face, 0, a, b, p, t1))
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
        w.P[k] = this->R.Project(this->Ctx.ViewPoint(w.Ids[k]));
      }
      w.PValid = true;
    }
    TetraExit exit;
    std::int64_t recordPoints[4];
    if (!this->TetraStep(w.Cell, this->Ctx.TetraPoints(w.Cell, recordPoints), w.Ids, w.P, w.Values,
          w.Sigma, w.T0, w.S0, exit, w.T1, w.S1, w.TMax))
    {
      return false;
    }
    const int k = exit.K, k1 = Next1[k];
    w.ExitFace = exit.Face;
    w.ExitHalf = 0;
    w.Next = this->Ctx.Neighbor(w.Cell, exit.Face);
    w.NextSigma = w.Sigma;
    w.NextIds[0] = w.Ids[k];
    w.NextIds[1] = w.Ids[k1];
    w.NextIds[2] = exit.Apex;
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
    // Edge sides: the faces' boundary edges and the diagonals of the fan each face is split
    // into.
    double value[MaxShapeEdges];
    int sign[MaxShapeEdges];
    // The entry triangle's three edges are known (the same canonical evaluations).
    std::uint64_t known = 0;
    for (int k = 0; k < 3; ++k)
    {
      const int i = entry[k], j = entry[(k + 1) % 3], e = edges.Index[i][j];
      sign[e] = i < j ? w.Sigma : -w.Sigma;
      value[e] = i < j ? w.Values[k] : -w.Values[k];
      known |= std::uint64_t(1) << e;
    }
    auto evaluate = [&](int e)
    {
      if (known & (std::uint64_t(1) << e))
      {
        return;
      }
      const std::int64_t a = cp[edges.A[e]], b = cp[edges.B[e]];
      sign[e] = this->R.Side(
        this->Ctx.ViewPoint(a), this->Ctx.ViewPoint(b), a, b, value[e], this->Counters);
    };
    for (int e = 0; e < edges.BaseCount; ++e)
    {
      evaluate(e);
    }
    int diagonal[MaxCellFaces]; // the fan choice of each face (FanChoice)
    for (int f = 0; f < Faces; ++f)
    {
      const int size = Quads ? 4 : faces.Size[f];
      diagonal[f] = FanChoice(faces.Vertex[f], size, cp);
      for (int k = 0; k < size - 3; ++k)
      {
        evaluate(edges.Diagonals[f][diagonal[f]][k]);
      }
    }
    struct Candidate
    {
      int Face, Triangle;
      double Depth, Weights[3], Values[3];
      double Error; // bound on Depth's rounding (RoundOff.h, CrossingWeightBound)
      const double* Corners[3];
      bool Crossed;
    };
    Candidate candidates[MaxCellTriangles];
    int found = 0;
    for (int f = 0; f < Faces; ++f)
    {
      const int d = diagonal[f];
      for (int t = 0; t < (Quads ? 2 : faces.Size[f] - 2); ++t)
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
        c.Depth = weighted
          ? (l[0] * this->Ctx.ViewPoint(cp[v[0]])[2] + l[1] * this->Ctx.ViewPoint(cp[v[1]])[2] +
              l[2] * this->Ctx.ViewPoint(cp[v[2]])[2]) /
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
        for (int k = 0; k < 3; ++k)
        {
          c.Corners[k] = this->Ctx.ViewPoint(cp[v[k]]);
        }
        c.Error = weighted ? DepthError(c.Corners) : Infinity;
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
    // put all behind the entry, then the farthest. "At" the entry: a ray entering through a
    // fold of the cell's surface leaves it through the fold's other triangle at the entry's
    // depth, and must take that exit, not a farther one (it re-enters through its entries).
    // Depths are compared in double where they differ by more than their error bounds, and
    // exactly (the crossings of the triangles' planes, CompareCrossingDepths) otherwise. The
    // entry's depth is its triangle's crossing, recomputed from its own weights for the filter
    // (w.T0 may come from the ME cache, or have been clamped); a triangle containing the ray
    // (crossed only symbolically: no crossing depth) is crossed at the entry's depth by
    // definition, and an entry that is such a triangle at w.T0.
    int best = -1;
    if (found > 1)
    {
      struct Depth
      {
        const double* const* Corners; // the triangle crossed there, or null: Value is the depth
        double Value, Error;
      };
      const double* entryCorners[3] = { this->Ctx.ViewPoint(w.Ids[0]),
        this->Ctx.ViewPoint(w.Ids[1]), this->Ctx.ViewPoint(w.Ids[2]) };
      Depth entry{ nullptr, w.T0, 0.0 };
      {
        const double l[3] = { std::max(0.0, w.Sigma * w.Values[1]),
          std::max(0.0, w.Sigma * w.Values[2]), std::max(0.0, w.Sigma * w.Values[0]) };
        const double sum = l[0] + l[1] + l[2];
        if (sum > 0.0 && std::isfinite(sum))
        {
          entry.Corners = entryCorners;
          entry.Value =
            (l[0] * entryCorners[0][2] + l[1] * entryCorners[1][2] + l[2] * entryCorners[2][2]) /
            sum;
          entry.Error = DepthError(entryCorners);
        }
      }
      auto depth = [&](int k) -> Depth
      {
        if (k < 0 || candidates[k].Error == Infinity)
        {
          return entry;
        }
        const Candidate& c = candidates[k];
        return Depth{ c.Corners, c.Depth, c.Error };
      };
      // Sign of depth(a) - depth(b) (-1: the entry).
      auto order = [&](int a, int b) -> int
      {
        const Depth x = depth(a), y = depth(b);
        if (x.Corners == y.Corners && x.Value == y.Value)
        {
          return 0; // both the entry
        }
        const double difference = x.Value - y.Value, bound = x.Error + y.Error;
        if (difference > bound || -difference > bound)
        {
          return difference > 0.0 ? 1 : -1;
        }
        const int o = this->R.CompareCrossings(x.Corners, x.Value, y.Corners, y.Value);
        // 2: the expansions overflowed their capacity (never seen); the doubles decide.
        return o != 2 ? o : (difference > 0.0 ? 1 : (difference < 0.0 ? -1 : 0));
      };
      bool bestAhead = false;
      for (int k = 0; k < found; ++k)
      {
        const Candidate& c = candidates[k];
        if (fresh > 0 && c.Crossed)
        {
          continue;
        }
        const bool isAhead = order(k, -1) >= 0;
        if (best < 0)
        {
          best = k;
          bestAhead = isAhead;
          continue;
        }
        if (isAhead != bestAhead)
        {
          if (isAhead)
          {
            best = k;
            bestAhead = true;
          }
          continue;
        }
        const int o = order(k, best);
        if (isAhead ? o < 0 : o > 0)
        {
          best = k;
        }
      }
    }
    else if (found == 1)
    {
      best = 0;
    }
    if (best < 0)
    {
      return false;
    }
    const Candidate& chosen = candidates[best];
    const std::int8_t* exit = edges.V[chosen.Face][diagonal[chosen.Face]][chosen.Triangle];
    w.ExitFace = chosen.Face;
    w.ExitHalf = 0;
    if (Quads || faces.Size[chosen.Face] > 3)
    {
      // Parts are counted from the smaller neighbour of the fan's vertex (CellShapes.h); for
      // a quad either end of the diagonal is the fan's vertex.
      const int size = Quads ? 4 : faces.Size[chosen.Face];
      const bool fromNext = FanFromNext(faces.Vertex[chosen.Face], size, diagonal[chosen.Face], cp);
      w.ExitHalf = fromNext ? chosen.Triangle : size - 3 - chosen.Triangle;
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
      w.TMax = std::max(w.TMax, this->Ctx.ViewPoint(cp[k])[2]);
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
      !CachedExitDepth(this->Ctx, this->R, w.Cell, w.ExitFace, w.ExitHalf, w.NextIds[0],
        w.NextIds[1], w.NextIds[2], w.T1))
    {
      w.T1 = weighted ? chosen.Depth : w.T0;
    }
    w.T1 = std::min(std::max(w.T1, w.T0), std::max(w.TMax, w.T0));
    return true;
  }

  // Bound on the rounding of a crossing depth computed from a triangle's side values as the
  // weighted mean of its corners' depths (RoundOff.h: CrossingWeightBound).
  static double DepthError(const double* const corners[3])
  {
    const double z0 = corners[0][2], z1 = corners[1][2], z2 = corners[2][2];
    const double spread = std::max(z0, std::max(z1, z2)) - std::min(z0, std::min(z1, z2));
    const double largest = std::max(std::fabs(z0), std::max(std::fabs(z1), std::fabs(z2)));
    return CrossingWeightBound * spread + CrossingRoundOff * largest;
  }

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

  std::int64_t Crossed[CrossedRing][4];
  int CrossedCount = 0;
  const Context& Ctx;
  const Ray& R;
  PredicateCounters& Counters;
};

} // namespace detail
} // namespace meray

#endif
