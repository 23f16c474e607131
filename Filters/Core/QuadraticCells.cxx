#include "QuadraticCells.h"

#include "CellShapes.h"

namespace meray
{

namespace
{
constexpr std::uint8_t T = ShapeTetra, H = ShapeHexahedron, W = ShapeWedge, P = ShapePyramid;

// VTK's node orders (vtkCellType.h's classes): corners first, then the mid-edge nodes in the
// order of the linear cell's edges, then face and volume centres.

// 10-node tetrahedron: mid-edge nodes 4 (0,1), 5 (1,2), 6 (2,0), 7 (0,3), 8 (1,3), 9 (2,3).
// The 4 corners, then the octahedron around its diagonal 4-9.
constexpr LinearPiece QuadraticTetra[] = { { T, { 0, 4, 6, 7 } }, { T, { 4, 1, 5, 8 } },
  { T, { 6, 5, 2, 9 } }, { T, { 7, 8, 9, 3 } }, { T, { 4, 9, 5, 8 } }, { T, { 4, 9, 8, 7 } },
  { T, { 4, 9, 7, 6 } }, { T, { 4, 9, 6, 5 } } };

// 20-node hexahedron: mid-edge nodes 8 (0,1), 9 (1,2), 10 (2,3), 11 (3,0), 12 (4,5), 13 (5,6),
// 14 (6,7), 15 (7,4), 16 (0,4), 17 (1,5), 18 (2,6), 19 (3,7). The 8 corners, then the
// cuboctahedron from node 8: pyramids on the 4 squares without it (top, x-max, y-max, x-min
// face centres) and tetrahedra on the 6 corner triangles without it.
constexpr LinearPiece QuadraticHexahedron[] = { { T, { 0, 8, 11, 16 } }, { T, { 1, 9, 8, 17 } },
  { T, { 2, 10, 9, 18 } }, { T, { 3, 11, 10, 19 } }, { T, { 4, 12, 15, 16 } },
  { T, { 5, 13, 12, 17 } }, { T, { 6, 14, 13, 18 } }, { T, { 7, 15, 14, 19 } },
  { P, { 12, 13, 14, 15, 8 } }, { P, { 9, 18, 13, 17, 8 } }, { P, { 10, 19, 14, 18, 8 } },
  { P, { 11, 16, 15, 19, 8 } }, { T, { 9, 10, 18, 8 } }, { T, { 10, 11, 19, 8 } },
  { T, { 12, 15, 16, 8 } }, { T, { 12, 13, 17, 8 } }, { T, { 13, 14, 18, 8 } },
  { T, { 14, 15, 19, 8 } } };

// 15-node wedge: mid-edge nodes 6 (0,1), 7 (1,2), 8 (2,0), 9 (3,4), 10 (4,5), 11 (5,3),
// 12 (0,3), 13 (1,4), 14 (2,5). The 6 corners, then the polytope from node 6.
constexpr LinearPiece QuadraticWedge[] = { { T, { 0, 6, 8, 12 } }, { T, { 1, 7, 6, 13 } },
  { T, { 2, 8, 7, 14 } }, { T, { 3, 9, 11, 12 } }, { T, { 4, 10, 9, 13 } },
  { T, { 5, 11, 10, 14 } }, { T, { 9, 10, 11, 6 } }, { P, { 7, 14, 10, 13, 6 } },
  { P, { 8, 12, 11, 14, 6 } }, { T, { 8, 7, 14, 6 } }, { T, { 9, 11, 12, 6 } },
  { T, { 10, 9, 13, 6 } }, { T, { 11, 10, 14, 6 } } };

// 13-node pyramid: mid-edge nodes 5 (0,1), 6 (1,2), 7 (2,3), 8 (3,0), 9 (0,4), 10 (1,4),
// 11 (2,4), 12 (3,4). The 4 base corners, the apex's pyramid, then the polytope from node 5.
constexpr LinearPiece QuadraticPyramid[] = { { T, { 0, 5, 8, 9 } }, { T, { 1, 6, 5, 10 } },
  { T, { 2, 7, 6, 11 } }, { T, { 3, 8, 7, 12 } }, { P, { 9, 10, 11, 12, 4 } },
  { P, { 9, 10, 11, 12, 5 } }, { T, { 6, 11, 10, 5 } }, { T, { 7, 12, 11, 5 } },
  { T, { 8, 9, 12, 5 } }, { T, { 6, 7, 11, 5 } }, { T, { 7, 8, 12, 5 } } };

// 27-node hexahedron: the 3 x 3 x 3 lattice (vtkTriQuadraticHexahedron's picture: face centres
// 20 x-min, 21 x-max, 22 y-min, 23 y-max, 24 z-min, 25 z-max, 26 the centre), 8 hexahedra.
constexpr std::uint8_t Lattice[3][3][3] = { // [k][j][i]
  { { 0, 8, 1 }, { 11, 24, 9 }, { 3, 10, 2 } }, { { 16, 22, 17 }, { 20, 26, 21 }, { 19, 23, 18 } },
  { { 4, 12, 5 }, { 15, 25, 13 }, { 7, 14, 6 } } };
#define MERAY_SUBHEX(i, j, k)                                                                     \
  {                                                                                               \
    H,                                                                                            \
    {                                                                                             \
      Lattice[k][j][i], Lattice[k][j][i + 1], Lattice[k][j + 1][i + 1], Lattice[k][j + 1][i],     \
        Lattice[k + 1][j][i], Lattice[k + 1][j][i + 1], Lattice[k + 1][j + 1][i + 1],             \
        Lattice[k + 1][j + 1][i]                                                                  \
    }                                                                                             \
  }
constexpr LinearPiece TriQuadraticHexahedron[] = { MERAY_SUBHEX(0, 0, 0), MERAY_SUBHEX(1, 0, 0),
  MERAY_SUBHEX(0, 1, 0), MERAY_SUBHEX(1, 1, 0), MERAY_SUBHEX(0, 0, 1), MERAY_SUBHEX(1, 0, 1),
  MERAY_SUBHEX(0, 1, 1), MERAY_SUBHEX(1, 1, 1) };
#undef MERAY_SUBHEX

// 12-node wedge, quadratic across and linear along: mid-edge nodes 6 (0,1), 7 (1,2), 8 (2,0),
// 9 (3,4), 10 (4,5), 11 (5,3). The triangles' 4 sub-triangles, extruded.
constexpr LinearPiece QuadraticLinearWedge[] = { { W, { 0, 6, 8, 3, 9, 11 } },
  { W, { 6, 1, 7, 9, 4, 10 } }, { W, { 8, 7, 2, 11, 10, 5 } }, { W, { 6, 7, 8, 9, 10, 11 } } };

// 18-node wedge: the 15-node one's nodes and the centres 15 (0,1,4,3), 16 (1,2,5,4),
// 17 (2,0,3,5) of its quadrilaterals: 4 sub-triangles on each of 3 layers, 8 wedges.
constexpr LinearPiece BiQuadraticQuadraticWedge[] = { { W, { 0, 6, 8, 12, 15, 17 } },
  { W, { 6, 1, 7, 15, 13, 16 } }, { W, { 8, 7, 2, 17, 16, 14 } }, { W, { 6, 7, 8, 15, 16, 17 } },
  { W, { 12, 15, 17, 3, 9, 11 } }, { W, { 15, 13, 16, 9, 4, 10 } },
  { W, { 17, 16, 14, 11, 10, 5 } }, { W, { 15, 16, 17, 9, 10, 11 } } };

template <int N>
constexpr int Count(const LinearPiece (&)[N])
{
  return N;
}

struct Entry
{
  int Type, Nodes, Count;
  const LinearPiece* Pieces;
};

// VTK_QUADRATIC_TETRA 24, _HEXAHEDRON 25, _WEDGE 26, _PYRAMID 27, VTK_TRIQUADRATIC_HEXAHEDRON
// 29, VTK_QUADRATIC_LINEAR_WEDGE 31, VTK_BIQUADRATIC_QUADRATIC_WEDGE 32.
constexpr Entry Entries[] = { { 24, 10, Count(QuadraticTetra), QuadraticTetra },
  { 25, 20, Count(QuadraticHexahedron), QuadraticHexahedron },
  { 26, 15, Count(QuadraticWedge), QuadraticWedge },
  { 27, 13, Count(QuadraticPyramid), QuadraticPyramid },
  { 29, 27, Count(TriQuadraticHexahedron), TriQuadraticHexahedron },
  { 31, 12, Count(QuadraticLinearWedge), QuadraticLinearWedge },
  { 32, 18, Count(BiQuadraticQuadraticWedge), BiQuadraticQuadraticWedge } };

} // namespace

const LinearPiece* GetLinearPieces(int type, int& count, int& nodes)
{
  for (const Entry& e : Entries)
  {
    if (e.Type == type)
    {
      count = e.Count;
      nodes = e.Nodes;
      return e.Pieces;
    }
  }
  count = nodes = 0;
  return nullptr;
}

} // namespace meray
