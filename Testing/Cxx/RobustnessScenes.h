/**
 * @file RobustnessScenes.h
 * @brief Seeded stress meshes and views for the robustness tests and the defect tool, and the
 * judge that compares a traced ray with the exact oracle (ExactOracle.h).
 */
#ifndef meray_RobustnessScenes_h
#define meray_RobustnessScenes_h

#include "ExactOracle.h"
#include "TestHelpers.h"

#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

namespace meraytest
{
/// A stress mesh: points in data coordinates, tetrahedra, point scalars.
struct StressMesh
{
  std::string Name;
  GridMesh Grid;
};

/// n^3 cubes split in 5 or 6 tets, with the coordinates of some grid planes moved: `flatK`
/// (>= 1) makes the layer between z planes flatK-1 and flatK have thickness `thickness`
/// (0: flat, zero-volume tets whose vertices coincide pairwise), `needleI` (>= 1) makes the
/// column between x planes needleI-1 and needleI have width `width` (needles and slivers).
inline GridMesh MakeSquashedGrid(
  int n, bool five, int flatK, double thickness, int needleI, double width)
{
  GridMesh g = MakeGrid(n, five);
  for (std::size_t p = 0; p < g.Points.size(); p += 3)
  {
    const int i = static_cast<int>(std::lround(g.Points[p]));
    const int k = static_cast<int>(std::lround(g.Points[p + 2]));
    if (needleI >= 1 && i >= needleI)
    {
      g.Points[p] = (needleI - 1) + width + (i - needleI);
    }
    if (flatK >= 1 && k >= flatK)
    {
      g.Points[p + 2] = (flatK - 1) + thickness + (k - flatK);
    }
  }
  return g;
}

/// Reverses the orientation (swaps two vertices) of a random half of the cells.
inline GridMesh Misorient(GridMesh g, std::uint64_t seed)
{
  std::mt19937_64 rng(seed);
  for (std::size_t c = 0; c < g.Cells.size(); c += 4)
  {
    if (rng() & 1)
    {
      std::swap(g.Cells[c + 1], g.Cells[c + 2 + (rng() & 1)]);
    }
  }
  return g;
}

/// Splits the grid into two unconnected parts at the plane x = cut (cells with all vertices at
/// x >= cut use duplicated points) and appends `unused` copies of random points no cell uses.
inline GridMesh DuplicatePoints(GridMesh g, double cut, int unused, std::uint64_t seed)
{
  const std::int64_t n = static_cast<std::int64_t>(g.Points.size() / 3);
  std::vector<std::int64_t> copy(n, -1);
  for (std::size_t c = 0; c < g.Cells.size(); c += 4)
  {
    bool right = true;
    for (int k = 0; k < 4; ++k)
    {
      right = right && g.Points[3 * g.Cells[c + k]] >= cut;
    }
    if (!right)
    {
      continue;
    }
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t p = g.Cells[c + k];
      if (g.Points[3 * p] == cut)
      {
        if (copy[p] < 0)
        {
          copy[p] = static_cast<std::int64_t>(g.Points.size() / 3);
          for (int a = 0; a < 3; ++a)
          {
            g.Points.push_back(g.Points[3 * p + a]);
          }
          g.Scalars.push_back(g.Scalars[p]);
        }
        g.Cells[c + k] = copy[p];
      }
    }
  }
  std::mt19937_64 rng(seed);
  for (int u = 0; u < unused; ++u)
  {
    const std::int64_t p = static_cast<std::int64_t>(rng() % n);
    for (int a = 0; a < 3; ++a)
    {
      g.Points.push_back(g.Points[3 * p + a]);
    }
    g.Scalars.push_back(g.Scalars[p]);
  }
  return g;
}

#ifdef MERAY_HAVE_TETGEN
inline GridMesh TetGenBox(bool cavity, const char* switches)
{
  TetGenMesh t = GenerateBox(cavity, switches);
  GridMesh g;
  g.Points = t.Points;
  g.Cells = t.Cells;
  g.Scalars = t.Scalars;
  return g;
}
#endif

/// A rotation (row-major 3x3 in a 4x4) from a random unit quaternion, then a translation.
inline void RandomRotation(std::mt19937_64& rng, double m[16], const double shift[3])
{
  std::normal_distribution<double> g(0.0, 1.0);
  double q[4], len = 0.0;
  for (double& c : q)
  {
    c = g(rng);
    len += c * c;
  }
  len = std::sqrt(len);
  for (double& c : q)
  {
    c /= len;
  }
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r[9] = { 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 2 * (x * z - y * w),
    2 * (y * z + x * w), 1 - 2 * (x * x + y * y) };
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      m[4 * i + j] = r[3 * i + j];
    }
    m[4 * i + 3] = shift[i];
  }
  m[12] = m[13] = m[14] = 0.0;
  m[15] = 1.0;
}

/// Exact shear view whose rays run along the integer direction d (d[axis] = 1 after scaling):
/// view z = data[axis], view x, y = the other two coordinates minus d * data[axis]. Lines of
/// edges parallel to d become exactly parallel to the rays.
inline void ShearAlong(const int d[3], double m[16])
{
  int axis = 2;
  while (axis >= 0 && d[axis] == 0)
  {
    --axis;
  }
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  for (int k = 0; k < 16; ++k)
  {
    m[k] = 0.0;
  }
  const double s = d[axis];
  m[4 * 0 + a] = 1.0;
  m[4 * 0 + axis] = -d[a] / s;
  m[4 * 1 + b] = 1.0;
  m[4 * 1 + axis] = -d[b] / s;
  m[4 * 2 + axis] = 1.0;
  m[15] = 1.0;
}

/// What the judge found for one ray.
struct Verdict
{
  bool Lost = false;         ///< TraceRay failed or counted a lost ray
  bool Missing = false;      ///< TraceRay counted a missing ray (no entry, yet it crosses in)
  bool LengthDefect = false; ///< path length outside the oracle's answers (+- tolerance)
  bool CellDefect = false;   ///< a segment in a cell the ray misses, or a crossed cell missed
  /// Largest deviation (in units of the mesh extent) of a segment end from its cell's exact
  /// interval, or of a crossed cell's walked length from its exact length. Measured and
  /// reported, not a defect: the cells are right and the path length is judged on its own,
  /// but depths inside needles come from ill-conditioned barycentric weights.
  double Attribution = 0.0;
  bool OrderDefect = false;     ///< depth went backwards
  bool AdjacencyDefect = false; ///< consecutive cells neither share a face nor re-enter
  bool ModesDiffer = false;     ///< ME and EME lengths differ by more than the tolerance
  /// Render() of the ray's pixel, scalar walk and the vectorised walks (four lanes, and eight
  /// where the CPU has AVX-512), differ from each other (bit for bit) or from TraceRay's path
  /// length (as the float Render writes)
  bool WalksDiffer = false;
  bool OracleOpen = false;      ///< the oracle's boundary crossings did not balance
  bool OraclesDisagree = false; ///< boundary and cell oracles disagree
  double Length = 0.0, LengthME = 0.0, ExactLo = 0.0, ExactHi = 0.0;
  bool Any() const
  {
    return this->Lost || this->Missing || this->LengthDefect || this->CellDefect ||
      this->OrderDefect || this->AdjacencyDefect || this->ModesDiffer || this->WalksDiffer ||
      this->OracleOpen ||
      this->OraclesDisagree;
  }
};

/// A mesh with its topology, a renderer, and the oracle for the current view. Tetrahedral
/// meshes get the cell oracle too (segments against exact cell intervals); meshes of other
/// cells are judged by path length, lost rays, depth order, adjacency and watertightness.
class Judge
{
public:
  explicit Judge(const GridMesh& grid)
    : Judge(TetrahedralCellMesh(grid))
  {
  }
  explicit Judge(CellMesh cells)
    : Grid(std::move(cells))
    , Function(ConstantAttenuation(-1e9, 1e9, 0.0))
  {
    this->Tetrahedral = std::all_of(this->Grid.Shapes.begin(), this->Grid.Shapes.end(),
      [](std::uint8_t s) { return s == meray::ShapeTetra; });
    if (this->Tetrahedral)
    {
      this->Mesh.SetCells(this->Grid.Connectivity.data(), this->Grid.NumberOfCells());
    }
    else
    {
      this->Mesh.SetCells(this->Grid.Connectivity.data(), this->Grid.Offsets.data(),
        this->Grid.Shapes.data(), this->Grid.NumberOfCells());
    }
    this->Mesh.SetNumberOfPoints(this->Grid.Points.size() / 3);
    this->Built = this->Mesh.Build();
    this->Render.SetMesh(&this->Mesh);
    this->Render.SetPoints(this->Grid.Points.data());
    this->Render.SetScalars(this->Grid.Scalars.data(), false);
    this->Render.SetTransferFunction(&this->Function);
    // Cells with a boundary face (for the re-entry rule of the adjacency check).
    this->HasBoundaryFace.assign(this->Mesh.GetNumberOfCells(), false);
    for (meray::FaceKey cf : this->Mesh.GetBoundaryFaces())
    {
      this->HasBoundaryFace[cf / this->Mesh.GetKeyStride()] = true;
    }
  }
  Judge(const Judge&) = delete;
  Judge& operator=(const Judge&) = delete;

  bool Built = false;

  /// Whether point p lies on a boundary face (eyes there make "inside" ambiguous).
  bool IsBoundaryPoint(std::int64_t p) const
  {
    for (meray::FaceKey cf : this->Mesh.GetBoundaryFaces())
    {
      const std::int64_t cell = cf / this->Mesh.GetKeyStride();
      const meray::ShapeFaces& faces = *meray::GetShapeFaces(this->Mesh.GetCellShape(cell));
      int face, part;
      meray::SlotTriangle(faces, static_cast<int>(cf % this->Mesh.GetKeyStride()), face, part);
      for (int k = 0; k < faces.Size[face]; ++k)
      {
        if (this->Mesh.GetCellPoints(cell)[faces.Vertex[face][k]] == p)
        {
          return true;
        }
      }
    }
    return false;
  }

  /// Sets the view transform (the rays come later); rebuilds the oracle on the view points.
  void SetView(const double dataToView[16])
  {
    std::copy(dataToView, dataToView + 16, this->ViewMatrix);
    meray::View v;
    std::copy(dataToView, dataToView + 16, v.DataToView);
    this->ViewPoints = oracle::ToViewFrame(this->Grid.Points, v);
    this->Oracle.reset(this->Tetrahedral
        ? new oracle::Scene(this->ViewPoints, this->Grid.Connectivity)
        : new oracle::Scene(
            this->ViewPoints, this->Grid.Connectivity, this->Grid.Offsets, this->Grid.Shapes));
    double lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 };
    for (std::size_t p = 0; p < this->ViewPoints.size(); p += 3)
    {
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = std::min(lo[a], this->ViewPoints[p + a]);
        hi[a] = std::max(hi[a], this->ViewPoints[p + a]);
      }
    }
    this->Extent = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
      (hi[2] - lo[2]) * (hi[2] - lo[2]));
    this->DepthMagnitude = std::max(std::fabs(lo[2]), std::fabs(hi[2]));
  }
  const std::vector<double>& GetViewPoints() const { return this->ViewPoints; }
  const oracle::Scene& GetOracle() const { return *this->Oracle; }
  double GetExtent() const { return this->Extent; }

  /// Tolerance on a path length: 1e-9 relative to the exact length, at least 1e-9 of the
  /// mesh's extent, plus (only when depths are large against the extent, e.g. coordinates
  /// offset by 1e6 along the view) 64 ulps of the largest depth: depths are rounded doubles.
  double Tolerance(double exact, double scale) const
  {
    const double depthUlp =
      std::ldexp(1.0, std::ilogb(std::max(this->DepthMagnitude, 1e-300)) - 52);
    return 1e-9 * std::max(std::fabs(exact), this->Extent * scale) + 64.0 * depthUlp * scale;
  }

  /// Traces the ray of a 1x1 view (parallel: x = X, y = Y; perspective: direction (X, Y, 1))
  /// in both modes and judges it against the oracle. `cells` also runs the cell oracle (only
  /// on tetrahedral meshes).
  Verdict Check(const oracle::Ray& ray, bool cells = true)
  {
    Verdict verdict;
    meray::View view;
    view.Type = ray.Perspective ? meray::Projection::Perspective : meray::Projection::Parallel;
    view.Width = view.Height = 1;
    view.PixelOffset = 0.0;
    view.X0 = ray.X;
    view.Y0 = ray.Y;
    std::copy(this->ViewMatrix, this->ViewMatrix + 16, view.DataToView);
    const double scale = ray.LengthScale();
    bool closed = true;
    this->Oracle->BoundaryLengthRange(ray, verdict.ExactLo, verdict.ExactHi, &closed);
    verdict.OracleOpen = !closed;
    double lengths[2] = { 0.0, 0.0 };
    for (int m = 0; m < 2; ++m)
    {
      meray::RenderOptions options;
      options.Mode = m == 0 ? meray::TraversalMode::EME : meray::TraversalMode::ME;
      options.NumberOfThreads = 1;
      double rgba[4];
      const bool ok = this->Render.TraceRay(view, options, 0, 0, this->Segments, rgba, lengths[m]);
      verdict.Lost = verdict.Lost || !ok || this->Render.GetLastFrameStatistics().LostRays != 0;
      verdict.Missing = verdict.Missing || this->Render.GetLastFrameStatistics().MissingRays != 0;
      this->Predicates += this->Render.GetLastFrameStatistics().Predicates.Evaluations;
      this->ExactPredicates += this->Render.GetLastFrameStatistics().Predicates.ExactCalls;
      if (m == 0)
      {
        this->Overlapping = this->Render.GetLastFrameStatistics().Overlaps > 0;
        this->CheckSegments(ray, cells && this->Tetrahedral, verdict);
      }
      // The image path (Render) on every walk: the traced ray's length, and one image.
      float image[3][5];
      for (int walk = 0; walk < 3; ++walk)
      {
        options.Vectorized = walk > 0;
        options.WideVectors = walk == 2;
        verdict.WalksDiffer = verdict.WalksDiffer ||
          !this->Render.Render(view, options, image[walk], image[walk] + 4) ||
          this->Render.GetLastFrameStatistics().LostRays != 0 ||
          image[walk][4] != static_cast<float>(lengths[m]);
      }
      verdict.WalksDiffer = verdict.WalksDiffer ||
        std::memcmp(image[0], image[1], sizeof(image[0])) ||
        std::memcmp(image[0], image[2], sizeof(image[0]));
    }
    verdict.Length = lengths[0];
    verdict.LengthME = lengths[1];
    // Both modes are judged against the oracle.
    const double tol = this->Tolerance(verdict.ExactHi, scale);
    verdict.LengthDefect = lengths[0] < verdict.ExactLo - tol ||
      lengths[0] > verdict.ExactHi + tol || lengths[1] < verdict.ExactLo - tol ||
      lengths[1] > verdict.ExactHi + tol;
    // One of the consistent answers, not just inside their range.
    if (!verdict.LengthDefect && verdict.ExactHi - verdict.ExactLo > tol)
    {
      bool matches = false;
      for (int p = 0; p < oracle::NumberOfPerturbations && !matches; ++p)
      {
        matches = std::fabs(lengths[0] - this->Oracle->BoundaryLength(ray, p)) <= tol;
      }
      verdict.LengthDefect = !matches;
    }
    verdict.ModesDiffer = std::fabs(lengths[0] - lengths[1]) > tol;
    return verdict;
  }

  /// Prints a failing ray with literal coordinates (to paste into a regression test).
  void Print(const char* what, const oracle::Ray& ray, const Verdict& v) const
  {
    std::printf(
      "DEFECT %s: %s ray X=%.17g Y=%.17g length EME %.17g ME %.17g exact [%.17g, %.17g] lost=%d "
      "missing=%d len=%d cell=%d order=%d adj=%d modes=%d walks=%d oracleOpen=%d oracles=%d\n",
      what, ray.Perspective ? "perspective" : "parallel", ray.X, ray.Y, v.Length, v.LengthME,
      v.ExactLo, v.ExactHi, v.Lost, v.Missing, v.LengthDefect, v.CellDefect, v.OrderDefect,
      v.AdjacencyDefect, v.ModesDiffer, v.WalksDiffer, v.OracleOpen, v.OraclesDisagree);
    std::printf("  DataToView = {");
    for (int k = 0; k < 16; ++k)
    {
      std::printf("%s%.17g", k ? ", " : " ", this->ViewMatrix[k]);
    }
    std::printf(" }\n");
  }

  std::uint64_t Predicates = 0, ExactPredicates = 0;

private:
  // Segments of the EME trace against the exact cell intervals; order and adjacency.
  void CheckSegments(const oracle::Ray& ray, bool cells, Verdict& verdict)
  {
    const double scale = ray.LengthScale();
    const double tolT = this->Tolerance(0.0, 1.0);
    for (std::size_t k = 1; k < this->Segments.size(); ++k)
    {
      const meray::RaySegment& a = this->Segments[k - 1];
      const meray::RaySegment& b = this->Segments[k];
      if (b.T0 < a.T1 - tolT || b.T1 < b.T0)
      {
        verdict.OrderDefect = true;
      }
      const bool shared = a.Cell == b.Cell || this->Mesh.FindSharedFace(a.Cell, b.Cell) >= 0;
      const bool reentry = this->HasBoundaryFace[a.Cell] && this->HasBoundaryFace[b.Cell];
      // Overlapping walks (parts touching or overlapping) interleave their segments in depth
      // order, so consecutive segments may belong to different walks: not checked then.
      if (!shared && !reentry && !this->Overlapping)
      {
        verdict.AdjacencyDefect = true;
      }
    }
    // Watertight: a walk that entered ends in a cell with a boundary face (it left the mesh).
    if (!this->Segments.empty() && !this->HasBoundaryFace[this->Segments.back().Cell])
    {
      verdict.Lost = true;
    }
    if (!cells)
    {
      return;
    }
    std::vector<oracle::CellInterval> crossed, touched;
    bool eyeOnEdge = false;
    const double cellLength = this->Oracle->CellIntervals(ray, 0, crossed, touched, &eyeOnEdge);
    // The two oracles: the cell sum is the answer of perturbation 0 of the boundary one.
    const double boundaryLength = this->Oracle->BoundaryLength(ray, 0);
    if (!eyeOnEdge &&
      std::fabs(cellLength - boundaryLength) > this->Tolerance(boundaryLength, scale))
    {
      verdict.OraclesDisagree = true;
    }
    std::map<std::int64_t, const oracle::CellInterval*> byCell;
    for (const oracle::CellInterval& ci : touched)
    {
      byCell[ci.Cell] = &ci;
    }
    std::map<std::int64_t, double> walked;
    double worst = 0.0; // absolute, in depth units
    for (const meray::RaySegment& s : this->Segments)
    {
      walked[s.Cell] += 0.0; // visited (zero-length segments too)
      if (!(s.T1 > s.T0))
      {
        continue;
      }
      walked[s.Cell] += s.T1 - s.T0;
      auto it = byCell.find(s.Cell);
      if (it == byCell.end())
      {
        // A segment in a cell the ray does not touch (flat cells touch no line: there a few
        // ulps of rounded depth are allowed).
        verdict.CellDefect = verdict.CellDefect || s.T1 - s.T0 > tolT;
        continue;
      }
      worst = std::max(worst, std::max(it->second->T0 - s.T0, s.T1 - it->second->T1));
    }
    for (const oracle::CellInterval& ci : touched)
    {
      if (ci.OpenPositive)
      {
        // A cell the ray truly crosses must be visited, over its whole exact interval.
        auto it = walked.find(ci.Cell);
        if (it == walked.end())
        {
          verdict.CellDefect = true;
          continue;
        }
        worst = std::max(worst, std::fabs(it->second - (ci.T1 - ci.T0)));
      }
    }
    verdict.Attribution = worst / this->Extent;
    if (worst > tolT)
    {
      ++this->AttributionCount;
      this->AttributionMax = std::max(this->AttributionMax, verdict.Attribution);
    }
  }

public:
  long long AttributionCount = 0; ///< rays with a deviation above 1e-9 of the extent
  double AttributionMax = 0.0;    ///< largest such deviation, in units of the extent

private:
  CellMesh Grid;
  bool Tetrahedral = true;
  meray::TransferFunction Function;
  meray::UnstructuredMesh Mesh;
  meray::Renderer Render;
  std::vector<bool> HasBoundaryFace;
  double ViewMatrix[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
  std::vector<double> ViewPoints;
  std::unique_ptr<oracle::Scene> Oracle;
  double Extent = 1.0, DepthMagnitude = 0.0;
  std::vector<meray::RaySegment> Segments;
  bool Overlapping = false;
};

/// Rays judged and defects found (per test, and in Totals() for the whole program).
struct Tally
{
  long long Rays = 0, Defects = 0;
  long long Attribution = 0; // rays whose per-cell depths deviate by 1e-9 .. 1e-6 of the extent
  double AttributionMax = 0.0;
  /// Largest distance of a path length (either mode) from the exact answers' range, relative
  /// to the exact length or the mesh extent, whichever is larger (Judge::Tolerance's scale).
  double WorstRelative = 0.0;
};
inline Tally& Totals()
{
  static Tally t;
  return t;
}

/// Judges one ray, prints it if defective, counts it.
inline Verdict Judge1(
  Judge& judge, const oracle::Ray& ray, const char* what, Tally& tally, bool cells = true)
{
  const Verdict v = judge.Check(ray, cells);
  ++tally.Rays;
  ++Totals().Rays;
  const double scale = std::max(v.ExactHi, judge.GetExtent() * ray.LengthScale());
  for (double length : { v.Length, v.LengthME })
  {
    const double off = std::max({ 0.0, v.ExactLo - length, length - v.ExactHi }) / scale;
    for (Tally* t : { &tally, &Totals() })
    {
      t->WorstRelative = std::max(t->WorstRelative, off);
    }
  }
  if (v.Attribution > 1e-9)
  {
    for (Tally* t : { &tally, &Totals() })
    {
      ++t->Attribution;
      t->AttributionMax = std::max(t->AttributionMax, v.Attribution);
    }
  }
  if (v.Any())
  {
    ++tally.Defects;
    ++Totals().Defects;
    if (tally.Defects <= 5)
    {
      judge.Print(what, ray, v);
    }
  }
  return v;
}

inline void Report(const char* what, const Tally& t)
{
  std::printf("%-52s %7lld rays, %lld defective, worst relative length error %.1e", what, t.Rays,
    t.Defects, t.WorstRelative);
  if (t.Attribution)
  {
    std::printf(" (%lld with per-cell depths off by up to %.1e of the extent)", t.Attribution,
      t.AttributionMax);
  }
  std::printf("\n");
  MERAY_CHECK(t.Defects == 0);
  MERAY_CHECK(t.Rays > 0);
}

/// A view matrix that looks along data axis `axis` (a cyclic permutation: exact).
inline void AxisMatrix(int axis, double m[16], double depthShift = 0.0)
{
  for (int k = 0; k < 16; ++k)
  {
    m[k] = 0.0;
  }
  m[0 * 4 + (axis + 1) % 3] = 1.0;
  m[1 * 4 + (axis + 2) % 3] = 1.0;
  m[2 * 4 + axis] = 1.0;
  m[11] = depthShift;
  m[15] = 1.0;
}

/// Parallel rays on the lattice of step `step` over [lo, hi]^2 in view x, y.
inline void LatticeRays(Judge& judge, double lo, double hi, double step, const char* what, Tally& t)
{
  for (double y = lo; y <= hi; y += step)
  {
    for (double x = lo; x <= hi; x += step)
    {
      oracle::Ray r;
      r.X = x;
      r.Y = y;
      Judge1(judge, r, what, t);
    }
  }
}

/// The oracle on a mesh filling the box [0, n]^3 of the view frame (parallel views): rays
/// every quarter unit must have inside length n strictly inside the square, 0 or n (two
/// perturbations differ) on its border and 0 outside, with balanced crossings; with `cells`
/// the cell oracle's sum must equal the boundary answer too. Returns the wrong answers; adds
/// the rays to `rays`.
inline long long CheckBoxLattice(const Judge& judge, int n, bool cells, long long& rays)
{
  long long bad = 0;
  for (int j = -1; j <= 4 * n + 1; ++j)
  {
    for (int i = -1; i <= 4 * n + 1; ++i)
    {
      oracle::Ray r;
      r.X = 0.25 * i;
      r.Y = 0.25 * j;
      double lo, hi;
      bool closed;
      judge.GetOracle().BoundaryLengthRange(r, lo, hi, &closed);
      const bool inside = r.X > 0 && r.X < n && r.Y > 0 && r.Y < n;
      const bool onEdge = !inside && r.X >= 0 && r.X <= n && r.Y >= 0 && r.Y <= n;
      bad += !closed;
      if (inside)
      {
        bad += lo != n || hi != n;
      }
      else if (onEdge)
      {
        bad += lo != 0 || hi != n;
      }
      else
      {
        bad += lo != 0 || hi != 0;
      }
      if (cells)
      {
        std::vector<oracle::CellInterval> crossed, touched;
        const double cl = judge.GetOracle().CellIntervals(r, 0, crossed, touched);
        bad += cl != judge.GetOracle().BoundaryLength(r, 0);
      }
      ++rays;
    }
  }
  return bad;
}

/// A random view for the fuzzers: along a data axis, an exact shear along a random integer
/// direction (components -2 .. 2), or a random rotation; no translation.
inline void RandomView(std::mt19937_64& rng, double m[16])
{
  const int viewKind = static_cast<int>(rng() % 3);
  if (viewKind == 0)
  {
    AxisMatrix(static_cast<int>(rng() % 3), m);
  }
  else if (viewKind == 1)
  {
    int d[3];
    do
    {
      for (int& c : d)
      {
        c = static_cast<int>(rng() % 5) - 2;
      }
    } while (d[0] == 0 && d[1] == 0 && d[2] == 0);
    ShearAlong(d, m);
  }
  else
  {
    const double zero[3] = { 0.0, 0.0, 0.0 };
    RandomRotation(rng, m, zero);
  }
}

/// The fuzzers' command line: MERAY_FUZZ_RAYS / `envDivisor` rays (else `defaultRays`),
/// `--fuzz-rays N` (then only the fuzzer runs) and `--fuzz-seed S` (2026).
struct FuzzOptions
{
  long long Rays;
  std::uint64_t Seed = 2026;
  bool Only = false;
};
inline FuzzOptions ParseFuzzOptions(
  int argc, char** argv, long long defaultRays, long long envDivisor)
{
  FuzzOptions o;
  o.Rays = defaultRays;
  if (const char* env = std::getenv("MERAY_FUZZ_RAYS"))
  {
    o.Rays = std::atoll(env) / envDivisor;
  }
  for (int a = 1; a + 1 < argc; ++a)
  {
    if (std::strcmp(argv[a], "--fuzz-rays") == 0)
    {
      o.Rays = std::atoll(argv[++a]);
      o.Only = true;
    }
    else if (std::strcmp(argv[a], "--fuzz-seed") == 0)
    {
      o.Seed = std::strtoull(argv[++a], nullptr, 10);
    }
  }
  return o;
}

} // namespace meraytest

#endif
