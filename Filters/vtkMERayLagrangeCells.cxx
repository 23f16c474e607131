#include "vtkMERayLagrangeCells.h"

#include "CellShapes.h"

#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkHigherOrderHexahedron.h"
#include "vtkHigherOrderTetra.h"
#include "vtkHigherOrderWedge.h"

#include <cmath>
#include <sstream>

namespace
{
// The order whose node count `count(order)` is `nodes`, or 0.
template <typename Count>
int OrderOf(vtkIdType nodes, Count count)
{
  for (int p = 1; p <= 32; ++p)
  {
    if (count(p) == nodes)
    {
      return p;
    }
  }
  return 0;
}

// Parametric orientation of four lattice points: the sign of their determinant.
int LatticeSign(const int (*q)[3])
{
  const long long a[3] = { q[1][0] - q[0][0], q[1][1] - q[0][1], q[1][2] - q[0][2] };
  const long long b[3] = { q[2][0] - q[0][0], q[2][1] - q[0][1], q[2][2] - q[0][2] };
  const long long c[3] = { q[3][0] - q[0][0], q[3][1] - q[0][1], q[3][2] - q[0][2] };
  const long long d = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
    a[2] * (b[0] * c[1] - b[1] * c[0]);
  return d > 0 ? 1 : (d < 0 ? -1 : 0);
}

std::vector<vtkMERayLagrangeCells::Piece> HexahedronPieces(const int order[3])
{
  std::vector<vtkMERayLagrangeCells::Piece> pieces;
  static const int corner[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
    { 0, 0, 1 }, { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };
  for (int k = 0; k < order[2]; ++k)
  {
    for (int j = 0; j < order[1]; ++j)
    {
      for (int i = 0; i < order[0]; ++i)
      {
        vtkMERayLagrangeCells::Piece piece{ meray::ShapeHexahedron, {} };
        for (int c = 0; c < 8; ++c)
        {
          piece.Nodes[c] = vtkHigherOrderHexahedron::PointIndexFromIJK(
            i + corner[c][0], j + corner[c][1], k + corner[c][2], order);
        }
        pieces.push_back(piece);
      }
    }
  }
  return pieces;
}

std::vector<vtkMERayLagrangeCells::Piece> WedgePieces(const int order[3])
{
  std::vector<vtkMERayLagrangeCells::Piece> pieces;
  const int p = order[0];
  for (int k = 0; k < order[2]; ++k)
  {
    for (int j = 0; j < p; ++j)
    {
      for (int i = 0; i + j < p; ++i)
      {
        // The upward triangle at (i, j), then (but on the lattice's edge) the downward one;
        // both counter-clockwise, like the wedge's own.
        const int up[3][2] = { { i, j }, { i + 1, j }, { i, j + 1 } };
        const int down[3][2] = { { i + 1, j }, { i + 1, j + 1 }, { i, j + 1 } };
        for (int t = 0; t < (i + j + 1 < p ? 2 : 1); ++t)
        {
          const int(*tri)[2] = t == 0 ? up : down;
          vtkMERayLagrangeCells::Piece piece{ meray::ShapeWedge, {} };
          for (int c = 0; c < 6; ++c)
          {
            piece.Nodes[c] = vtkHigherOrderWedge::PointIndexFromIJK(
              tri[c % 3][0], tri[c % 3][1], k + c / 3, order);
          }
          pieces.push_back(piece);
        }
      }
    }
  }
  return pieces;
}

std::vector<vtkMERayLagrangeCells::Piece> TetraPieces(int p)
{
  std::vector<vtkMERayLagrangeCells::Piece> pieces;
  // Lattice point (i, j, k) is barycentric index (i, j, k, p - i - j - k) in VTK's order.
  auto node = [p](const int* q)
  {
    const vtkIdType b[4] = { q[0], q[1], q[2], p - q[0] - q[1] - q[2] };
    return static_cast<int>(vtkHigherOrderTetra::Index(b, p));
  };
  auto add = [&](int (*q)[3])
  {
    if (LatticeSign(q) < 0)
    {
      std::swap(q[0], q[1]); // the cell's own orientation
    }
    vtkMERayLagrangeCells::Piece piece{ meray::ShapeTetra, {} };
    for (int c = 0; c < 4; ++c)
    {
      piece.Nodes[c] = node(q[c]);
    }
    pieces.push_back(piece);
  };
  for (int k = 0; k < p; ++k)
  {
    for (int j = 0; j + k < p; ++j)
    {
      for (int i = 0; i + j + k < p; ++i)
      {
        int up[4][3] = { { i, j, k }, { i + 1, j, k }, { i, j + 1, k }, { i, j, k + 1 } };
        add(up);
        if (i + j + k + 2 > p)
        {
          continue;
        }
        // The octahedron between, split around its diagonal (i + 1, j, k) - (i, j + 1, k + 1).
        const int a[3] = { i + 1, j, k }, f[3] = { i, j + 1, k + 1 };
        const int ring[4][3] = { { i, j + 1, k }, { i + 1, j + 1, k }, { i + 1, j, k + 1 },
          { i, j, k + 1 } };
        for (int r = 0; r < 4; ++r)
        {
          int tet[4][3];
          for (int c = 0; c < 3; ++c)
          {
            tet[0][c] = a[c];
            tet[1][c] = f[c];
            tet[2][c] = ring[r][c];
            tet[3][c] = ring[(r + 1) % 4][c];
          }
          add(tet);
        }
        if (i + j + k + 3 > p)
        {
          continue;
        }
        int down[4][3] = { { i + 1, j + 1, k }, { i + 1, j, k + 1 }, { i, j + 1, k + 1 },
          { i + 1, j + 1, k + 1 } };
        add(down);
      }
    }
  }
  return pieces;
}
} // namespace

//------------------------------------------------------------------------------
bool vtkMERayLagrangeCells::IsLagrange(int type)
{
  return type == VTK_LAGRANGE_TETRAHEDRON || type == VTK_LAGRANGE_HEXAHEDRON ||
    type == VTK_LAGRANGE_WEDGE || type == VTK_BEZIER_TETRAHEDRON ||
    type == VTK_BEZIER_HEXAHEDRON || type == VTK_BEZIER_WEDGE;
}

//------------------------------------------------------------------------------
const std::vector<vtkMERayLagrangeCells::Piece>* vtkMERayLagrangeCells::GetPieces(
  int type, vtkIdType nodes, vtkDataArray* degrees, vtkIdType cell, std::string& why)
{
  int order[3] = { 0, 0, 0 };
  if (degrees && degrees->GetNumberOfComponents() == 3 && cell < degrees->GetNumberOfTuples())
  {
    for (int a = 0; a < 3; ++a)
    {
      order[a] = static_cast<int>(degrees->GetComponent(cell, a));
    }
  }
  auto hex = [](int p) { return vtkIdType(p + 1) * (p + 1) * (p + 1); };
  auto wedge = [](int p) { return vtkIdType(p + 1) * (p + 2) / 2 * (p + 1); };
  auto tetra = [](int p) { return vtkIdType(p + 1) * (p + 2) * (p + 3) / 6; };
  vtkIdType expected = -1;
  if (type == VTK_BEZIER_TETRAHEDRON || type == VTK_BEZIER_HEXAHEDRON || type == VTK_BEZIER_WEDGE)
  {
    // Bezier cells number their control points as Lagrange cells number their nodes.
    type += VTK_LAGRANGE_TETRAHEDRON - VTK_BEZIER_TETRAHEDRON;
  }
  if (type == VTK_LAGRANGE_HEXAHEDRON)
  {
    if (order[0] <= 0)
    {
      order[0] = order[1] = order[2] = OrderOf(nodes, hex);
    }
    expected = vtkIdType(order[0] + 1) * (order[1] + 1) * (order[2] + 1);
  }
  else if (type == VTK_LAGRANGE_WEDGE)
  {
    if (order[0] <= 0)
    {
      order[0] = order[1] = order[2] = OrderOf(nodes, wedge);
    }
    order[1] = order[0];
    expected = vtkIdType(order[0] + 1) * (order[0] + 2) / 2 * (order[2] + 1);
  }
  else
  {
    order[0] = order[1] = order[2] = OrderOf(nodes, tetra);
    expected = tetra(order[0]);
  }
  if (order[0] <= 0 || order[1] <= 0 || order[2] <= 0 || expected != nodes)
  {
    std::ostringstream msg;
    msg << "has " << nodes << " points, which fit no order of its type";
    why = msg.str();
    return nullptr;
  }
  const std::array<int, 4> key = { type, order[0], order[1], order[2] };
  auto found = this->Cache.find(key);
  if (found == this->Cache.end())
  {
    found = this->Cache
              .emplace(key,
                type == VTK_LAGRANGE_HEXAHEDRON ? HexahedronPieces(order)
                  : type == VTK_LAGRANGE_WEDGE  ? WedgePieces(order)
                                                : TetraPieces(order[0]))
              .first;
  }
  return &found->second;
}
