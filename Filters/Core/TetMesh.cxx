#include "TetMesh.h"

#include "Parallel.h"

#include <algorithm>
#include <limits>
#include <sstream>

namespace meray
{

void TetMesh::SetCells(const std::int64_t* connectivity, std::int64_t numberOfCells)
{
  this->Connectivity = connectivity;
  this->NumberOfCells = numberOfCells;
}

namespace
{
inline bool CellHasPoint(const std::int64_t* cell, std::int64_t point)
{
  return cell[0] == point || cell[1] == point || cell[2] == point || cell[3] == point;
}
} // namespace

bool TetMesh::Build(bool keepUseSets, int numberOfThreads)
{
  this->ErrorMessage.clear();
  this->Neighbors.clear();
  this->BoundaryFaces.clear();
  this->UseSetOffsets.clear();
  this->UseSetCells.clear();
  const std::int64_t nCells = this->NumberOfCells;
  const std::int64_t nPoints = this->NumberOfPoints;
  if (nCells <= 0 || this->Connectivity == nullptr)
  {
    this->ErrorMessage = "the grid has no tetrahedra";
    return false;
  }
  // Neighbour ids are 32-bit (half the memory of VTK ids); cells * 4 must fit as well.
  if (nCells > std::numeric_limits<std::int32_t>::max() / 4)
  {
    this->ErrorMessage = "too many cells for 32-bit cell ids";
    return false;
  }
  // Validate ids first, so nothing below can index out of range.
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    const std::int64_t* p = this->GetCellPoints(c);
    for (int i = 0; i < 4; ++i)
    {
      if (p[i] < 0 || p[i] >= nPoints)
      {
        std::ostringstream msg;
        msg << "cell " << c << " refers to point " << p[i] << ", outside [0, " << nPoints << ")";
        this->ErrorMessage = msg.str();
        return false;
      }
      for (int j = 0; j < i; ++j)
      {
        if (p[i] == p[j])
        {
          std::ostringstream msg;
          msg << "cell " << c << " repeats point " << p[i] << " (a degenerate tetrahedron)";
          this->ErrorMessage = msg.str();
          return false;
        }
      }
    }
  }

  // Use-sets in CSR form: count, prefix-sum, fill. Linear in the number of cells.
  this->UseSetOffsets.assign(nPoints + 1, 0);
  for (std::int64_t k = 0; k < 4 * nCells; ++k)
  {
    ++this->UseSetOffsets[this->Connectivity[k] + 1];
  }
  for (std::int64_t p = 0; p < nPoints; ++p)
  {
    this->UseSetOffsets[p + 1] += this->UseSetOffsets[p];
  }
  this->UseSetCells.resize(4 * nCells);
  {
    std::vector<std::int64_t> fill(this->UseSetOffsets.begin(), this->UseSetOffsets.end() - 1);
    for (std::int64_t c = 0; c < nCells; ++c)
    {
      const std::int64_t* p = this->GetCellPoints(c);
      for (int i = 0; i < 4; ++i)
      {
        this->UseSetCells[fill[p[i]]++] = static_cast<std::int32_t>(c);
      }
    }
    this->PeakBuildBytes = this->GetUseSetBytes() + fill.capacity() * sizeof(std::int64_t);
  }

  // Neighbours: a face's other cell is in the use-set of each of its vertices; scan the
  // smallest of the three. More than one other cell means a non-manifold face.
  this->Neighbors.assign(4 * nCells, -1);
  const int threads = ResolveThreadCount(numberOfThreads);
  std::vector<std::int64_t> nonManifold(threads, -1);
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      for (std::int64_t c = begin; c < end; ++c)
      {
        const std::int64_t* p = this->GetCellPoints(c);
        for (int f = 0; f < 4; ++f)
        {
          const std::int64_t a = p[TetFaceVertices[f][0]];
          const std::int64_t b = p[TetFaceVertices[f][1]];
          const std::int64_t d = p[TetFaceVertices[f][2]];
          std::int64_t scan = a;
          auto size = [&](std::int64_t v)
          { return this->UseSetOffsets[v + 1] - this->UseSetOffsets[v]; };
          if (size(b) < size(scan))
          {
            scan = b;
          }
          if (size(d) < size(scan))
          {
            scan = d;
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
            if (CellHasPoint(q, a) && CellHasPoint(q, b) && CellHasPoint(q, d))
            {
              this->Neighbors[4 * c + f] = other;
              ++found;
            }
          }
          if (found > 1 && nonManifold[thread] < 0)
          {
            nonManifold[thread] = 4 * c + f;
          }
        }
      }
    });
  this->PeakBuildBytes += this->GetNeighborBytes();
  // Two cells sharing two faces have the same four vertices: a duplicated cell, which would
  // make a ray bounce between the copies.
  for (std::int64_t c = 0; c < nCells; ++c)
  {
    const std::int32_t* n = this->Neighbors.data() + 4 * c;
    for (int f = 0; f < 4; ++f)
    {
      for (int g = 0; g < f; ++g)
      {
        if (n[f] >= 0 && n[f] == n[g])
        {
          std::ostringstream msg;
          msg << "cells " << c << " and " << n[f] << " have the same vertices (a duplicated cell)";
          this->ErrorMessage = msg.str();
          this->Neighbors.clear();
          return false;
        }
      }
    }
  }
  for (std::int64_t bad : nonManifold)
  {
    if (bad >= 0)
    {
      const std::int64_t* p = this->GetCellPoints(bad / 4);
      const int f = static_cast<int>(bad % 4);
      std::ostringstream msg;
      msg << "non-manifold face (" << p[TetFaceVertices[f][0]] << ", " << p[TetFaceVertices[f][1]]
          << ", " << p[TetFaceVertices[f][2]] << ") is shared by more than two cells (cell "
          << bad / 4 << ")";
      this->ErrorMessage = msg.str();
      this->Neighbors.clear();
      return false;
    }
  }

  for (std::int64_t k = 0; k < 4 * nCells; ++k)
  {
    if (this->Neighbors[k] < 0)
    {
      this->BoundaryFaces.push_back(static_cast<std::int32_t>(k));
    }
  }
  this->BoundaryFaces.shrink_to_fit();
  if (!keepUseSets)
  {
    std::vector<std::int64_t>().swap(this->UseSetOffsets);
    std::vector<std::int32_t>().swap(this->UseSetCells);
  }
  return true;
}

MeshStatistics TetMesh::ComputeStatistics() const
{
  MeshStatistics stats;
  stats.Points = this->NumberOfPoints;
  stats.Cells = this->NumberOfCells;
  stats.BoundaryFaces = static_cast<std::int64_t>(this->BoundaryFaces.size());
  stats.Faces = (4 * this->NumberOfCells + stats.BoundaryFaces) / 2;
  std::vector<char> onBoundary(this->NumberOfPoints, 0);
  std::vector<char> used(this->NumberOfPoints, 0);
  for (std::int64_t k = 0; k < 4 * this->NumberOfCells; ++k)
  {
    used[this->Connectivity[k]] = 1;
  }
  for (std::int64_t face : this->BoundaryFaces)
  {
    const std::int64_t* p = this->GetCellPoints(face / 4);
    for (int i = 0; i < 3; ++i)
    {
      onBoundary[p[TetFaceVertices[face % 4][i]]] = 1;
    }
  }
  for (std::int64_t p = 0; p < this->NumberOfPoints; ++p)
  {
    stats.BoundaryPoints += onBoundary[p];
    stats.UnusedPoints += used[p] ? 0 : 1;
  }
  return stats;
}

} // namespace meray
