/**
 * Hexahedra and mixed cells through the exact oracle (ExactOracle.h, CGAL): the robustness
 * suite of TestRobustness for meshes that are not tetrahedral. The oracle takes the boundary
 * surface as the triangles meray crosses (each quad split along the diagonal through its
 * smallest global point id, CellShapes.h), so with warped boundary quads the exact length is
 * that of the surface meray renders.
 *
 * Every ray, in both traversal modes: path length one of the exact answers (1e-9 relative,
 * Judge::Tolerance), no lost ray, depth never decreasing, consecutive cells sharing a face or
 * the walk re-entering at a boundary face, a walk that entered leaving through a boundary
 * face (watertight), and the oracle's boundary crossings balancing.
 *
 * Meshes: curvilinear hexahedral blocks (interior points displaced: warped interior quads;
 * all points displaced: warped boundary quads too; point ids shuffled, so quad diagonals run
 * every way), and the mixed box (hexahedra, pyramids, wedges, tetrahedra; TestHelpers.h).
 * Rays aimed exactly (in the view frame the renderer walks in) at vertices, edge midpoints,
 * midpoints of both diagonals of every quad (the one the split uses and the other) and quad
 * centres, in axis, exact-shear (along lines of edges), oblique and perspective views. Then a
 * seeded fuzz over random meshes, views (eyes inside the mesh too) and aims: MERAY_FUZZ_RAYS
 * / 3 rays (default 2000); `--fuzz-rays N` (and `--fuzz-seed S`) runs only the fuzzer.
 *
 * Former known defect (test04, literal cases): rays through an edge where a cell's
 * triangulated surface folds on the mesh boundary (the diagonal of a warped boundary quad, or
 * an edge between such a quad and the cell's other faces) leave and re-enter the mesh at the
 * same depth; meray stopped the walk there, walked on across the gap outside, or (ME) counted
 * a segment twice. Fixed: the crossed-triangle history is the ray's (over all its walks), and
 * an exit at the entry's depth within rounding counts as ahead of it.
 */
#ifdef MERAY_HAVE_CGAL
#include "RobustnessScenes.h"

#include <chrono>
#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <set>

using namespace meray;
using namespace meraytest;

namespace
{
enum TargetKind
{
  TargetVertex,
  TargetEdge,
  TargetDiagonal,
  TargetQuadCentre,
  TargetKinds
};
const char* const TargetNames[TargetKinds] = { "vertex", "edge midpoint", "quad-diagonal midpoint",
  "quad centre" };
const char* const TargetPlurals[TargetKinds] = { "vertices", "edge midpoints",
  "quad-diagonal midpoints", "quad centres" };

// A point rays are aimed at: the mean of 1, 2 or 4 mesh points.
struct Target
{
  std::vector<std::int64_t> Points;
  TargetKind Kind;
};

// Every vertex, edge midpoint, quad-diagonal midpoint (both diagonals) and quad centre of the
// mesh's cells, each once.
std::vector<Target> MeshTargets(const CellMesh& m)
{
  std::set<std::vector<std::int64_t>> seen;
  std::vector<Target> out;
  auto add = [&](std::vector<std::int64_t> ids, TargetKind kind)
  {
    std::vector<std::int64_t> key = ids;
    std::sort(key.begin(), key.end());
    if (seen.insert(key).second)
    {
      out.push_back(Target{ std::move(ids), kind });
    }
  };
  for (std::int64_t c = 0; c < m.NumberOfCells(); ++c)
  {
    const std::int64_t* ids = &m.Connectivity[m.Offsets[c]];
    const ShapeFaces& faces = *GetShapeFaces(m.Shapes[c]);
    for (int f = 0; f < faces.Faces; ++f)
    {
      const int* q = faces.Vertex[f];
      const int size = faces.Size[f];
      for (int k = 0; k < size; ++k)
      {
        add({ ids[q[k]] }, TargetVertex);
        add({ ids[q[k]], ids[q[(k + 1) % size]] }, TargetEdge);
      }
      if (size == 4)
      {
        add({ ids[q[0]], ids[q[2]] }, TargetDiagonal);
        add({ ids[q[1]], ids[q[3]] }, TargetDiagonal);
        add({ ids[q[0]], ids[q[1]], ids[q[2]], ids[q[3]] }, TargetQuadCentre);
      }
    }
  }
  return out;
}

// The ray through the target's view-frame position (parallel: its x, y; perspective: the
// direction from the eye at the origin).
oracle::Ray AimAt(const Target& t, const std::vector<double>& view, bool perspective)
{
  double x[3] = { 0.0, 0.0, 0.0 };
  for (std::int64_t p : t.Points)
  {
    for (int a = 0; a < 3; ++a)
    {
      x[a] += view[3 * p + a];
    }
  }
  const double n = static_cast<double>(t.Points.size());
  oracle::Ray r;
  r.Perspective = perspective;
  r.X = perspective ? x[0] / x[2] : x[0] / n;
  r.Y = perspective ? x[1] / x[2] : x[1] / n;
  return r;
}

// Bounding-box centre and diagonal of a mesh's points.
void MeshBox(const CellMesh& m, double centre[3], double& diagonal)
{
  double lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 };
  for (std::size_t p = 0; p < m.Points.size(); p += 3)
  {
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], m.Points[p + a]);
      hi[a] = std::max(hi[a], m.Points[p + a]);
    }
  }
  diagonal = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    centre[a] = 0.5 * (lo[a] + hi[a]);
    diagonal += (hi[a] - lo[a]) * (hi[a] - lo[a]);
  }
  diagonal = std::sqrt(diagonal);
}

// Moves the rotation m so that the point `at` lands at view (0, 0, depth): depth > 0 puts an
// eye at the origin in front of it, 0 puts the eye on it.
void PlaceAt(double m[16], const double at[3], double depth)
{
  for (int i = 0; i < 3; ++i)
  {
    m[4 * i + 3] = -(m[4 * i] * at[0] + m[4 * i + 1] * at[1] + m[4 * i + 2] * at[2]);
  }
  m[11] += depth;
}

struct NamedMesh
{
  const char* Name;
  CellMesh Mesh;
  bool FoldedBoundary; ///< warped boundary quads (folds on the mesh boundary, see the top)
};

std::vector<NamedMesh> SuiteMeshes()
{
  std::vector<NamedMesh> meshes;
  meshes.push_back({ "curvilinear hexahedra (warped interior)", WarpedHexGrid(3, 0.3, 11), false });
  meshes.push_back(
    { "curvilinear hexahedra (warped boundary quads)", WarpedHexGrid(3, 0.25, 12, true), true });
  meshes.push_back({ "mixed box (hex, pyramid, wedge, tet)", MixedBox(2, 0.3, 5), false });
  return meshes;
}

void test01_oracle_on_hexahedra()
{
  // The oracle itself on hexahedra: axis rays through the grid [0, n]^3 (planar boundary,
  // warped interior) have inside length n strictly inside the square, 0 or n on its border
  // (two perturbations differ) and 0 outside, from the split boundary quads; and the
  // crossings balance (TestRobustness test01 does the same for the tetrahedral grids).
  const int n = 3;
  Judge judge(WarpedHexGrid(n, 0.3, 11));
  MERAY_CHECK(judge.Built);
  long long bad = 0, rays = 0;
  for (int axis = 0; axis < 3; ++axis)
  {
    double m[16];
    AxisMatrix(axis, m);
    judge.SetView(m);
    MERAY_CHECK(judge.GetOracle().NumberOfBoundaryFaces() == 6 * 2 * n * n);
    bad += CheckBoxLattice(judge, n, false, rays);
  }
  std::printf(
    "oracle on a warped hexahedral grid: %lld axis rays, %lld wrong answers\n", rays, bad);
  MERAY_CHECK(bad == 0);
}

// Per mesh: 3 axis views, 2 exact shear views (rays along the (1,1,0) and (1,1,1) lines of
// the lattice), 3 random rotations and 3 perspective views (eye outside), each with rays at up
// to `perView` targets of every kind (a seeded sample), both modes.
void AimedRays()
{
  const int perView = 40;
  Tally all;
  for (NamedMesh& nm : SuiteMeshes())
  {
    Judge judge(nm.Mesh);
    MERAY_CHECK(judge.Built);
    const std::vector<Target> targets = MeshTargets(nm.Mesh);
    std::vector<const Target*> byKind[TargetKinds];
    for (const Target& t : targets)
    {
      byKind[t.Kind].push_back(&t);
    }
    double centre[3], diagonal;
    MeshBox(nm.Mesh, centre, diagonal);
    std::mt19937_64 rng(4242);
    Tally kinds[TargetKinds];
    for (int v = 0; v < 11; ++v)
    {
      double m[16];
      bool perspective = false;
      if (v < 3)
      {
        AxisMatrix(v, m);
      }
      else if (v < 5)
      {
        const int d[2][3] = { { 1, 1, 0 }, { 1, 1, 1 } };
        ShearAlong(d[v - 3], m);
      }
      else
      {
        const double zero[3] = { 0.0, 0.0, 0.0 };
        RandomRotation(rng, m, zero);
        perspective = v >= 8;
        PlaceAt(m, centre, perspective ? 1.5 * diagonal : 0.0);
      }
      judge.SetView(m);
      for (int k = 0; k < TargetKinds; ++k)
      {
        std::vector<const Target*> sample = byKind[k];
        std::shuffle(sample.begin(), sample.end(), rng);
        sample.resize(std::min<std::size_t>(sample.size(), perView));
        char what[160];
        std::snprintf(what, sizeof what, "%s, view %d, %s", nm.Name, v, TargetNames[k]);
        for (const Target* t : sample)
        {
          const Verdict verdict =
            Judge1(judge, AimAt(*t, judge.GetViewPoints(), perspective), what, kinds[k]);
          all.WorstRelative = std::max(all.WorstRelative, kinds[k].WorstRelative);
          ++all.Rays;
          all.Defects += verdict.Any() ? 1 : 0;
        }
      }
    }
    for (int k = 0; k < TargetKinds; ++k)
    {
      if (kinds[k].Rays == 0)
      {
        continue;
      }
      char label[160];
      std::snprintf(label, sizeof label, "%s: rays at %s", nm.Name, TargetPlurals[k]);
      Report(label, kinds[k]);
    }
  }
  Report("hexahedral and mixed meshes, aimed rays (all)", all);
}

void test02_aimed_rays()
{
  AimedRays();
}

void test03_lattice_rays()
{
  // Axis and shear lattice rays over the warped grids and the mixed box (every quarter unit:
  // vertices, edge midpoints and quad centres of the planar boundary, the lattice lines of
  // the undisplaced planes), as TestRobustness does for the tetrahedral grids.
  Tally t;
  for (NamedMesh& nm : SuiteMeshes())
  {
    Judge judge(nm.Mesh);
    for (int axis = 0; axis < 3; ++axis)
    {
      double m[16];
      AxisMatrix(axis, m);
      judge.SetView(m);
      LatticeRays(judge, -0.25, 5.25, 0.25, nm.Name, t);
    }
    double m[16];
    const int d[3] = { 1, 1, 1 };
    ShearAlong(d, m);
    judge.SetView(m);
    LatticeRays(judge, -6.0, 6.0, 0.5, nm.Name, t);
  }
  Report("hexahedral and mixed meshes, axis and shear lattices", t);
}

// One literal hexahedral mesh (hexadecimal coordinates, exact) and one ray through it.
struct LiteralCase
{
  const char* What;
  std::vector<double> Points;
  std::vector<std::int64_t> Hexahedra;
  double DataToView[16];
  double X, Y;
};

bool test04_folded_boundary_regressions()
{
  // Found by test02 (WarpedHexGrid(3, 0.25, 12, true)); each reduced to the cells of that grid
  // the ray crosses, ids renumbered in the same order (so every quad splits alike). Parallel
  // rays; the ray passes exactly through the fold (an edge of the split) of a warped quad on
  // the mesh boundary, where it leaves and re-enters the mesh at the same depth.
  const LiteralCase cases[] = {
    // A: one hexahedron, the ray through the diagonal of its top quad (local 4-5-6-7, point
    // ids 5, 2, 3, 7, split along 2-7; a reflex fold seen from inside): it leaves and
    // re-enters the cell at depth 2.4658014945376427; both modes stop there:
    // 0.5212677710136977 instead of the exact 1.0448134808419405.
    { "A: one hexahedron, ray through a folded boundary quad's diagonal",
      { 0x1.12f9224f667e7p+0, 0x1.7b911dc47a54fp+1, 0x1.f464fee898eb2p+0, 0x1.168d48b83a6b1p+1,
        0x1.04b30eeccadfap+1, 0x1.0925d19894469p+1, 0x1.1a6c117fcf795p+1, 0x1.0669f7c11f6bdp+1,
        0x1.85f16865e2dp+1, 0x1.19aee05dff45bp+1, 0x1.9dbd17b6d60dep+1, 0x1.8b8b39d9d5fbp+1,
        0x1.975a24c0b05d9p-1, 0x1.0c85ec5f8035ep+1, 0x1.0c157237f99b5p+1, 0x1.8c2df4a5eb7c4p-1,
        0x1.e8c8426100c1ap+0, 0x1.9a8ce6d2a925bp+1, 0x1.1a88a7eca90d8p+1, 0x1.6a6793e853164p+1,
        0x1.dd494f69b01b2p+0, 0x1.24a4c7079af53p+0, 0x1.70d4cc885828p+1, 0x1.71f3f40b59c84p+1 },
      { 4, 1, 6, 0, 5, 2, 3, 7 }, { 0, 0, 1, 0, 1, -1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1 },
      2.9683435226876052, -0.79102035003108961 },
    // B: one hexahedron seen along data x, the ray through an edge between two triangles of
    // its surface where it leaves the cell and comes back: both modes give 1.3634116587987322
    // (they walk on outside) instead of 0.40020120632120304.
    { "B: one hexahedron, ray leaving and re-entering it at a boundary fold",
      { 0x1.03fd3bf09433ep+1, 0x1.f4edbfc7fbfbbp+0, 0x1.bf5a8d5edfa32p-1, 0x1.7d569e9a890f5p+1,
        0x1.65723352c1aebp+1, 0x1.ff2cb2915f8b7p+0, 0x1.906fbc416af07p+1, 0x1.6c98e48c72887p+1,
        0x1.ec8ee9acfb495p-1, 0x1.759fde0cff3cep+1, 0x1.ed2f1597b6de6p+0, 0x1.a7d9fb71a13dep-1,
        0x1.168d48b83a6b1p+1, 0x1.04b30eeccadfap+1, 0x1.0925d19894469p+1, 0x1.9e545f6871aeap+1,
        0x1.19c8149190a0ep+1, 0x1.02ef970da8e3fp+1, 0x1.1a88a7eca90d8p+1, 0x1.6a6793e853164p+1,
        0x1.dd494f69b01b2p+0, 0x1.004f23afea32bp+1, 0x1.6006eaf9898cep+1, 0x1.878403b2bf202p-1 },
      { 0, 3, 2, 7, 4, 5, 1, 6 }, { 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0, 1 },
      2.7907485295696799, 1.3145394701349091 },
    // C: two hexahedra, oblique view; the ray enters the second through the shared quad
    // exactly on an edge where that cell's boundary folds, leaves it at once and re-enters it
    // at depth 0.90325904433049164. EME is right (1.2590634603633069); ME counts the last
    // segment twice: 2.4069964050850521.
    { "C: two hexahedra, ME counts a re-entered segment twice",
      { 0x1.03fd3bf09433ep+1, 0x1.f4edbfc7fbfbbp+0, 0x1.bf5a8d5edfa32p-1, 0x1.0003eb470701dp+1,
        0x1.a788dcd9ee40cp-1, -0x1.b1d9c3877e945p-3, 0x1.7399955258fadp+1, 0x1.96882b3f526c8p-1,
        -0x1.99b5fb401d5cep-3, 0x1.073d183a00abp+1, 0x1.ea877668cc798p+0, 0x1.9c9d382856ab8p-3,
        0x1.6094c937fe071p+1, 0x1.13263eeddf285p+0, 0x1.3eaaa19ec243ap+0, 0x1.906fbc416af07p+1,
        0x1.6c98e48c72887p+1, 0x1.ec8ee9acfb495p-1, 0x1.759fde0cff3cep+1, 0x1.ed2f1597b6de6p+0,
        0x1.a7d9fb71a13dep-1, 0x1.0919852d59f2fp+1, 0x1.7e9d69a6ef83ap+1, 0x1.4224d932932ecp-3,
        0x1.90ed692346c7p+1, 0x1.d46e87c973e4p+0, -0x1.99cf0ce34c022p-4, 0x1.1b07cad0a6b86p+1,
        0x1.abf9a8af4a457p-1, 0x1.01292bddd0322p+0, 0x1.72e45fdfa1fbfp+1, 0x1.7732e2a8fc8aep+1,
        0x1.54f358bffd068p-5, 0x1.004f23afea32bp+1, 0x1.6006eaf9898cep+1, 0x1.878403b2bf202p-1 },
      { 1, 2, 8, 3, 9, 4, 6, 0, 3, 8, 10, 7, 0, 6, 5, 11 },
      { 0.24948454315387369, -0.0095643160971167207, 0.96833154786204179, -1.8098523920104848,
        0.92907574047353136, 0.28435315224909996, -0.2365619438319691, -1.4657974394272086,
        -0.27308557484946455, 0.95867189833831823, 0.079827690343282187, -1.1525655472704655, 0, 0,
        0, 1 },
      -1.1313992627046257, 1.4651842681515868 },
  };
  Tally t;
  for (const LiteralCase& c : cases)
  {
    CellMesh mesh;
    mesh.Points = c.Points;
    mesh.Scalars.assign(c.Points.size() / 3, 0.0);
    for (std::size_t h = 0; h < c.Hexahedra.size(); h += 8)
    {
      const std::int64_t* v = &c.Hexahedra[h];
      mesh.AddCell(ShapeHexahedron, { v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7] });
    }
    Judge judge(mesh);
    MERAY_CHECK(judge.Built);
    judge.SetView(c.DataToView);
    oracle::Ray r;
    r.X = c.X;
    r.Y = c.Y;
    Judge1(judge, r, c.What, t);
  }
  std::printf("folded boundary quads (literal, former defects): %lld of %lld rays defective\n",
    t.Defects, t.Rays);
  return t.Defects == 0;
}

void test05_fuzz_regressions()
{
  // Found by long fuzz runs (seeds 7 and 11, 150,000 and 60,000 rays); the fuzzer's meshes
  // rebuilt from their parameters. Boundary-warped grids: a warped hexahedron is not convex,
  // and the vertex MakeFrontFace took as its inner side could lie beyond a folded boundary
  // triangle, which then lost its entry (lengths 0 or too short); now the cell's volume gives
  // the entering sign. Scene 281: an ME face record of a nearly edge-on face (condition ~1e4)
  // gave a depth 1e-5 off; records are now kept only below condition 1e3.
  struct FuzzCase
  {
    int N;
    double Warp;
    std::uint32_t Seed;
    bool Boundary, Perspective;
    double DataToView[16];
    double X, Y;
  };
  const FuzzCase cases[] = {
    // seed 7 scene 281 view 0: EME 1.4335724937929806, ME 1.4335869348301169,
    // exact 1.4335724937929804.
    { 2, 0.094099999999999989, 2328428738u, false, true,
      { 0.56663689129729633, 0.81665286770083956, -0.10954783017901784, -0.95446681967864466,
        0.70762056547689944, -0.5504191550286992, -0.44307097523043137, -0.11017682656206884,
        -0.42213240663930196, 0.17354206249058909, -0.88976816295674621, 1.7795376245028494, 0, 0,
        0, 1 },
      -1.3131846322449368, -3.1260023997945443 },
    // seed 7 scene 293 view 1: EME 0.18610888884209287, ME 0.18610888884209298, exact
    // 0.23825067174223502.
    { 2, 0.31424999999999997, 1987864375u, true, false,
      { -0.10462803837934342, -0.10593519738560453, 0.9888532285125855, 0, -0.99148544665538363,
        -0.066394790765410328, -0.11201937702822579, 0, 0.077521498021291269, -0.99215395262735817,
        -0.098086449780000251, 0, 0, 0, 0, 1 },
      0.35384137634954005, -0.025089717394686004 },
    // seed 7 scene 293 view 1: EME 0.68405962271343168, ME 0.68405962271343179, exact
    // 0.81438222265746596.
    { 2, 0.31424999999999997, 1987864375u, true, false,
      { -0.10462803837934342, -0.10593519738560453, 0.9888532285125855, 0, -0.99148544665538363,
        -0.066394790765410328, -0.11201937702822579, 0, 0.077521498021291269, -0.99215395262735817,
        -0.098086449780000251, 0, 0, 0, 0, 1 },
      0.21213346325147611, -0.11535220163637647 },
    // seed 7 scene 293 view 2: EME 0, ME 0, exact 0.26306197622962701.
    { 2, 0.31424999999999997, 1987864375u, true, false,
      { 1, 0, 0.5, 0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1 }, -0.15980076799785956,
      0.47081605005446603 },
    // seed 11 scene 73 view 2: EME 0, ME 0, exact 2.1228047710694038.
    { 2, 0.36114999999999997, 3790587331u, true, true,
      { 1, 0, 0, -0.98371456932716494, 0, 1, 0, -0.99310861236659553, 0, 0, 1, 5.934047228158903, 0,
        0, 0, 1 },
      -0.026246856849393534, 0.04910652657205819 },
    // seed 11 scene 73 view 3: EME 0, ME 0, exact 0.64101606939748035.
    { 2, 0.36114999999999997, 3790587331u, true, false,
      { 1, 0, -1, 0, 0, 1, -1, 0, 0, 0, 1, 0, 0, 0, 0, 1 }, 1.0477680051708236,
      1.5841082556125343 },
  };
  Tally t;
  for (const FuzzCase& c : cases)
  {
    Judge judge(WarpedHexGrid(c.N, c.Warp, c.Seed, c.Boundary));
    MERAY_CHECK(judge.Built);
    judge.SetView(c.DataToView);
    oracle::Ray r;
    r.Perspective = c.Perspective;
    r.X = c.X;
    r.Y = c.Y;
    Judge1(judge, r, "fuzz regression", t);
  }
  Report("fuzz regressions (literal, warped hexahedra)", t);
  MERAY_CHECK(t.Defects == 0);
}

// Random seeded meshes, views and aims; returns the number of rays judged.
long long Fuzz(long long rays, std::uint64_t seed)
{
  std::mt19937_64 rng(seed);
  Tally t;
  long long done = 0;
  int sceneIndex = 0, invalid = 0;
  const auto start = std::chrono::steady_clock::now();
  while (done < rays)
  {
    const int kind = static_cast<int>(rng() % 3);
    const int n = 2 + static_cast<int>(rng() % 2);
    const std::uint32_t meshSeed = static_cast<std::uint32_t>(rng());
    const double warp = 0.05 + 0.35 * static_cast<double>(rng() % 1000) / 1000.0;
    char mesh[128];
    CellMesh cells;
    if (kind == 2)
    {
      cells = MixedBox(n, warp, meshSeed);
      std::snprintf(mesh, sizeof mesh, "MixedBox(%d, %.17g, %u)", n, warp, meshSeed);
    }
    else
    {
      cells = WarpedHexGrid(n, warp, meshSeed, kind == 1);
      std::snprintf(mesh, sizeof mesh, "WarpedHexGrid(%d, %.17g, %u, %s)", n, warp, meshSeed,
        kind == 1 ? "true" : "false");
      // Large warps can invert a corner (seed 7 scene 124: 7 of 27 hexahedra): an invalid
      // mesh, whose cells' surfaces may fold through themselves; not a traversal question.
      if (InvertedHexahedra(cells) > 0)
      {
        ++invalid;
        continue;
      }
    }
    Judge judge(cells);
    if (!judge.Built)
    {
      continue;
    }
    const std::vector<Target> targets = MeshTargets(cells);
    double centre[3], diagonal;
    MeshBox(cells, centre, diagonal);
    for (int v = 0; v < 4 && done < rays; ++v)
    {
      double m[16];
      RandomView(rng, m);
      // Perspective: the eye outside in front of the centre, or inside the mesh at a point
      // off every lattice plane (an eye on a boundary face has no unique inside).
      const int eye = static_cast<int>(rng() % 3);
      const bool perspective = eye != 0;
      if (eye == 1)
      {
        PlaceAt(m, centre, 1.5 * diagonal);
      }
      else if (eye == 2)
      {
        const double at[3] = { 0.37 + static_cast<double>(rng() % n),
          0.41 + static_cast<double>(rng() % n), 0.43 + static_cast<double>(rng() % n) };
        PlaceAt(m, at, 0.0);
      }
      judge.SetView(m);
      char what[256];
      std::snprintf(
        what, sizeof what, "fuzz seed %" PRIu64 " scene %d view %d %s", seed, sceneIndex, v, mesh);
      for (int r = 0; r < 100 && done < rays; ++r, ++done)
      {
        const Target& target = targets[rng() % targets.size()];
        oracle::Ray ray = AimAt(target, judge.GetViewPoints(), perspective);
        if (rng() % 4 == 0)
        {
          // Random rays between the aimed ones.
          std::uniform_real_distribution<double> u(-1.0, 1.0);
          ray.X = perspective ? u(rng) : centre[0] + 0.8 * diagonal * u(rng);
          ray.Y = perspective ? u(rng) : centre[1] + 0.8 * diagonal * u(rng);
        }
        Judge1(judge, ray, what, t);
      }
    }
    ++sceneIndex;
  }
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz (hexahedra, mixed): seed %" PRIu64 ", %d scenes (%d with inverted "
              "hexahedra left out), %lld rays, %lld defective, worst relative length error %.1e "
              "(%.1f s)\n",
    seed, sceneIndex, invalid, t.Rays, t.Defects, t.WorstRelative, seconds);
  MERAY_CHECK(t.Defects == 0);
  return t.Rays;
}
} // namespace

int main(int argc, char** argv)
{
  const FuzzOptions fuzz = ParseFuzzOptions(argc, argv, 2000, 3);
  if (!fuzz.Only)
  {
    test01_oracle_on_hexahedra();
    test02_aimed_rays();
    test03_lattice_rays();
    MERAY_CHECK(test04_folded_boundary_regressions());
    test05_fuzz_regressions();
  }
  Fuzz(fuzz.Rays, fuzz.Seed);
  std::printf("judged %lld rays, %lld defective, worst relative length error %.1e\n", Totals().Rays,
    Totals().Defects, Totals().WorstRelative);
  return Finish("TestRobustnessCells");
}
#else
#include <cstdio>
int main()
{
  std::printf("CGAL not found at configure time: no exact oracle, nothing judged\n");
  return 1;
}
#endif
