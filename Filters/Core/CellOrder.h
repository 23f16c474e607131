/**
 * @file CellOrder.h
 * @brief Whether a mesh's cells lie in memory in an order that follows space, and an order
 * along a space-filling curve for cells that do not.
 *
 * A ray steps from a cell to its face neighbour. Where neighbours are near in memory, the
 * next cell's points and neighbours are already in the cache; where the mesher left its cells
 * in the order it made them (gmsh's Delaunay insertion, say), every step is a miss. Measured
 * on an 818 k-tet gmsh mesh (docs/cell-order.md): the later frame 1.3x faster in a Morton
 * order of the centroids, the same picture.
 */
#ifndef meray_CellOrder_h
#define meray_CellOrder_h

#include <cstdint>
#include <vector>

namespace meray
{

/// The cells to order: point ids `Connectivity[Offsets[c] .. Offsets[c + 1])` of cell c, or
/// `UniformPoints` a cell when `Offsets` is null.
struct CellList
{
  const std::int64_t* Connectivity = nullptr;
  const std::int64_t* Offsets = nullptr;
  int UniformPoints = 4;
  std::int64_t Cells = 0;
};

/**
 * How far apart consecutive cells lie: the median, over up to `samples` pairs (c, c + 1)
 * spread over the mesh, of the distance between their centroids, in units of the median
 * distance between the first two points of a cell (a typical edge). Below 1 for cells in an
 * order that follows space (structured data tetrahedralised, most FEM codes); tens for a
 * mesher's insertion order. `xyz`: 3 coordinates a point, `points` of them; ids outside
 * [0, points) are left out of a centroid.
 */
template <typename T>
double ConsecutiveCellSpread(
  const CellList& cells, const T* xyz, std::int64_t points, std::int64_t samples = 4096);

/// The spread above which the walk is faster in a space-filling order (CellOrder.h's
/// measurements: 0.5 for the rt meshes, 28 for gmsh's).
constexpr double ScatteredCellSpread = 4.0;

/**
 * The cells along a Morton (Z-order) curve of their centroids, 21 bits an axis over the
 * points' bounding cube: `order[r]` is the cell that goes r-th. Ties keep the input's order,
 * so that the result does not depend on `threads`.
 */
template <typename T>
std::vector<std::int64_t> MortonCellOrder(
  const CellList& cells, const T* xyz, std::int64_t points, int threads);

} // namespace meray

#endif
