/**
 * @class   vtkMERayLagrangeCells
 * @brief   Lagrange cells of any order as the linear cells of their nodes' lattice.
 *
 * A Lagrange hexahedron of orders (p, q, r) is p q r hexahedra between neighbouring lattice
 * nodes, a wedge of orders (p, p, r) p^2 r wedges (the triangle lattice's p^2 triangles, up and
 * down, over r layers), a tetrahedron of order p p^3 tetrahedra (per lattice point an upward
 * tetrahedron, an octahedron of 4 and a downward one). The nodes come from VTK's own lattice
 * numbering (vtkHigherOrderHexahedron / Wedge ::PointIndexFromIJK, vtkHigherOrderTetra::Index),
 * so each face's lattice is its neighbour's: the mesh stays conforming. Every piece has its
 * cell's orientation in the parametric lattice. Orders come from the grid's
 * HigherOrderDegrees cell array, or from the number of nodes (isotropic).
 *
 * Bezier cells number their control points the same way and are cut alike: into the cells of
 * their control net, which is the cell where it is straight (control points on the lattice)
 * and otherwise bounds it (a curved Bezier cell lies inside its net's hull).
 *
 * A plain C++ class, not wrapped: vtkMERayGridCells' helper.
 */
#ifndef vtkMERayLagrangeCells_h
#define vtkMERayLagrangeCells_h

#include "vtkType.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

class vtkDataArray;

class vtkMERayLagrangeCells
{
public:
  /// One linear piece: its shape (a meray CellShape) and its corners as the cell's node indices.
  struct Piece
  {
    int Shape;
    std::array<int, 8> Nodes;
  };

  /// Whether `type` is a Lagrange or Bezier 3D cell rendered this way (not the pyramids:
  /// VTK 9.1 has no class for them).
  static bool IsLagrange(int type);

  /**
   * The pieces of cell `cell` of Lagrange type `type` with `nodes` points, its orders from
   * `degrees` (the HigherOrderDegrees array, may be null); null with `why` set when the node
   * count fits no order. Pieces are computed once per type and orders.
   */
  const std::vector<Piece>* GetPieces(
    int type, vtkIdType nodes, vtkDataArray* degrees, vtkIdType cell, std::string& why);

private:
  std::map<std::array<int, 4>, std::vector<Piece>> Cache;
};

#endif
