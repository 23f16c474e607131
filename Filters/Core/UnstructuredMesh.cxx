#include "UnstructuredMesh.h"

#include "Parallel.h"

#include <algorithm>
#include <limits>
#include <sstream>
#include <type_traits>

namespace meray
{

void UnstructuredMesh::SetCells(const std::int64_t* connectivity, std::int64_t numberOfCells)
{
  this->SetCells(connectivity, nullptr, nullptr, numberOfCells);
}

void UnstructuredMesh::SetCells(const std::int64_t* connectivity, const std::int64_t* offsets,
  const std::uint8_t* shapes, std::int64_t numberOfCells)
{
  this->Connectivity = connectivity;
  this->Offsets = offsets;
  this->Shapes = shapes;
  this->NumberOfCells = numberOfCells;
}

namespace
{
inline bool CellHasPoint(const std::int64_t* cell, int n, std::int64_t point)
{
  for (int k = 0; k < n; ++k)
  {
    if (cell[k] == point)
    {
      return true;
    }
  }
  return false;
}

// Whether face g of a cell (points `q`, faces `faces`) has exactly the `n` global ids `ids`.
inline bool FaceMatches(
  const ShapeFaces& faces, const std::int64_t* q, int g, const std::int64_t* ids, int n)
{
  if (faces.Size[g] != n)
  {
    return false;
  }
  for (int k = 0; k < n; ++k)
  {
    bool found = false;
    for (int i = 0; i < n && !found; ++i)
    {
      found = q[faces.Vertex[g][i]] == ids[k];
    }
    if (!found)
    {
      return false;
    }
  }
  return true;
}

// The vertices of a tetrahedron other than vertex k, in increasing order.
constexpr int OtherVertices[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };

// The smallest index in [0, n) for which `fails` holds, or -1: blocks searched in parallel,
// each up to its first failure.
template <typename Fails>
std::int64_t FirstFailing(std::int64_t n, int threads, Fails&& fails)
{
  std::vector<std::int64_t> first(static_cast<std::size_t>(std::max(threads, 1)), -1);
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      for (std::int64_t k = begin; k < end; ++k)
      {
        if (fails(k))
        {
          first[thread] = k;
          return;
        }
      }
    });
  for (std::int64_t k : first)
  {
    if (k >= 0)
    {
      return k; // blocks are in increasing order of thread
    }
  }
  return -1;
}

const char* ShapeName(int shape)
{
  switch (shape)
  {
    case ShapeTetra:
      return "tetrahedron";
    case ShapeVoxel:
      return "voxel";
    case ShapeHexahedron:
      return "hexahedron";
    case ShapeWedge:
      return "wedge";
    case ShapePyramid:
      return "pyramid";
    case ShapePentagonalPrism:
      return "pentagonal prism";
    case ShapeHexagonalPrism:
      return "hexagonal prism";
    default:
      return "cell";
  }
}
} // namespace

int UnstructuredMesh::FindSharedFace(std::int64_t cell, std::int64_t neighbor) const
{
  const ShapeFaces& faces = *GetShapeFaces(this->GetCellShape(neighbor));
  for (int g = 0; g < faces.Faces; ++g)
  {
    if (this->GetNeighbor(neighbor, g) == cell)
    {
      return g;
    }
  }
  return -1;
}

bool UnstructuredMesh::Abort()
{
  decltype(this->Neighbors)().swap(this->Neighbors);
  this->BoundaryFaces.Clear();
  decltype(this->UseSetOffsets)().swap(this->UseSetOffsets);
  decltype(this->UseSetCells)().swap(this->UseSetCells);
  this->ErrorMessage = "the topology build was aborted by its progress callback";
  return false;
}

bool UnstructuredMesh::Build(bool keepUseSets, int numberOfThreads)
{
  auto report = [this](double fraction) { return !this->Progress || this->Progress(fraction); };
  this->ErrorMessage.clear();
  this->Neighbors.clear();
  HugePageVector<std::uint8_t>().swap(this->Packed);
  std::vector<std::int64_t>().swap(this->EscapeSlots);
  std::vector<std::int32_t>().swap(this->EscapeValues);
  this->BoundaryFaces.Clear();
  this->UseSetOffsets.clear();
  this->UseSetCells.clear();
  this->PeakBuildBytes = 0;
  std::fill(this->ShapeCounts, this->ShapeCounts + NumberOfShapes, 0);
  this->KeyStride = NarrowKeyStride;
  const std::int64_t nCells = this->NumberOfCells;
  if (nCells <= 0 || this->Connectivity == nullptr)
  {
    this->ErrorMessage = "the grid has no 3D cells";
    return false;
  }
  // Neighbour ids are 32-bit (half the memory of VTK ids).
  if (nCells > std::numeric_limits<std::int32_t>::max())
  {
    this->ErrorMessage = "too many cells for 32-bit neighbour ids (2,147,483,647 at most)";
    return false;
  }

  // The point-id check compares ids with the count unsigned.
  if (this->NumberOfPoints < 0)
  {
    this->ErrorMessage = "the grid has a negative number of points";
    return false;
  }
  if (this->Offsets && this->Offsets[0] != 0)
  {
    this->ErrorMessage = "cell offsets must start at 0";
    return false;
  }
  const int threads = ResolveThreadCount(numberOfThreads);
  if (!this->ClassifyCells(threads))
  {
    return false;
  }
  if (!report(0.05))
  {
    return this->Abort();
  }
  if (!this->CheckPointIds(threads))
  {
    return false;
  }
  if (!report(0.1))
  {
    return this->Abort();
  }
  // Unless they are kept: the key pairing gathers every face of a tetrahedron at its lowest
  // vertex, which is the cell's lowest or second lowest, and the search an irregular pairing
  // falls back to scans that vertex's use-set.
  this->BuildUseSets(threads, this->PairsByKeys() && !keepUseSets);
  if (!report(0.25))
  {
    return this->Abort();
  }
  std::vector<std::int64_t> nonManifold;
  bool paired = false;
  if (!this->FindNeighbors(threads, nonManifold, paired) || !report(0.9))
  {
    return this->Abort();
  }
  // The fill's cursors are gone by now: the use-sets and the neighbours are held.
  this->PeakBuildBytes =
    std::max(this->PeakBuildBytes, this->GetUseSetBytes() + this->GetNeighborBytes());
  if (!paired && !this->CheckNeighbors(nonManifold, threads))
  {
    return false;
  }
  if (!keepUseSets)
  {
    decltype(this->UseSetOffsets)().swap(this->UseSetOffsets);
    decltype(this->UseSetCells)().swap(this->UseSetCells);
  }
  // While packing, both tables are held.
  const std::size_t unpacked = this->Neighbors.capacity() * sizeof(std::int32_t);
  this->PackNeighbors(threads);
  this->PeakBuildBytes = std::max(this->PeakBuildBytes,
    unpacked + this->GetNeighborBytes() + this->GetBoundaryFaceBytes() + this->GetUseSetBytes());
  report(1.0);
  return true;
}

bool UnstructuredMesh::ClassifyCells(int threads)
{
  const std::int64_t nCells = this->NumberOfCells;
  // Shapes: one for all cells (no offsets needed) or mixed (offsets required). Counted per
  // block of cells; a bad cell is then looked for in order, so that the first one is reported.
  this->UniformShape =
    this->Shapes ? static_cast<int>(this->Shapes[0]) : static_cast<int>(ShapeTetra);
  auto shapeOf = [this](std::int64_t c)
  { return this->Shapes ? static_cast<int>(this->Shapes[c]) : static_cast<int>(ShapeTetra); };
  auto badShape = [&](std::int64_t c, const ShapeFaces* faces)
  { return !faces || (this->Offsets && this->Offsets[c + 1] - this->Offsets[c] != faces->Points); };
  std::vector<std::int64_t> blockCounts(NumberOfShapes * static_cast<std::size_t>(threads), 0);
  std::vector<char> blockBad(threads, 0);
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      std::int64_t* counts = blockCounts.data() + NumberOfShapes * thread;
      for (std::int64_t c = begin; c < end; ++c)
      {
        const int shape = shapeOf(c);
        const ShapeFaces* faces = GetShapeFaces(shape);
        if (badShape(c, faces))
        {
          blockBad[thread] = 1;
          return;
        }
        ++counts[shape - ShapeTetra];
      }
    });
  if (std::find(blockBad.begin(), blockBad.end(), 1) != blockBad.end())
  {
    this->Uniform = true;
    for (std::int64_t c = 0; c < nCells; ++c)
    {
      const int shape = shapeOf(c);
      const ShapeFaces* faces = GetShapeFaces(shape);
      if (!faces)
      {
        std::ostringstream msg;
        msg << "cell " << c << " has unsupported type " << shape;
        this->ErrorMessage = msg.str();
        return false;
      }
      ++this->ShapeCounts[shape - ShapeTetra];
      this->Uniform = this->Uniform && shape == this->UniformShape;
      if (badShape(c, faces))
      {
        std::ostringstream msg;
        msg << "cell " << c << " (a " << ShapeName(shape) << ") has "
            << this->Offsets[c + 1] - this->Offsets[c] << " points instead of " << faces->Points;
        this->ErrorMessage = msg.str();
        return false;
      }
    }
  }
  for (int t = 0; t < threads; ++t)
  {
    for (int k = 0; k < NumberOfShapes; ++k)
    {
      this->ShapeCounts[k] += blockCounts[NumberOfShapes * t + k];
    }
  }
  this->KeyStride =
    this->ShapeCounts[ShapeHexagonalPrism - ShapeTetra] > 0 ? WideKeyStride : NarrowKeyStride;

  this->Uniform = this->ShapeCounts[this->UniformShape - ShapeTetra] == nCells;
  if (!this->Uniform && !this->Offsets)
  {
    this->ErrorMessage = "a mesh of mixed cell types needs cell offsets";
    return false;
  }
  if (this->Uniform)
  {
    const ShapeFaces* faces = GetShapeFaces(this->UniformShape);
    this->UniformPoints = faces->Points;
    this->UniformFaces = faces->Faces;
  }
  return true;
}

bool UnstructuredMesh::CheckPointIds(int threads)
{
  const std::int64_t nCells = this->NumberOfCells;
  const std::int64_t nPoints = this->NumberOfPoints;
  // Validate ids first, so nothing below can index out of range. The cells are checked in
  // parallel; the first bad one is described.
  auto badIds = [&](std::int64_t c, std::string* message)
  {
    const std::int64_t* p = this->GetCellPoints(c);
    const int n = GetShapeFaces(this->GetCellShape(c))->Points;
    for (int i = 0; i < n; ++i)
    {
      if (p[i] < 0 || p[i] >= nPoints)
      {
        if (message)
        {
          std::ostringstream msg;
          msg << "cell " << c << " refers to point " << p[i] << ", outside [0, " << nPoints << ")";
          *message = msg.str();
        }
        return true;
      }
      for (int j = 0; j < i; ++j)
      {
        if (p[i] == p[j])
        {
          if (message)
          {
            std::ostringstream msg;
            msg << "cell " << c << " repeats point " << p[i] << " (a degenerate "
                << ShapeName(this->GetCellShape(c)) << ")";
            *message = msg.str();
          }
          return true;
        }
      }
    }
    return false;
  };
  // Tetrahedra (the largest meshes): the same test without the shape's table, branch-free.
  auto badTetra = [&](std::int64_t c)
  {
    const std::int64_t* p = this->Connectivity + 4 * c;
    const std::uint64_t n = static_cast<std::uint64_t>(nPoints);
    const bool outside = (static_cast<std::uint64_t>(p[0]) >= n) |
      (static_cast<std::uint64_t>(p[1]) >= n) | (static_cast<std::uint64_t>(p[2]) >= n) |
      (static_cast<std::uint64_t>(p[3]) >= n);
    const bool repeated = (p[0] == p[1]) | (p[0] == p[2]) | (p[0] == p[3]) | (p[1] == p[2]) |
      (p[1] == p[3]) | (p[2] == p[3]);
    return outside | repeated;
  };
  const std::int64_t badCell = this->IsTetrahedral()
    ? FirstFailing(nCells, threads, badTetra)
    : FirstFailing(nCells, threads, [&](std::int64_t c) { return badIds(c, nullptr); });
  if (badCell >= 0)
  {
    badIds(badCell, &this->ErrorMessage);
    return false;
  }
  return true;
}

void UnstructuredMesh::BuildUseSets(int threads, bool lowestTwo)
{
  const std::int64_t nCells = this->NumberOfCells;
  const std::int64_t nPoints = this->NumberOfPoints;
  this->LowestTwoUseSets = lowestTwo;
  // Use-sets in CSR form: count, prefix-sum, fill, each thread on its own block of cells, which
  // it reads once a pass. Each thread counts into its own array; a point's cells from thread t
  // go after those of the threads before it, whose blocks come before, so that every use-set
  // lists its cells in increasing order whatever the threads. `lowestTwo` (tetrahedra): each
  // cell at its two lowest vertices only, half the entries and half the cells the pairing reads.
  auto forUses = [&](std::int64_t c, auto&& body)
  {
    if (this->IsTetrahedral())
    {
      // The common case without the per-cell shape and offset lookups.
      const std::int64_t* p = this->Connectivity + 4 * c;
      // How many of the cell's other (distinct) ids are below each: 0 and 1 are its lowest two.
      const int below[4] = { (p[1] < p[0]) + (p[2] < p[0]) + (p[3] < p[0]),
        (p[0] < p[1]) + (p[2] < p[1]) + (p[3] < p[1]),
        (p[0] < p[2]) + (p[1] < p[2]) + (p[3] < p[2]),
        (p[0] < p[3]) + (p[1] < p[3]) + (p[2] < p[3]) };
      const int most = lowestTwo ? 1 : 3;
      for (int i = 0; i < 4; ++i)
      {
        if (below[i] <= most)
        {
          body(p[i]);
        }
      }
      return;
    }
    const std::int64_t* p = this->GetCellPoints(c);
    const int n = this->Uniform ? this->UniformPoints : GetShapeFaces(this->Shapes[c])->Points;
    for (int i = 0; i < n; ++i)
    {
      body(p[i]);
    }
  };
  // Blocks of cells, each with a cursor a point: no more of them than lets the cursors take
  // as many bytes as the entries they place (2 threads on most meshes, more as points get fewer
  // a cell), so that many threads do not raise the build's peak.
  const std::int64_t entries = lowestTwo ? 2 * nCells
    : this->Uniform                      ? this->UniformPoints * nCells
                                         : this->Offsets[nCells];
  const int used = static_cast<int>(std::max<std::int64_t>(1,
    std::min<std::int64_t>(
      { threads, nCells, entries / (2 * std::max<std::int64_t>(nPoints, 1)) })));
  // Per thread and point: its count, then where its next cell goes.
  std::vector<HugePageVector<std::int64_t>> cursor(used);
  ParallelForBlocks(nCells, used,
    [&](std::int64_t begin, std::int64_t end, int t)
    {
      HugePageVector<std::int64_t>& n = cursor[t];
      n.resize(nPoints);
      std::fill(n.begin(), n.end(), 0);
      for (std::int64_t c = begin; c < end; ++c)
      {
        forUses(c, [&](std::int64_t point) { ++n[point]; });
      }
    });
  this->UseSetOffsets.resize(nPoints + 1);
  // The prefix sum in two passes over blocks of points: each block's total, then its offsets.
  std::vector<std::int64_t> blockTotal(used + 1, 0);
  auto runOver = [&](std::int64_t p0, std::int64_t p1, std::int64_t total, bool write)
  {
    for (std::int64_t p = p0; p < p1; ++p)
    {
      if (write)
      {
        this->UseSetOffsets[p] = total;
      }
      for (int t = 0; t < used; ++t)
      {
        const std::int64_t count = cursor[t][p];
        if (write)
        {
          cursor[t][p] = total;
        }
        total += count;
      }
    }
    return total;
  };
  ParallelForBlocks(nPoints, used,
    [&](std::int64_t p0, std::int64_t p1, int t)
    { blockTotal[t + 1] = runOver(p0, p1, 0, false); });
  for (int t = 0; t < used; ++t)
  {
    blockTotal[t + 1] += blockTotal[t];
  }
  ParallelForBlocks(nPoints, used,
    [&](std::int64_t p0, std::int64_t p1, int t) { runOver(p0, p1, blockTotal[t], true); });
  this->UseSetOffsets[nPoints] = blockTotal[used];
  this->UseSetCells.resize(blockTotal[used]);
  ParallelForBlocks(nCells, used,
    [&](std::int64_t begin, std::int64_t end, int t)
    {
      HugePageVector<std::int64_t>& next = cursor[t];
      for (std::int64_t c = begin; c < end; ++c)
      {
        forUses(c,
          [&](std::int64_t point)
          { this->UseSetCells[next[point]++] = static_cast<std::int32_t>(c); });
      }
    });
  this->PeakBuildBytes = this->GetUseSetBytes() + used * nPoints * sizeof(std::int64_t);
}

bool UnstructuredMesh::FindNeighbors(
  int threads, std::vector<std::int64_t>& nonManifold, bool& paired)
{
  // Neighbours: a face's other cell is in the use-set of each of its vertices; scan the
  // smallest. The other cell must have the same face (same vertex set and size): a quad never
  // matches a triangle, so a non-conforming interface is a boundary on both sides, where rays
  // leave one part and re-enter the other through its entry list. More than one other cell
  // means a non-manifold face.
  const std::int64_t nCells = this->NumberOfCells;
  const std::int64_t nPoints = this->NumberOfPoints;
  const std::int64_t slots = this->Uniform ? this->UniformFaces * nCells : this->Offsets[nCells];
  this->Neighbors.resize(slots);
  ParallelForBlocks(slots, threads,
    [&](std::int64_t begin, std::int64_t end, int)
    { std::fill(this->Neighbors.begin() + begin, this->Neighbors.begin() + end, -1); });
  // The search is most of the build (0.25 to 0.9): thread 0, on the caller's thread, reports
  // its share of its block (blocks are equal); every thread polls `stop` as often.
  std::atomic<bool> stop(false);
  // `least`: the fewest items between reports (1024 cells, or 256 points of ~20 cells each).
  auto keepGoing =
    [&](std::int64_t c, std::int64_t begin, std::int64_t end, int thread, std::int64_t least)
  {
    const std::int64_t every = std::max<std::int64_t>(least, (end - begin) / 100);
    if (!this->Progress || c == begin || (c - begin) % every != 0)
    {
      return true;
    }
    if (thread == 0 &&
      !this->Progress(0.25 + 0.65 * (c - begin) / static_cast<double>(end - begin)))
    {
      stop = true;
    }
    return !stop.load(std::memory_order_relaxed);
  };
  nonManifold.assign(threads, -1);
  auto size = [&](std::int64_t v) { return this->UseSetOffsets[v + 1] - this->UseSetOffsets[v]; };
  // Any linear cells: each face scans the use-set of its vertex with the fewest cells for the
  // cells holding all its vertices, and among their faces for the same one.
  auto searchFaces = [&](std::int64_t begin, std::int64_t end, int thread, bool reporting)
  {
    for (std::int64_t c = begin; c < end && keepGoing(c, begin, end, reporting ? thread : -1, 1024);
         ++c)
    {
      const std::int64_t* p = this->GetCellPoints(c);
      const ShapeFaces& faces = *GetShapeFaces(this->GetCellShape(c));
      const std::int64_t base = this->GetNeighborBase(c);
      for (int f = 0; f < faces.Faces; ++f)
      {
        const int n = faces.Size[f];
        std::int64_t ids[MaxFaceSize];
        std::int64_t scan = -1;
        for (int k = 0; k < n; ++k)
        {
          ids[k] = p[faces.Vertex[f][k]];
          // Use-sets of two lowest vertices: only the face's lowest vertex lists all its cells.
          if (scan < 0 || (this->LowestTwoUseSets ? ids[k] < scan : size(ids[k]) < size(scan)))
          {
            scan = ids[k];
          }
        }
        int found = 0;
        for (std::int64_t k = this->UseSetOffsets[scan]; k < this->UseSetOffsets[scan + 1]; ++k)
        {
          const std::int32_t other = this->UseSetCells[k];
          if (other == c)
          {
            continue;
          }
          const std::int64_t* q = this->GetCellPoints(other);
          const ShapeFaces& otherFaces = *GetShapeFaces(this->GetCellShape(other));
          bool candidate = true;
          for (int i = 0; i < n && candidate; ++i)
          {
            candidate = CellHasPoint(q, otherFaces.Points, ids[i]);
          }
          if (!candidate)
          {
            continue;
          }
          for (int g = 0; g < otherFaces.Faces; ++g)
          {
            if (FaceMatches(otherFaces, q, g, ids, n))
            {
              this->Neighbors[base + f] = other;
              ++found;
              break;
            }
          }
        }
        if (found > 1 && nonManifold[thread] < 0)
        {
          nonManifold[thread] = c * MaxCellFaces + f;
        }
      }
    }
  };
  // All tetrahedra (the common case, and the largest meshes): no search. Every face is
  // gathered at its smallest vertex, from the cells around it, keyed by its two other
  // vertices; the two cells of a key (paired through a small hash table a vertex) are
  // neighbours and a key of one cell is on the boundary. Each face slot is written once, by the
  // thread owning its smallest vertex, so the result does not depend on the threads. A key of three
  // or more cells (a non-manifold face), or two cells sharing the fourth vertex too (a duplicated
  // cell), makes the mesh irregular: `searchFaces` then searches every face again, so that
  // the error is the one it reports.
  std::vector<char> irregular(threads, 0);
  auto pairTetrahedra = [&](std::int64_t begin, std::int64_t end, int thread)
  {
    bool bad = false;
    std::vector<std::pair<std::uint64_t, std::int64_t>> faces; // (key, cell * 4 + face)
    struct Entry
    {
      std::uint64_t Key;
      std::int64_t Slot; // -1 once paired
    };
    // No key is all ones: its two ids differ.
    constexpr std::uint64_t EmptyKey = ~std::uint64_t(0);
    std::vector<Entry> table;
    for (std::int64_t v = begin; v < end && keepGoing(v, begin, end, thread, 256); ++v)
    {
      faces.clear();
      for (std::int64_t k = this->UseSetOffsets[v]; k < this->UseSetOffsets[v + 1]; ++k)
      {
        const std::int64_t c = this->UseSetCells[k];
        const std::int64_t* p = this->Connectivity + 4 * c;
        // The cell's other three vertices; the face opposite one of them holds v and the
        // other two, and is gathered here when both are above v.
        const int* o = OtherVertices[(p[1] == v) + 2 * (p[2] == v) + 3 * (p[3] == v)];
        const std::int64_t w[3] = { p[o[0]], p[o[1]], p[o[2]] };
        const bool above[3] = { w[0] > v, w[1] > v, w[2] > v };
        for (int i = 0; i < 3; ++i)
        {
          const int j = i == 0 ? 1 : 0, l = i == 2 ? 1 : 2;
          if (above[j] && above[l])
          {
            const std::uint64_t key = (static_cast<std::uint64_t>(std::min(w[j], w[l])) << 32) |
              static_cast<std::uint64_t>(std::max(w[j], w[l]));
            faces.emplace_back(key, 4 * c + o[i]);
          }
        }
      }
      // Each key into a table twice the faces' number at least: the second cell of a key pairs
      // with the first, a third makes the mesh irregular.
      std::size_t bits = 4;
      while ((std::size_t(1) << bits) < 2 * faces.size())
      {
        ++bits;
      }
      const std::size_t mask = (std::size_t(1) << bits) - 1;
      if (table.size() <= mask)
      {
        table.resize(mask + 1);
      }
      std::fill(table.begin(), table.begin() + mask + 1, Entry{ EmptyKey, 0 });
      for (const auto& face : faces)
      {
        std::size_t h =
          static_cast<std::size_t>((face.first * 0x9E3779B97F4A7C15ull) >> (64 - bits));
        while (table[h].Key != EmptyKey && table[h].Key != face.first)
        {
          h = (h + 1) & mask;
        }
        Entry& e = table[h];
        if (e.Key == EmptyKey)
        {
          e = Entry{ face.first, face.second };
        }
        else if (e.Slot >= 0)
        {
          const std::int64_t s = e.Slot, t = face.second;
          this->Neighbors[s] = static_cast<std::int32_t>(t / 4);
          this->Neighbors[t] = static_cast<std::int32_t>(s / 4);
          bad = bad || this->Connectivity[s] == this->Connectivity[t];
          e.Slot = -1;
        }
        else
        {
          bad = true;
        }
      }
    }
    irregular[thread] = bad ? 1 : 0;
  };
  if (this->PairsByKeys())
  {
    ParallelForBlocks(nPoints, threads, pairTetrahedra);
    paired = std::find(irregular.begin(), irregular.end(), 1) == irregular.end();
    if (!stop && !paired)
    {
      std::fill(this->Neighbors.begin(), this->Neighbors.end(), -1);
      ParallelForBlocks(nCells, threads,
        [&](std::int64_t begin, std::int64_t end, int thread)
        { searchFaces(begin, end, thread, false); });
    }
  }
  else
  {
    ParallelForBlocks(nCells, threads,
      [&](std::int64_t begin, std::int64_t end, int thread)
      { searchFaces(begin, end, thread, true); });
  }
  return !stop;
}

bool UnstructuredMesh::CheckNeighbors(const std::vector<std::int64_t>& nonManifold, int threads)
{
  const std::int64_t nCells = this->NumberOfCells;
  // Two cells sharing two faces (for tetrahedra: the same four vertices, a duplicated cell)
  // would make a ray bounce between them.
  auto sharesTwoFaces = [&](std::int64_t c, std::string* message)
  {
    const std::int32_t* n = this->Neighbors.data() + this->GetNeighborBase(c);
    const int nFaces = GetShapeFaces(this->GetCellShape(c))->Faces;
    for (int f = 0; f < nFaces; ++f)
    {
      for (int g = 0; g < f; ++g)
      {
        if (n[f] >= 0 && n[f] == n[g])
        {
          if (message)
          {
            std::ostringstream msg;
            msg << "cells " << c << " and " << n[f]
                << (this->IsTetrahedral() ? " have the same vertices (a duplicated cell)"
                                          : " share more than one face");
            *message = msg.str();
          }
          return true;
        }
      }
    }
    return false;
  };
  const std::int64_t twice =
    FirstFailing(nCells, threads, [&](std::int64_t c) { return sharesTwoFaces(c, nullptr); });
  if (twice >= 0)
  {
    sharesTwoFaces(twice, &this->ErrorMessage);
    this->Neighbors.clear();
    return false;
  }
  for (std::int64_t bad : nonManifold)
  {
    if (bad >= 0)
    {
      const std::int64_t cell = bad / MaxCellFaces;
      const int f = static_cast<int>(bad % MaxCellFaces);
      const std::int64_t* p = this->GetCellPoints(cell);
      const ShapeFaces& faces = *GetShapeFaces(this->GetCellShape(cell));
      std::ostringstream msg;
      msg << "non-manifold face (";
      for (int k = 0; k < faces.Size[f]; ++k)
      {
        msg << (k ? ", " : "") << p[faces.Vertex[f][k]];
      }
      msg << ") is shared by more than two cells (cell " << cell << ")";
      this->ErrorMessage = msg.str();
      this->Neighbors.clear();
      return false;
    }
  }
  return true;
}

void UnstructuredMesh::PackNeighbors(int threads)
{
  // Little-endian hosts read a width-w value as the low w bytes of a 4-byte load; elsewhere
  // every value keeps 4 bytes.
  const std::uint32_t probe = 1;
  std::uint8_t first;
  std::memcpy(&first, &probe, 1);
  const bool littleEndian = first == 1;
  const std::int64_t slots = static_cast<std::int64_t>(this->Neighbors.size());
  const std::int64_t nCells = this->NumberOfCells;
  // Differences to the cell itself: how many need more than 2 or 3 bytes (the most negative
  // value of a width is its escape code, 0 the boundary), counted per block of cells in the
  // pass that lists the boundary's triangles (joined in order).
  std::vector<std::int64_t> over(2 * static_cast<std::size_t>(threads), 0);
  std::vector<std::vector<FaceKey>> boundary(threads);
  const FaceKey stride = this->KeyStride;
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      std::int64_t over2 = 0, over3 = 0;
      std::vector<FaceKey>& keys = boundary[thread];
      for (std::int64_t c = begin; c < end; ++c)
      {
        const ShapeFaces& faces = *GetShapeFaces(this->GetCellShape(c));
        const std::int32_t* n = this->Neighbors.data() + this->GetNeighborBase(c);
        // Slot order: the first two parts of every face, then the further ones (TriangleSlot).
        for (int f = 0; f < faces.Faces; ++f)
        {
          if (n[f] >= 0)
          {
            const std::int64_t d = n[f] - c;
            over2 += (d <= -32768 || d > 32767) ? 1 : 0;
            over3 += (d <= -8388608 || d > 8388607) ? 1 : 0;
            continue;
          }
          keys.push_back(c * stride + 2 * f);
          if (faces.Size[f] > 3)
          {
            keys.push_back(c * stride + 2 * f + 1);
          }
        }
        for (int f = 0; f < faces.Faces; ++f)
        {
          for (int part = 2; part < faces.Size[f] - 2 && n[f] < 0; ++part)
          {
            keys.push_back(c * stride + TriangleSlot(faces, f, part));
          }
        }
      }
      over[2 * thread] = over2;
      over[2 * thread + 1] = over3;
    });
  this->BoundaryFaces.Join(boundary);
  std::vector<std::vector<FaceKey>>().swap(boundary);
  std::int64_t over2 = 0, over3 = 0;
  for (int t = 0; t < threads; ++t)
  {
    over2 += over[2 * t];
    over3 += over[2 * t + 1];
  }
  int width = 4;
  if (this->PackNeighborsEnabled && littleEndian)
  {
    width = over2 * 1000 <= slots ? 2 : (over3 * 1000 <= slots ? 3 : 4);
  }
  this->PackedWidth = width;
  this->PackedShift = 32 - 8 * width;
  this->PackedEscape =
    width == 4 ? std::numeric_limits<std::int32_t>::min() : -(std::int32_t(1) << (8 * width - 1));
  const std::int64_t limit = -static_cast<std::int64_t>(this->PackedEscape);
  // 3 padding bytes: the last value is read with a 4-byte load too.
  this->Packed = decltype(this->Packed)(); // resize keeps no old values, so none are copied
  this->Packed.resize(static_cast<std::size_t>(width * slots + 3));
  std::fill(this->Packed.end() - 3, this->Packed.end(), std::uint8_t(0));
  // Each block writes its own slots; its escapes are joined in order (slots stay sorted).
  std::vector<std::vector<std::int64_t>> escapeSlots(threads);
  std::vector<std::vector<std::int32_t>> escapeValues(threads);
  // The width is a constant in each loop: a memcpy of a variable size is a call per slot.
  auto write = [&](auto bytes, std::int64_t begin, std::int64_t end, int thread)
  {
    constexpr int w = decltype(bytes)::value;
    for (std::int64_t c = begin; c < end; ++c)
    {
      const int faces = GetShapeFaces(this->GetCellShape(c))->Faces;
      const std::int64_t base = this->GetNeighborBase(c);
      for (int f = 0; f < faces; ++f)
      {
        const std::int32_t n = this->Neighbors[base + f];
        std::int32_t code = 0;
        if (n >= 0)
        {
          const std::int64_t d = n - c;
          if (d <= -limit || d >= limit)
          {
            code = this->PackedEscape;
            escapeSlots[thread].push_back(base + f);
            escapeValues[thread].push_back(n);
          }
          else
          {
            code = static_cast<std::int32_t>(d);
          }
        }
        std::memcpy(this->Packed.data() + w * (base + f), &code, w);
      }
    }
  };
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      if (width == 2)
      {
        write(std::integral_constant<int, 2>(), begin, end, thread);
      }
      else if (width == 3)
      {
        write(std::integral_constant<int, 3>(), begin, end, thread);
      }
      else
      {
        write(std::integral_constant<int, 4>(), begin, end, thread);
      }
    });
  std::size_t escapes = 0;
  for (const auto& list : escapeSlots)
  {
    escapes += list.size();
  }
  this->EscapeSlots.clear();
  this->EscapeValues.clear();
  this->EscapeSlots.reserve(escapes);
  this->EscapeValues.reserve(escapes);
  for (int t = 0; t < threads; ++t)
  {
    this->EscapeSlots.insert(this->EscapeSlots.end(), escapeSlots[t].begin(), escapeSlots[t].end());
    this->EscapeValues.insert(
      this->EscapeValues.end(), escapeValues[t].begin(), escapeValues[t].end());
  }
  decltype(this->Neighbors)().swap(this->Neighbors);
}

std::int32_t UnstructuredMesh::EscapedNeighbor(std::int64_t slot) const
{
  const auto it = std::lower_bound(this->EscapeSlots.begin(), this->EscapeSlots.end(), slot);
  return it != this->EscapeSlots.end() && *it == slot
    ? this->EscapeValues[it - this->EscapeSlots.begin()]
    : -1;
}

MeshStatistics UnstructuredMesh::ComputeStatistics() const
{
  MeshStatistics stats;
  stats.Points = this->NumberOfPoints;
  stats.Cells = this->NumberOfCells;
  std::vector<char> onBoundary(this->NumberOfPoints, 0);
  std::vector<char> used(this->NumberOfPoints, 0);
  std::int64_t faceSlots = 0;
  for (std::int64_t c = 0; c < this->NumberOfCells; ++c)
  {
    const std::int64_t* p = this->GetCellPoints(c);
    const ShapeFaces& faces = *GetShapeFaces(this->GetCellShape(c));
    for (int k = 0; k < faces.Points; ++k)
    {
      used[p[k]] = 1;
    }
    faceSlots += faces.Faces;
    for (int f = 0; f < faces.Faces; ++f)
    {
      if (this->GetNeighbor(c, f) < 0)
      {
        ++stats.BoundaryFaces;
        for (int k = 0; k < faces.Size[f]; ++k)
        {
          onBoundary[p[faces.Vertex[f][k]]] = 1;
        }
      }
    }
  }
  // Interior faces are seen from two cells, boundary faces from one.
  stats.Faces = (faceSlots + stats.BoundaryFaces) / 2;
  for (std::int64_t p = 0; p < this->NumberOfPoints; ++p)
  {
    stats.BoundaryPoints += onBoundary[p];
    stats.UnusedPoints += used[p] ? 0 : 1;
  }
  return stats;
}

} // namespace meray
