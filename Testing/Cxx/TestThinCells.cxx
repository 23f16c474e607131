/**
 * Near-flat and needle hexahedra, wedges and pyramids through the exact oracle (ExactOracle.h,
 * CGAL), at thicknesses 1e-10 and 1e-13: the exit among several crossed triangles of such a
 * cell and the sign a ray enters it with are decided exactly (CompareCrossingDepths,
 * SurfaceVolumeSign); this holds them to it, through TraceRay and through full Render() images.
 *
 * Meshes: the 3^3 grid on the lines {0, 1, 1 + h, 2 + h} of each axis (thin slabs, needles of
 * section h x h, a cube of side h, among unit cubes; interior points displaced by up to h / 5,
 * so the thin cells' quads are warped at their own scale), and the same without its eight
 * corner cubes (three crossing thin plates: the thin cells alone decide every path length).
 * Hexahedra as they are, each as 2 wedges, or as 6 pyramids around its centre.
 *
 * test01: rays aimed exactly at every vertex, edge midpoint and quad centre, in axis views
 * (rays along the thin plates), random rotations and perspective views, both modes, judged as
 * in TestRobustnessCells (path length one of the exact answers within 1e-9, no lost ray,
 * depth order, adjacency, watertight). test02: 32 x 32 Render() images of the same views, every
 * pixel's path length against the oracle (plus float32 rounding), no lost ray. test03: flat
 * (zero-volume) plates of hexahedra and wedges between unit cubes, and alone.
 */
#ifdef MERAY_HAVE_CGAL
#include "RobustnessScenes.h"

#include <array>
#include <cstdio>
#include <map>
#include <set>

using namespace meray;
using namespace meraytest;

namespace
{
enum CellKind
{
  Hexahedra,
  Wedges,
  Pyramids
};
const char* const KindNames[3] = { "hexahedra", "wedges", "pyramids" };

// The thin grid (see the file comment); `cross` leaves out the corner cubes.
CellMesh ThinGrid(double h, CellKind kind, bool cross, std::uint32_t seed)
{
  CellMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2 * h, 0.2 * h);
  const double line[4] = { 0.0, 1.0, 1.0 + h, 2.0 + h };
  std::map<std::array<int, 3>, std::int64_t> lattice;
  auto P = [&](int i, int j, int k)
  {
    const std::array<int, 3> key{ i, j, k };
    auto it = lattice.find(key);
    if (it != lattice.end())
    {
      return it->second;
    }
    double x = line[i], y = line[j], z = line[k];
    if (i > 0 && i < 3 && j > 0 && j < 3 && k > 0 && k < 3)
    {
      x += jitter(rng);
      y += jitter(rng);
      z += jitter(rng);
    }
    const std::int64_t id = m.AddPoint(x, y, z, x + 2 * y + 3 * z);
    lattice[key] = id;
    return id;
  };
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      for (int k = 0; k < 3; ++k)
      {
        if (cross && i != 1 && j != 1 && k != 1)
        {
          continue;
        }
        std::int64_t v[8];
        for (int c = 0; c < 8; ++c)
        {
          v[c] = P(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        }
        const std::int64_t q[8] = { v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6] };
        if (kind == Hexahedra)
        {
          m.AddCell(ShapeHexahedron, { q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7] });
        }
        else if (kind == Wedges)
        {
          m.AddCell(ShapeWedge, { q[0], q[1], q[2], q[4], q[5], q[6] });
          m.AddCell(ShapeWedge, { q[0], q[2], q[3], q[4], q[6], q[7] });
        }
        else
        {
          double c[3] = { 0.0, 0.0, 0.0 };
          for (std::int64_t p : q)
          {
            for (int a = 0; a < 3; ++a)
            {
              c[a] += 0.125 * m.Points[3 * p + a];
            }
          }
          const std::int64_t centre = m.AddPoint(c[0], c[1], c[2], c[0] + 2 * c[1] + 3 * c[2]);
          const ShapeFaces& hf = *GetShapeFaces(ShapeHexahedron);
          for (int f = 0; f < 6; ++f)
          {
            m.AddCell(ShapePyramid,
              { q[hf.Vertex[f][3]], q[hf.Vertex[f][2]], q[hf.Vertex[f][1]], q[hf.Vertex[f][0]],
                centre });
          }
        }
      }
    }
  }
  return m;
}

// Every vertex, edge midpoint and quad centre of the mesh's faces, each once (ids averaged).
std::vector<std::vector<std::int64_t>> Targets(const CellMesh& m)
{
  std::set<std::vector<std::int64_t>> seen;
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
        std::vector<std::int64_t> edge = { ids[q[k]], ids[q[(k + 1) % size]] };
        std::sort(edge.begin(), edge.end());
        seen.insert({ ids[q[k]] });
        seen.insert(edge);
      }
      if (size == 4)
      {
        std::vector<std::int64_t> quad = { ids[q[0]], ids[q[1]], ids[q[2]], ids[q[3]] };
        std::sort(quad.begin(), quad.end());
        seen.insert(quad);
      }
    }
  }
  return { seen.begin(), seen.end() };
}

oracle::Ray AimAt(
  const std::vector<std::int64_t>& ids, const std::vector<double>& view, bool perspective)
{
  double x[3] = { 0.0, 0.0, 0.0 };
  for (std::int64_t p : ids)
  {
    for (int a = 0; a < 3; ++a)
    {
      x[a] += view[3 * p + a];
    }
  }
  const double n = static_cast<double>(ids.size());
  oracle::Ray r;
  r.Perspective = perspective;
  r.X = perspective ? x[0] / x[2] : x[0] / n;
  r.Y = perspective ? x[1] / x[2] : x[1] / n;
  return r;
}

// View v of the suite: 0-2 axis views, 3-5 random rotations, 6-8 perspective (eye outside).
bool SuiteView(int v, std::mt19937_64& rng, double m[16])
{
  if (v < 3)
  {
    AxisMatrix(v, m);
    return false;
  }
  const double zero[3] = { 0.0, 0.0, 0.0 };
  RandomRotation(rng, m, zero);
  const double centre[3] = { 1.0, 1.0, 1.0 };
  const bool perspective = v >= 6;
  for (int i = 0; i < 3; ++i)
  {
    m[4 * i + 3] = -(m[4 * i] * centre[0] + m[4 * i + 1] * centre[1] + m[4 * i + 2] * centre[2]);
  }
  m[11] += perspective ? 6.0 : 0.0;
  return perspective;
}
constexpr int SuiteViews = 9;

struct NamedMesh
{
  std::string Name;
  CellMesh Mesh;
};

std::vector<NamedMesh> SuiteMeshes()
{
  std::vector<NamedMesh> out;
  for (double h : { 1e-10, 1e-13 })
  {
    for (int kind = 0; kind < 3; ++kind)
    {
      for (bool cross : { false, true })
      {
        char name[120];
        std::snprintf(name, sizeof name, "%s, thickness %g%s", KindNames[kind], h,
          cross ? ", crossing plates" : "");
        out.push_back(
          { name, ThinGrid(h, static_cast<CellKind>(kind), cross, 17u + 3u * kind + cross) });
      }
    }
  }
  return out;
}

void test01_aimed_rays()
{
  Tally all;
  for (NamedMesh& nm : SuiteMeshes())
  {
    Judge judge(nm.Mesh);
    MERAY_CHECK(judge.Built);
    const auto targets = Targets(nm.Mesh);
    std::mt19937_64 rng(99);
    Tally t;
    for (int v = 0; v < SuiteViews; ++v)
    {
      double m[16];
      const bool perspective = SuiteView(v, rng, m);
      judge.SetView(m);
      char what[200];
      std::snprintf(what, sizeof what, "%s, view %d", nm.Name.c_str(), v);
      for (const auto& target : targets)
      {
        Judge1(judge, AimAt(target, judge.GetViewPoints(), perspective), what, t);
      }
    }
    Report(nm.Name.c_str(), t);
    all.Rays += t.Rays;
    all.Defects += t.Defects;
    all.WorstRelative = std::max(all.WorstRelative, t.WorstRelative);
  }
  Report("thin cells, aimed rays (all)", all);
  MERAY_CHECK(all.Defects == 0);
}

// A mesh with its topology and a renderer of constant attenuation (path lengths only).
struct ImageScene
{
  explicit ImageScene(const CellMesh& cells)
    : Grid(cells)
    , Function(ConstantAttenuation(-1e9, 1e9, 0.0))
  {
    this->Mesh.SetCells(this->Grid.Connectivity.data(), this->Grid.Offsets.data(),
      this->Grid.Shapes.data(), this->Grid.NumberOfCells());
    this->Mesh.SetNumberOfPoints(this->Grid.Points.size() / 3);
    this->Built = this->Mesh.Build();
    this->Render.SetMesh(&this->Mesh);
    this->Render.SetPoints(this->Grid.Points.data());
    this->Render.SetScalars(this->Grid.Scalars.data(), false);
    this->Render.SetTransferFunction(&this->Function);
  }
  CellMesh Grid;
  TransferFunction Function;
  UnstructuredMesh Mesh;
  Renderer Render;
  bool Built = false;
};

// Render()s `scene` in view `m` (size x size pixels over the mesh's projection, both modes) and
// judges every pixel's path length against the oracle; returns the defective pixels.
long long JudgeImage(ImageScene& scene, const double m[16], bool perspective, int size,
  const char* what, long long& pixels)
{
  View view;
  view.Type = perspective ? Projection::Perspective : Projection::Parallel;
  view.Width = view.Height = size;
  view.PixelOffset = 0.5;
  std::copy(m, m + 16, view.DataToView);
  const std::vector<double> vp = oracle::ToViewFrame(scene.Grid.Points, view);
  double lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 };
  double rlo[2] = { 1e300, 1e300 }, rhi[2] = { -1e300, -1e300 }; // in ray coordinates
  for (std::size_t p = 0; p < vp.size(); p += 3)
  {
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], vp[p + a]);
      hi[a] = std::max(hi[a], vp[p + a]);
    }
    for (int a = 0; a < 2; ++a)
    {
      const double r = perspective ? vp[p + a] / vp[p + 2] : vp[p + a];
      rlo[a] = std::min(rlo[a], r);
      rhi[a] = std::max(rhi[a], r);
    }
  }
  const double span = 1.05 * std::max(rhi[0] - rlo[0], rhi[1] - rlo[1]);
  view.DX = view.DY = span / size;
  view.X0 = 0.5 * (rlo[0] + rhi[0]) - 0.5 * span;
  view.Y0 = 0.5 * (rlo[1] + rhi[1]) - 0.5 * span;
  const double extent = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
    (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
  oracle::Scene oracleScene(vp, scene.Grid.Connectivity, scene.Grid.Offsets, scene.Grid.Shapes);
  long long bad = 0;
  std::vector<float> rgba(4 * size * size), length(size * size);
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    RenderOptions options;
    options.Mode = mode;
    options.NumberOfThreads = 2;
    MERAY_CHECK(scene.Render.Render(view, options, rgba.data(), length.data()));
    MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
    for (int j = 0; j < size; ++j)
    {
      for (int i = 0; i < size; ++i)
      {
        const oracle::Ray ray = oracle::PixelRay(view, i, j);
        double exactLo, exactHi;
        bool closed = true;
        oracleScene.BoundaryLengthRange(ray, exactLo, exactHi, &closed);
        const double got = length[static_cast<std::size_t>(j) * size + i];
        // 1e-9 of the extent (Judge::Tolerance) and the float32 rounding of the output.
        const double tol = 1e-9 * std::max(exactHi, extent * ray.LengthScale()) + 1.2e-7 * exactHi;
        bool ok = closed && got >= exactLo - tol && got <= exactHi + tol;
        if (ok && exactHi - exactLo > tol)
        {
          ok = false;
          for (int p = 0; p < oracle::NumberOfPerturbations && !ok; ++p)
          {
            ok = std::fabs(got - oracleScene.BoundaryLength(ray, p)) <= tol;
          }
        }
        ++pixels;
        if (!ok)
        {
          if (++bad <= 5)
          {
            std::printf("DEFECT %s (%s): pixel (%d, %d) ray X=%.17g Y=%.17g length %.9g exact "
                        "[%.17g, %.17g]\n",
              what, mode == TraversalMode::ME ? "ME" : "EME", i, j, ray.X, ray.Y, got, exactLo,
              exactHi);
          }
        }
      }
    }
  }
  return bad;
}

void test02_render_images()
{
  long long pixels = 0, bad = 0;
  for (NamedMesh& nm : SuiteMeshes())
  {
    ImageScene scene(nm.Mesh);
    MERAY_CHECK(scene.Built);
    std::mt19937_64 rng(99);
    long long meshBad = 0, meshPixels = 0;
    for (int v = 0; v < SuiteViews; ++v)
    {
      double m[16];
      const bool perspective = SuiteView(v, rng, m);
      char what[200];
      std::snprintf(what, sizeof what, "%s, view %d", nm.Name.c_str(), v);
      meshBad += JudgeImage(scene, m, perspective, 32, what, meshPixels);
    }
    std::printf(
      "%-52s %7lld pixels (Render), %lld defective\n", nm.Name.c_str(), meshPixels, meshBad);
    pixels += meshPixels;
    bad += meshBad;
  }
  std::printf("thin cells, Render() images: %lld pixels, %lld defective\n", pixels, bad);
  MERAY_CHECK(bad == 0);
}

void test03_flat_plates()
{
  // The grid with h = 0: its middle layers have zero volume (their points coplanar in pairs),
  // on the input coordinates, whatever the view transform's rounding makes of them; the
  // crossing plates alone are all flat, so there rays see nothing. Literal: ThinGrid(0, kind,
  // cross, 5) (interior points not displaced: a zero jitter). Hexahedra and wedges: the flat
  // grid of pyramids has pyramids on zero-area bases (a flat hexahedron's side quads), on
  // which the oracle's boundary crossings do not balance (it reports negative lengths), so it
  // cannot judge them.
  long long pixels = 0, bad = 0;
  for (int kind = 0; kind < 2; ++kind)
  {
    for (bool cross : { false, true })
    {
      ImageScene scene(ThinGrid(0.0, static_cast<CellKind>(kind), cross, 5));
      MERAY_CHECK(scene.Built);
      std::mt19937_64 rng(7);
      for (int v = 0; v < SuiteViews; ++v)
      {
        double m[16];
        const bool perspective = SuiteView(v, rng, m);
        char what[200];
        std::snprintf(what, sizeof what, "flat %s%s, view %d", KindNames[kind],
          cross ? " (plates only)" : "", v);
        bad += JudgeImage(scene, m, perspective, 24, what, pixels);
      }
    }
  }
  std::printf("flat plates, Render() images: %lld pixels, %lld defective\n", pixels, bad);
  MERAY_CHECK(bad == 0);
}
} // namespace

int main()
{
  test01_aimed_rays();
  test02_render_images();
  test03_flat_plates();
  return Finish("TestThinCells");
}
#else
#include <cstdio>
int main()
{
  std::printf("CGAL not found at configure time: no exact oracle, nothing judged\n");
  return 1;
}
#endif
