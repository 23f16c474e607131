/**
 * @file QuadraticCells.h
 * @brief Quadratic cells as linear cells of their own nodes, for rendering them exactly as the
 * piecewise-linear cells those nodes span.
 *
 * FEA meshes are mostly quadratic (10-node tetrahedra, 20-node hexahedra, 15-node wedges).
 * Each is cut into linear tetrahedra, pyramids, wedges or hexahedra whose corners are the
 * cell's nodes, so no point is added and the point scalars stay the input's own:
 * - nodes on every face and inside (27-node hexahedron, 18-node wedge, 12-node linear-quadratic
 *   wedge): the cell's lattice of linear cells (8 hexahedra, 8 wedges, 4 wedges);
 * - corner and mid-edge nodes only (10-node tetrahedron, 20-node hexahedron, 15-node wedge,
 *   13-node pyramid): each corner is cut off by the plane of its mid-edge nodes (a tetrahedron,
 *   or a pyramid at the pyramid's apex), and the convex polytope of the mid-edge nodes left
 *   (an octahedron, a cuboctahedron, ...) is triangulated from its first vertex: one tetrahedron
 *   or pyramid per face that does not hold it. A boundary face is cut into its 4 corner
 *   triangles and its central triangle or quadrilateral, which depend on that face's nodes
 *   only, except the central quadrilaterals through that first vertex (2 of a 20-node
 *   hexahedron's faces, 1 of a 15-node wedge's, a 13-node pyramid's base): those are split
 *   through it, and a neighbour that keeps the quadrilateral whole does not share that face.
 *   The renderer then walks the interface as two boundaries that touch, exactly (the oracle
 *   tests of test_quadratic_cells), but the mesh has more boundary faces than it would have;
 *   10-node tetrahedra and the lattice cells share every face.
 * What this approximates: the cell's curved edges and faces by the straight ones through its
 * nodes, and the quadratic field inside by the linear one of each piece (docs/quadratic.md).
 */
#ifndef meray_QuadraticCells_h
#define meray_QuadraticCells_h

#include <cstdint>

namespace meray
{

/// One linear piece of a quadratic cell: its shape (CellShape) and its corners as indices into
/// the quadratic cell's node list, in VTK's order for that shape.
struct LinearPiece
{
  std::uint8_t Shape;
  std::uint8_t Nodes[8];
};

/// The pieces of a quadratic cell of VTK type `type`, or null when it is not one this knows;
/// `count` is the number of pieces and `nodes` the cell's number of nodes.
const LinearPiece* GetLinearPieces(int type, int& count, int& nodes);

} // namespace meray

#endif
