/**
 * Progress and abort in the core: the callbacks of Renderer::Render (RenderOptions::Progress)
 * UnstructuredMesh::Build (SetProgress) and VolumeFile::Read see increasing fractions in [0, 1]
 * ending at 1; returning false stops the work, and the next render or build is whole and equal, bit
 * for bit, to an uninterrupted one.
 */
#include "TestHelpers.h"
#include "VolumeFile.h"

#include <sstream>
#include <string>

using namespace meray;
using namespace meraytest;

namespace
{
TransferFunction Ramp(int n)
{
  TransferFunction tf;
  tf.SetColor({ 0.0, 6.0 * n }, { 1, 0, 0, 0, 0, 1 }, true);
  tf.SetAttenuation({ 0.0, 6.0 * n }, { 1.0, 2.0 }, true);
  MERAY_CHECK(tf.Build());
  return tf;
}

// 128 x 128 parallel rays over [-0.25, 1.25]^2, the unit cube turned about y: 256 tiles of 8.
View TiltedView()
{
  View v;
  v.Width = v.Height = 128;
  v.X0 = v.Y0 = -0.25;
  v.DX = v.DY = 1.5 / 128;
  const double c = std::cos(0.4), s = std::sin(0.4);
  const double m[16] = { c, 0, s, 0.5 - 0.5 * c - 0.5 * s, 0, 1, 0, 0, -s, 0, c,
    0.5 + 0.5 * s - 0.5 * c, 0, 0, 0, 1 };
  std::copy(m, m + 16, v.DataToView);
  return v;
}

// Tiles of 8 pixels, so that the view has enough of them for many progress calls.
RenderOptions TiledOptions(TraversalMode mode, int threads)
{
  RenderOptions options;
  options.Mode = mode;
  options.NumberOfThreads = threads;
  options.TileSize = 8;
  return options;
}

bool Increasing(const std::vector<double>& f)
{
  for (std::size_t k = 0; k < f.size(); ++k)
  {
    if (!(f[k] >= 0.0 && f[k] <= 1.0) || (k > 0 && !(f[k] > f[k - 1])))
    {
      return false;
    }
  }
  return !f.empty() && f.back() == 1.0;
}

bool Contains(const std::string& text, const char* word)
{
  return text.find(word) != std::string::npos;
}

void test01_render_progress()
{
  MeshRenderer scene(MakeGrid(8, false, 1.0 / 8), Ramp(8));
  const View v = TiltedView();
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    for (int threads : { 1, 2 })
    {
      RenderOptions options = TiledOptions(mode, threads);
      std::vector<float> plain(4 * 128 * 128), observed(plain.size());
      MERAY_CHECK(scene.Render.Render(v, options, plain.data(), nullptr));
      std::vector<double> fractions;
      options.Progress = [&](double f)
      {
        fractions.push_back(f);
        return true;
      };
      MERAY_CHECK(scene.Render.Render(v, options, observed.data(), nullptr));
      std::printf("mode %d, %d threads: %zu progress calls\n", static_cast<int>(mode), threads,
        fractions.size());
      MERAY_CHECK(Increasing(fractions));
      // About every 1 % of 256 tiles (every 2 tiles), at most, and never per ray.
      MERAY_CHECK(fractions.size() >= 2 && fractions.size() <= 129);
      MERAY_CHECK(!scene.Render.WasAborted());
      MERAY_CHECK(observed == plain);
    }
  }
}

void test02_render_abort()
{
  MeshRenderer scene(MakeGrid(8, false, 1.0 / 8), Ramp(8));
  const View v = TiltedView();
  for (TraversalMode mode : { TraversalMode::EME, TraversalMode::ME })
  {
    for (int threads : { 1, 2 })
    {
      RenderOptions options = TiledOptions(mode, threads);
      std::vector<float> reference(4 * 128 * 128), image(reference.size());
      {
        MeshRenderer fresh(MakeGrid(8, false, 1.0 / 8), Ramp(8));
        MERAY_CHECK(fresh.Render.Render(v, options, reference.data(), nullptr));
      }
      int calls = 0;
      options.Progress = [&](double f)
      {
        ++calls;
        return f < 0.3;
      };
      MERAY_CHECK(!scene.Render.Render(v, options, image.data(), nullptr));
      MERAY_CHECK(scene.Render.WasAborted());
      MERAY_CHECK(Contains(scene.Render.Error(), "aborted"));
      MERAY_CHECK(image != reference);
      // Reports every 2 tiles of 256 at least (thread 0 reports when 2 more are done, by any
      // thread): the first at 0.3 or more, 78 / 256, stops the frame; nothing is called after.
      const int callsAtAbort = calls;
      MERAY_CHECK(threads == 1 ? calls == 39 : calls >= 1 && calls <= 39);
      options.Progress = nullptr;
      MERAY_CHECK(scene.Render.Render(v, options, image.data(), nullptr));
      MERAY_CHECK(!scene.Render.WasAborted());
      MERAY_CHECK(scene.Render.Error().empty());
      MERAY_CHECK(image == reference);
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().LostRays == 0);
      MERAY_CHECK(scene.Render.GetLastFrameStatistics().MissingRays == 0);
      // A frame aborted at its first report stops as well.
      options.Progress = [](double) { return false; };
      MERAY_CHECK(!scene.Render.Render(v, options, image.data(), nullptr));
      MERAY_CHECK(scene.Render.WasAborted());
      options.Progress = [](double) { return true; };
      MERAY_CHECK(scene.Render.Render(v, options, image.data(), nullptr));
      MERAY_CHECK(image == reference);
      std::printf("mode %d, %d threads: aborted after %d calls\n", static_cast<int>(mode), threads,
        callsAtAbort);
    }
  }
}

bool SameTopology(const UnstructuredMesh& a, const UnstructuredMesh& b)
{
  if (a.GetNumberOfCells() != b.GetNumberOfCells() || a.GetBoundaryFaces() != b.GetBoundaryFaces())
  {
    return false;
  }
  for (std::int64_t c = 0; c < a.GetNumberOfCells(); ++c)
  {
    for (int f = 0; f < 4; ++f)
    {
      if (a.GetNeighbor(c, f) != b.GetNeighbor(c, f))
      {
        return false;
      }
    }
  }
  return true;
}

void test03_topology_progress_and_abort()
{
  // 20^3 cubes of 6 tetrahedra: 48,000 cells, enough for reports inside the neighbour search.
  const GridMesh g = MakeGrid(20, false);
  const std::int64_t cells = static_cast<std::int64_t>(g.Cells.size() / 4);
  UnstructuredMesh reference;
  reference.SetCells(g.Cells.data(), cells);
  reference.SetNumberOfPoints(g.Points.size() / 3);
  MERAY_CHECK(reference.Build());
  for (int threads : { 1, 2 })
  {
    UnstructuredMesh mesh;
    mesh.SetCells(g.Cells.data(), cells);
    mesh.SetNumberOfPoints(g.Points.size() / 3);
    std::vector<double> fractions;
    mesh.SetProgress(
      [&](double f)
      {
        fractions.push_back(f);
        return true;
      });
    MERAY_CHECK(mesh.Build(false, threads));
    std::printf("topology, %d threads: %zu progress calls\n", threads, fractions.size());
    MERAY_CHECK(Increasing(fractions));
    MERAY_CHECK(fractions.size() >= 10 && fractions.size() <= 120);
    MERAY_CHECK(SameTopology(mesh, reference));

    for (double stopAt : { 0.0, 0.5, 0.9 })
    {
      mesh.SetProgress([stopAt](double f) { return f < stopAt; });
      MERAY_CHECK(!mesh.Build(false, threads));
      MERAY_CHECK(Contains(mesh.Error(), "aborted"));
      MERAY_CHECK(!mesh.HasTopology());
      mesh.SetProgress(nullptr);
      MERAY_CHECK(mesh.Build(false, threads));
      MERAY_CHECK(mesh.Error().empty());
      MERAY_CHECK(SameTopology(mesh, reference));
    }
  }
}
void test04_volume_file_progress_and_abort()
{
  const GridMesh g = MakeGrid(6, false);
  VolumeFile out;
  out.Points = g.Points;
  out.NumberOfScalars = 1;
  out.Scalars = g.Scalars;
  out.CellSizes.assign(g.Cells.size() / 4, 4);
  out.Connectivity = g.Cells;
  std::ostringstream text;
  MERAY_CHECK(out.Write(text, false));
  const std::string file = text.str();
  std::vector<double> fractions;
  VolumeFile in;
  in.Progress = [&](double f)
  {
    fractions.push_back(f);
    return true;
  };
  std::istringstream whole(file);
  MERAY_CHECK(in.Read(whole, file.size()));
  std::printf("volume file: %zu progress calls\n", fractions.size());
  MERAY_CHECK(Increasing(fractions));
  // Every floor(1 %) of the 1,639 lines (16: 102 calls), then 1.
  MERAY_CHECK(fractions.size() >= 50 && fractions.size() <= 110);
  MERAY_CHECK(in.Connectivity == g.Cells && in.Points == g.Points);
  in.Progress = [](double f) { return f < 0.5; };
  std::istringstream half(file);
  MERAY_CHECK(!in.Read(half, file.size()));
  MERAY_CHECK(Contains(in.GetErrorMessage(), "aborted"));
  MERAY_CHECK(in.Points.empty() && in.Connectivity.empty());
  in.Progress = nullptr;
  std::istringstream again(file);
  MERAY_CHECK(in.Read(again, file.size()));
  MERAY_CHECK(in.Connectivity == g.Cells && in.Points == g.Points && in.Scalars == g.Scalars);
}
} // namespace

int main()
{
  test01_render_progress();
  test02_render_abort();
  test03_topology_progress_and_abort();
  test04_volume_file_progress_and_abort();
  return Finish("TestProgress");
}
