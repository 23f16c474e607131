/**
 * @file CellShapes.h
 * @brief The linear 3D cells meray walks: their faces, the triangles rays cross, and their
 * interpolation functions.
 *
 * Shapes are numbered like VTK's cell types (VTK_TETRA = 10, VTK_VOXEL = 11,
 * VTK_HEXAHEDRON = 12, VTK_WEDGE = 13, VTK_PYRAMID = 14, VTK_PENTAGONAL_PRISM = 15,
 * VTK_HEXAGONAL_PRISM = 16), so a grid's cell-type array can be used as it is; the local vertex
 * orders and face lists are VTK's too.
 *
 * Every face is listed with the same orientation relative to its cell (all outward for a cell
 * with VTK's positive orientation, all inward for an inverted one); the walk only relies on
 * this consistency, never on the absolute orientation. A face of n > 3 vertices is crossed as
 * the n - 2 triangles of the fan from its smallest global vertex id (for a quadrilateral: the
 * two triangles either side of the diagonal through that id): a rule that both cells sharing
 * the face apply to the same ids, so they split it identically and a ray crossing the face
 * crosses the same triangle from either side (no crack, no double count). The triangles of a
 * fan are its parts, counted from the side of the smaller of the fan vertex's two neighbours,
 * so a part's number does not depend on the face's orientation. A cell's triangles are
 * numbered by slot: 2 * face + part for the first two parts of each face, then the further
 * parts of its pentagons and hexagons (TriangleSlot).
 */
#ifndef meray_CellShapes_h
#define meray_CellShapes_h

#include "PrismFunctions.h"

#include <cmath>
#include <cstdint>

namespace meray
{

enum CellShape : std::uint8_t
{
  ShapeTetra = 10,
  ShapeVoxel = 11,
  ShapeHexahedron = 12,
  ShapeWedge = 13,
  ShapePyramid = 14,
  ShapePentagonalPrism = 15,
  ShapeHexagonalPrism = 16
};

/// Shapes, indexed shape - ShapeTetra.
constexpr int NumberOfShapes = 7;

/// Largest numbers over all shapes (the hexagonal prism's).
constexpr int MaxCellPoints = 12;
constexpr int MaxCellFaces = 8;
constexpr int MaxFaceSize = 6;
constexpr int MaxCellTriangles = 20;

/// Faces of one shape: vertex counts and local vertex ids (cyclic, consistently oriented).
struct ShapeFaces
{
  int Points;
  int Faces;
  int Size[MaxCellFaces];
  int Vertex[MaxCellFaces][MaxFaceSize];
};

/// Local vertex indices of face f of a tetrahedron (face f is opposite vertex f). The order is
/// cyclic and the same for every cell; orientation is handled per cell at run time.
constexpr int TetFaceVertices[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };

namespace detail
{
constexpr ShapeFaces TetraFaces()
{
  ShapeFaces faces{ 4, 4, { 3, 3, 3, 3 }, {} };
  for (int f = 0; f < 4; ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      faces.Vertex[f][k] = TetFaceVertices[f][k];
    }
  }
  return faces;
}
} // namespace detail

/// Face tables; for the tetrahedron face f is opposite vertex f (TetFaceVertices).
inline const ShapeFaces* GetShapeFaces(int shape)
{
  static constexpr ShapeFaces tetra = detail::TetraFaces();
  static const ShapeFaces hexahedron = { 8, 6, { 4, 4, 4, 4, 4, 4 },
    { { 0, 4, 7, 3 }, { 1, 2, 6, 5 }, { 0, 1, 5, 4 }, { 3, 7, 6, 2 }, { 0, 3, 2, 1 },
      { 4, 5, 6, 7 } } };
  // The hexahedron's faces with VTK's voxel numbering (x fastest, then y, then z).
  static const ShapeFaces voxel = { 8, 6, { 4, 4, 4, 4, 4, 4 },
    { { 0, 4, 6, 2 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 }, { 2, 6, 7, 3 }, { 0, 2, 3, 1 },
      { 4, 5, 7, 6 } } };
  static const ShapeFaces wedge = { 6, 5, { 3, 3, 4, 4, 4 },
    { { 0, 1, 2 }, { 3, 5, 4 }, { 0, 3, 4, 1 }, { 1, 4, 5, 2 }, { 2, 5, 3, 0 } } };
  static const ShapeFaces pyramid = { 5, 5, { 4, 3, 3, 3, 3 },
    { { 0, 3, 2, 1 }, { 0, 1, 4 }, { 1, 2, 4 }, { 2, 3, 4 }, { 3, 0, 4 } } };
  static const ShapeFaces pentagonalPrism = { 10, 7, { 5, 5, 4, 4, 4, 4, 4 },
    { { 0, 4, 3, 2, 1 }, { 5, 6, 7, 8, 9 }, { 0, 1, 6, 5 }, { 1, 2, 7, 6 }, { 2, 3, 8, 7 },
      { 3, 4, 9, 8 }, { 4, 0, 5, 9 } } };
  static const ShapeFaces hexagonalPrism = { 12, 8, { 6, 6, 4, 4, 4, 4, 4, 4 },
    { { 0, 5, 4, 3, 2, 1 }, { 6, 7, 8, 9, 10, 11 }, { 0, 1, 7, 6 }, { 1, 2, 8, 7 },
      { 2, 3, 9, 8 }, { 3, 4, 10, 9 }, { 4, 5, 11, 10 }, { 5, 0, 6, 11 } } };
  switch (shape)
  {
    case ShapeTetra:
      return &tetra;
    case ShapeVoxel:
      return &voxel;
    case ShapeHexahedron:
      return &hexahedron;
    case ShapeWedge:
      return &wedge;
    case ShapePyramid:
      return &pyramid;
    case ShapePentagonalPrism:
      return &pentagonalPrism;
    case ShapeHexagonalPrism:
      return &hexagonalPrism;
    default:
      return nullptr;
  }
}

/// Face keys are cell * stride + triangle slot: 16 slots hold every shape's triangles but the
/// hexagonal prism's 20, so a mesh with hexagonal prisms takes the wide stride. A key is 64-bit
/// (32 bits capped a mesh at 134,217,727 cells); lists of them keep 32 bits where every key fits
/// (FaceKeyList.h).
using FaceKey = std::int64_t;
constexpr int NarrowKeyStride = 16;
constexpr int WideKeyStride = 32;

/// The triangle slot of part `part` of face `f` (TriangleSlots).
inline int TriangleSlot(const ShapeFaces& faces, int f, int part)
{
  if (part < 2)
  {
    return 2 * f + part;
  }
  int slot = 2 * faces.Faces;
  for (int g = 0; g < f; ++g)
  {
    slot += faces.Size[g] > 4 ? faces.Size[g] - 4 : 0;
  }
  return slot + part - 2;
}

/// The face and part of triangle slot t; false for a slot the shape does not use.
inline bool SlotTriangle(const ShapeFaces& faces, int t, int& f, int& part)
{
  if (t < 2 * faces.Faces)
  {
    f = t >> 1;
    part = t & 1;
    return part < faces.Size[f] - 2;
  }
  int slot = 2 * faces.Faces;
  for (int g = 0; g < faces.Faces; ++g)
  {
    const int extra = faces.Size[g] - 4;
    if (extra > 0 && t < slot + extra)
    {
      f = g;
      part = 2 + t - slot;
      return true;
    }
    slot += extra > 0 ? extra : 0;
  }
  return false;
}

/// One past the largest triangle slot of a shape.
inline int TriangleSlots(const ShapeFaces& faces)
{
  int slots = 2 * faces.Faces;
  for (int g = 0; g < faces.Faces; ++g)
  {
    slots += faces.Size[g] > 4 ? faces.Size[g] - 4 : 0;
  }
  return slots;
}

/// One triangle of a cell's surface, as local vertex indices in the face's orientation.
struct CellTriangle
{
  std::int8_t V[3];
  std::int8_t Face;
  std::int8_t Part;
};

/// Position in face `q` (n local ids) of the vertex with the smallest global id: the fan's.
inline int FanVertex(const int* q, int n, const std::int64_t* ids)
{
  int m = 0;
  for (int k = 1; k < n; ++k)
  {
    if (ids[q[k]] < ids[q[m]])
    {
      m = k;
    }
  }
  return m;
}

/// Whether the parts of the fan from q[c] are counted from its next vertex (the smaller of the
/// two neighbours of q[c]) rather than from its previous one.
inline bool FanFromNext(const int* q, int n, int c, const std::int64_t* ids)
{
  return ids[q[(c + 1) % n]] < ids[q[(c + n - 1) % n]];
}

/// The local vertices of part `part` of face `q` (n local ids, n >= 4) of a cell with global
/// point ids `ids`, in the face's orientation (the fan from the smallest global id).
inline void PolygonTriangle(const int* q, int n, const std::int64_t* ids, int part, int out[3])
{
  const int m = FanVertex(q, n, ids);
  // Triangle i of the fan, in the face's order, is (m, m + i, m + i + 1).
  const int i = FanFromNext(q, n, m, ids) ? part + 1 : n - 2 - part;
  out[0] = q[m];
  out[1] = q[(m + i) % n];
  out[2] = q[(m + i + 1) % n];
}

/// Local vertices of the triangle in slot t of a cell; false if the cell has none.
inline bool GetCellTriangle(const ShapeFaces& faces, const std::int64_t* ids, int t, int out[3])
{
  int f, part;
  if (!SlotTriangle(faces, t, f, part))
  {
    return false;
  }
  if (faces.Size[f] == 3)
  {
    out[0] = faces.Vertex[f][0];
    out[1] = faces.Vertex[f][1];
    out[2] = faces.Vertex[f][2];
    return true;
  }
  PolygonTriangle(faces.Vertex[f], faces.Size[f], ids, part, out);
  return true;
}

/// All triangles of a cell's surface; returns their number.
inline int GetCellTriangles(const ShapeFaces& faces, const std::int64_t* ids, CellTriangle* out)
{
  int n = 0;
  for (int f = 0; f < faces.Faces; ++f)
  {
    for (int half = 0; half < faces.Size[f] - 2; ++half)
    {
      int v[3] = { 0, 0, 0 };
      GetCellTriangle(faces, ids, TriangleSlot(faces, f, half), v);
      out[n].V[0] = static_cast<std::int8_t>(v[0]);
      out[n].V[1] = static_cast<std::int8_t>(v[1]);
      out[n].V[2] = static_cast<std::int8_t>(v[2]);
      out[n].Face = static_cast<std::int8_t>(f);
      out[n].Part = static_cast<std::int8_t>(half);
      ++n;
    }
  }
  return n;
}

/// Edges of a shape's triangulated surface for the ray walk: the boundary edges of its faces,
/// then the diagonals of every face's fans (a given cell uses one fan per face), and for every
/// face, fan choice and triangle the local vertices, the edge indices and whether each edge is
/// traversed from its lower to its higher local index (+1) or the reverse (-1).
constexpr int MaxShapeEdges = 48; // the hexagonal prism: 18 sides, 12 quad and 18 hexagon diagonals
struct ShapeEdges
{
  int Count = 0;
  std::int8_t A[MaxShapeEdges], B[MaxShapeEdges];
  /// [face][fan choice][triangle of the fan, in the face's order]. The choice of a quad is 0
  /// for the split along face vertices 0-2 and 1 along 1-3 (FanChoice); of a larger polygon
  /// the position of the fan's vertex.
  std::int8_t V[MaxCellFaces][MaxFaceSize][MaxFaceSize - 2][3];
  std::int8_t E[MaxCellFaces][MaxFaceSize][MaxFaceSize - 2][3];
  std::int8_t O[MaxCellFaces][MaxFaceSize][MaxFaceSize - 2][3];
  /// Edge indices of the diagonals of each fan (n - 3 of them; none for a triangle).
  std::int8_t Diagonals[MaxCellFaces][MaxFaceSize][MaxFaceSize - 3];
  int BaseCount = 0;                     ///< boundary edges come first
  std::int8_t Index[MaxCellPoints][MaxCellPoints]; ///< edge of a local vertex pair, or -1
};

/// The fan choice of face `q` (n local ids) of a cell with global ids `ids` (ShapeEdges::V).
inline int FanChoice(const int* q, int n, const std::int64_t* ids)
{
  if (n == 3)
  {
    return 0;
  }
  if (n == 4)
  {
    const std::int64_t a = ids[q[0]], b = ids[q[1]], c = ids[q[2]], d = ids[q[3]];
    return (b < d ? b : d) < (a < c ? a : c) ? 1 : 0;
  }
  return FanVertex(q, n, ids);
}

namespace detail
{
inline ShapeEdges BuildShapeEdges(const ShapeFaces& faces)
{
  ShapeEdges e;
  for (auto& row : e.Index)
  {
    for (auto& index : row)
    {
      index = -1;
    }
  }
  auto edge = [&](int a, int b)
  {
    const int lo = a < b ? a : b, hi = a < b ? b : a;
    for (int k = 0; k < e.Count; ++k)
    {
      if (e.A[k] == lo && e.B[k] == hi)
      {
        return k;
      }
    }
    e.A[e.Count] = static_cast<std::int8_t>(lo);
    e.B[e.Count] = static_cast<std::int8_t>(hi);
    e.Index[lo][hi] = e.Index[hi][lo] = static_cast<std::int8_t>(e.Count);
    return e.Count++;
  };
  for (int f = 0; f < faces.Faces; ++f)
  {
    for (int i = 0; i < faces.Size[f]; ++i)
    {
      edge(faces.Vertex[f][i], faces.Vertex[f][(i + 1) % faces.Size[f]]);
    }
  }
  e.BaseCount = e.Count;
  for (int f = 0; f < faces.Faces; ++f)
  {
    const int* q = faces.Vertex[f];
    const int n = faces.Size[f];
    const int choices = n == 3 ? 1 : (n == 4 ? 2 : n);
    for (int c = 0; c < choices; ++c)
    {
      // The fan from q[c], in the face's orientation: (q[c], q[c + i], q[c + i + 1]).
      for (int t = 0; t < n - 2; ++t)
      {
        const int tri[3] = { q[c], q[(c + t + 1) % n], q[(c + t + 2) % n] };
        for (int k = 0; k < 3; ++k)
        {
          const int a = tri[k], b = tri[(k + 1) % 3];
          e.V[f][c][t][k] = static_cast<std::int8_t>(a);
          e.E[f][c][t][k] = static_cast<std::int8_t>(edge(a, b));
          e.O[f][c][t][k] = static_cast<std::int8_t>(a < b ? 1 : -1);
        }
      }
      for (int k = 0; k < n - 3; ++k)
      {
        e.Diagonals[f][c][k] = static_cast<std::int8_t>(edge(q[c], q[(c + k + 2) % n]));
      }
    }
  }
  return e;
}
} // namespace detail

/// The edge tables of a shape (built once).
inline const ShapeEdges& GetShapeEdges(int shape)
{
  static const ShapeEdges tables[NumberOfShapes] = {
    detail::BuildShapeEdges(*GetShapeFaces(ShapeTetra)),
    detail::BuildShapeEdges(*GetShapeFaces(ShapeVoxel)),
    detail::BuildShapeEdges(*GetShapeFaces(ShapeHexahedron)),
    detail::BuildShapeEdges(*GetShapeFaces(ShapeWedge)),
    detail::BuildShapeEdges(*GetShapeFaces(ShapePyramid)),
    detail::BuildShapeEdges(*GetShapeFaces(ShapePentagonalPrism)),
    detail::BuildShapeEdges(*GetShapeFaces(ShapeHexagonalPrism))
  };
  return tables[shape - ShapeTetra];
}

/// Interpolation functions of a shape at parametric point r (VTK's conventions) and, when
/// `derivatives` is given, their derivatives (3 per function, d/dr0, d/dr1, d/dr2).
inline void ShapeFunctions(int shape, const double r[3], double* weights, double* derivatives)
{
  const double x = r[0], y = r[1], z = r[2];
  switch (shape)
  {
    case ShapeHexahedron:
    case ShapeVoxel:
    {
      // Hexahedron corners in VTK order; the voxel swaps 2<->3 and 6<->7.
      static const int hexCorner[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
        { 0, 0, 1 }, { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };
      static const int voxelCorner[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 1, 1, 0 },
        { 0, 0, 1 }, { 1, 0, 1 }, { 0, 1, 1 }, { 1, 1, 1 } };
      const int(*corner)[3] = shape == ShapeHexahedron ? hexCorner : voxelCorner;
      for (int k = 0; k < 8; ++k)
      {
        const double fx = corner[k][0] ? x : 1.0 - x, dx = corner[k][0] ? 1.0 : -1.0;
        const double fy = corner[k][1] ? y : 1.0 - y, dy = corner[k][1] ? 1.0 : -1.0;
        const double fz = corner[k][2] ? z : 1.0 - z, dz = corner[k][2] ? 1.0 : -1.0;
        weights[k] = fx * fy * fz;
        if (derivatives)
        {
          derivatives[3 * k] = dx * fy * fz;
          derivatives[3 * k + 1] = fx * dy * fz;
          derivatives[3 * k + 2] = fx * fy * dz;
        }
      }
      return;
    }
    case ShapeWedge:
    {
      // Linear on the triangle (1 - x - y, x, y), linear in z between the two triangles.
      const double b[3] = { 1.0 - x - y, x, y };
      const double db[3][2] = { { -1.0, -1.0 }, { 1.0, 0.0 }, { 0.0, 1.0 } };
      for (int k = 0; k < 3; ++k)
      {
        weights[k] = b[k] * (1.0 - z);
        weights[k + 3] = b[k] * z;
        if (derivatives)
        {
          derivatives[3 * k] = db[k][0] * (1.0 - z);
          derivatives[3 * k + 1] = db[k][1] * (1.0 - z);
          derivatives[3 * k + 2] = -b[k];
          derivatives[3 * (k + 3)] = db[k][0] * z;
          derivatives[3 * (k + 3) + 1] = db[k][1] * z;
          derivatives[3 * (k + 3) + 2] = b[k];
        }
      }
      return;
    }
    case ShapePyramid:
    {
      // VTK's pyramid: bilinear on the base, collapsing linearly to the apex.
      static const int corner[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
      for (int k = 0; k < 4; ++k)
      {
        const double fx = corner[k][0] ? x : 1.0 - x, dx = corner[k][0] ? 1.0 : -1.0;
        const double fy = corner[k][1] ? y : 1.0 - y, dy = corner[k][1] ? 1.0 : -1.0;
        weights[k] = fx * fy * (1.0 - z);
        if (derivatives)
        {
          derivatives[3 * k] = dx * fy * (1.0 - z);
          derivatives[3 * k + 1] = fx * dy * (1.0 - z);
          derivatives[3 * k + 2] = -fx * fy;
        }
      }
      weights[4] = z;
      if (derivatives)
      {
        derivatives[12] = 0.0;
        derivatives[13] = 0.0;
        derivatives[14] = 1.0;
      }
      return;
    }
    case ShapePentagonalPrism:
      detail::PrismFunctions(5, r, weights, derivatives);
      return;
    case ShapeHexagonalPrism:
      detail::PrismFunctions(6, r, weights, derivatives);
      return;
    default: // tetrahedron: barycentric
    {
      weights[0] = 1.0 - x - y - z;
      weights[1] = x;
      weights[2] = y;
      weights[3] = z;
      if (derivatives)
      {
        static const double d[12] = { -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1 };
        for (int k = 0; k < 12; ++k)
        {
          derivatives[k] = d[k];
        }
      }
      return;
    }
  }
}

/// Parametric coordinates of local vertex k of a shape (the pyramid's apex at the axis).
inline void ShapeCorner(int shape, int k, double r[3])
{
  static const double hexahedron[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
    { 0, 0, 1 }, { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };
  static const double voxel[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 1, 1, 0 },
    { 0, 0, 1 }, { 1, 0, 1 }, { 0, 1, 1 }, { 1, 1, 1 } };
  static const double wedge[6][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 },
    { 1, 0, 1 }, { 0, 1, 1 } };
  static const double pyramid[5][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
    { 0.5, 0.5, 1 } };
  static const double tetra[4][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  if (shape == ShapePentagonalPrism || shape == ShapeHexagonalPrism)
  {
    const int n = shape == ShapePentagonalPrism ? 5 : 6;
    detail::PolygonVertex(n, k % n, r);
    r[2] = k < n ? 0.0 : 1.0;
    return;
  }
  const double* c = shape == ShapeHexahedron ? hexahedron[k]
    : shape == ShapeVoxel                    ? voxel[k]
    : shape == ShapeWedge                    ? wedge[k]
    : shape == ShapePyramid                  ? pyramid[k]
                                             : tetra[k];
  r[0] = c[0];
  r[1] = c[1];
  r[2] = c[2];
}

/// Whether a hexahedron or voxel (`points`: its 8 vertices in VTK order) is tangled: the three
/// edges at its corners are not all oriented alike (some corner right-handed, another
/// left-handed or flat), so its surface folds through itself and the cell has no well-defined
/// inside. A mirrored cell (every corner left-handed) is not tangled. Other shapes: false.
/// `orient(a, b, c, d)` is the sign of det[b - a, c - a, d - a] (exact: Orient3DSign).
template <class Orient>
bool IsTangledCell(int shape, const double* const* points, Orient orient)
{
  if (shape != ShapeHexahedron && shape != ShapeVoxel)
  {
    return false;
  }
  int handedness = 0;
  for (int k = 0; k < 8; ++k)
  {
    double r[3];
    ShapeCorner(shape, k, r);
    // The corners one parametric step away along x, y and z, and the parametric orientation
    // of those three edges.
    int along[3] = { -1, -1, -1 };
    int parametric = 1;
    for (int j = 0; j < 8; ++j)
    {
      double q[3];
      ShapeCorner(shape, j, q);
      int axis = -1, differing = 0;
      for (int a = 0; a < 3; ++a)
      {
        if (q[a] != r[a])
        {
          axis = a;
          ++differing;
        }
      }
      if (differing == 1)
      {
        along[axis] = j;
        parametric *= q[axis] > r[axis] ? 1 : -1;
      }
    }
    const int sign =
      parametric * orient(points[k], points[along[0]], points[along[1]], points[along[2]]);
    if (sign == 0 || (handedness != 0 && sign != handedness))
    {
      return true;
    }
    handedness = sign;
  }
  return false;
}

/// Parametric centre of a shape (Newton's starting point).
inline void ShapeCenter(int shape, double r[3])
{
  switch (shape)
  {
    case ShapeWedge:
      r[0] = r[1] = 1.0 / 3.0;
      r[2] = 0.5;
      return;
    case ShapePyramid:
      r[0] = r[1] = 0.5;
      r[2] = 0.2;
      return;
    case ShapeTetra:
      r[0] = r[1] = r[2] = 0.25;
      return;
    default:
      r[0] = r[1] = r[2] = 0.5;
  }
}

/// Moves parametric point r into the shape's domain (the nearest point for boxes, a
/// projection for the wedge's and tetrahedron's triangles, towards the centre for a prism's
/// polygon).
inline void ClampToShape(int shape, double r[3])
{
  for (int k = 0; k < 3; ++k)
  {
    r[k] = r[k] < 0.0 ? 0.0 : (r[k] > 1.0 ? 1.0 : r[k]);
  }
  if (shape == ShapePentagonalPrism || shape == ShapeHexagonalPrism)
  {
    // The centre's edge areas are all positive; the point's negative ones say how far along
    // the segment from the centre the polygon ends.
    const int n = shape == ShapePentagonalPrism ? 5 : 6;
    double keep = 1.0;
    for (int k = 0; k < n; ++k)
    {
      double p[2], q[2];
      detail::PolygonVertex(n, k, p);
      detail::PolygonVertex(n, (k + 1) % n, q);
      auto area = [&](double x, double y)
      { return (p[0] - x) * (q[1] - y) - (q[0] - x) * (p[1] - y); };
      const double inside = area(0.5, 0.5), here = area(r[0], r[1]);
      if (here < 0.0)
      {
        keep = std::fmin(keep, inside / (inside - here));
      }
    }
    r[0] = 0.5 + keep * (r[0] - 0.5);
    r[1] = 0.5 + keep * (r[1] - 0.5);
  }
  if (shape == ShapeWedge && r[0] + r[1] > 1.0)
  {
    const double s = r[0] + r[1];
    r[0] /= s;
    r[1] /= s;
  }
  else if (shape == ShapeTetra && r[0] + r[1] + r[2] > 1.0)
  {
    const double s = r[0] + r[1] + r[2];
    r[0] /= s;
    r[1] /= s;
    r[2] /= s;
  }
}

/// Newton's method for F(r) = 0 from the initial r: `residual(r, f, jacobian)` fills F(r) and
/// its 3x3 Jacobian. Converged when a step is below 1e-7 in parametric units (quadratic
/// convergence: about 1e-14 left); otherwise, or with a singular Jacobian, r is clamped into
/// the shape's domain and false returned.
template <class Residual>
bool SolveNewton(int shape, Residual residual, double r[3])
{
  for (int iteration = 0; iteration < 20; ++iteration)
  {
    double f[3], j[3][3];
    residual(r, f, j);
    // Solve J dr = -f by Cramer's rule.
    const double c00 = j[1][1] * j[2][2] - j[1][2] * j[2][1];
    const double c01 = j[1][2] * j[2][0] - j[1][0] * j[2][2];
    const double c02 = j[1][0] * j[2][1] - j[1][1] * j[2][0];
    const double det = j[0][0] * c00 + j[0][1] * c01 + j[0][2] * c02;
    if (!(det != 0.0) || !std::isfinite(det))
    {
      ClampToShape(shape, r);
      return false;
    }
    const double inv = 1.0 / det;
    const double dr0 = -inv *
      (f[0] * c00 + f[1] * (j[0][2] * j[2][1] - j[0][1] * j[2][2]) +
        f[2] * (j[0][1] * j[1][2] - j[0][2] * j[1][1]));
    const double dr1 = -inv *
      (f[0] * c01 + f[1] * (j[0][0] * j[2][2] - j[0][2] * j[2][0]) +
        f[2] * (j[0][2] * j[1][0] - j[0][0] * j[1][2]));
    const double dr2 = -inv *
      (f[0] * c02 + f[1] * (j[0][1] * j[2][0] - j[0][0] * j[2][1]) +
        f[2] * (j[0][0] * j[1][1] - j[0][1] * j[1][0]));
    r[0] += dr0;
    r[1] += dr1;
    r[2] += dr2;
    if (std::fabs(dr0) + std::fabs(dr1) + std::fabs(dr2) < 1e-7)
    {
      return true;
    }
  }
  ClampToShape(shape, r);
  return false;
}

/// Finds the parametric coordinates r of point x in a cell with vertex positions `points`
/// (3 per local vertex) by Newton's method from the initial r. Returns false if it does not
/// converge; r is then clamped into the shape's domain (a degenerate or inverted cell), so the
/// interpolated value stays within the cell's vertex values.
inline bool InverseMap(
  int shape, const double* const* points, int n, const double x[3], double r[3])
{
  auto residual = [&](const double* q, double f[3], double j[3][3])
  {
    double w[MaxCellPoints], d[3 * MaxCellPoints];
    ShapeFunctions(shape, q, w, d);
    for (int a = 0; a < 3; ++a)
    {
      f[a] = -x[a];
      j[a][0] = j[a][1] = j[a][2] = 0.0;
    }
    for (int k = 0; k < n; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        f[a] += w[k] * points[k][a];
        for (int b = 0; b < 3; ++b)
        {
          j[a][b] += points[k][a] * d[3 * k + b];
        }
      }
    }
  };
  return SolveNewton(shape, residual, r);
}

/// A hexahedron's (or voxel's) trilinear map and scalar in monomial form,
/// f(x, y, z) = c0 + c1 x + c2 y + c3 z + c4 xy + c5 yz + c6 xz + c7 xyz: built once per cell
/// visit, it makes each Newton iteration a few dozen operations.
struct Trilinear
{
  double C[8][3];
  double S[8];

  /// `points`/`values` in the shape's local vertex order.
  void Build(int shape, const double* const* points, const double* values)
  {
    // Local vertex of corner (i, j, k) = index [i + 2 j + 4 k].
    static const int hexahedron[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };
    static const int voxel[8] = { 0, 1, 2, 3, 4, 5, 6, 7 };
    const int* v = shape == ShapeVoxel ? voxel : hexahedron;
    auto monomials = [&](auto corner, double* out, int stride)
    {
      const double v000 = corner(v[0]), v100 = corner(v[1]), v010 = corner(v[2]);
      const double v110 = corner(v[3]), v001 = corner(v[4]), v101 = corner(v[5]);
      const double v011 = corner(v[6]), v111 = corner(v[7]);
      out[0 * stride] = v000;
      out[1 * stride] = v100 - v000;
      out[2 * stride] = v010 - v000;
      out[3 * stride] = v001 - v000;
      out[4 * stride] = v110 - v100 - v010 + v000;
      out[5 * stride] = v011 - v010 - v001 + v000;
      out[6 * stride] = v101 - v100 - v001 + v000;
      out[7 * stride] = v111 - v110 - v101 - v011 + v100 + v010 + v001 - v000;
    };
    for (int a = 0; a < 3; ++a)
    {
      monomials([&](int k) { return points[k][a]; }, &this->C[0][a], 3);
    }
    monomials([&](int k) { return values[k]; }, this->S, 1);
  }

  double Value(const double r[3]) const
  {
    const double x = r[0], y = r[1], z = r[2];
    const double* c = this->S;
    return c[0] + c[1] * x + c[2] * y + c[3] * z + c[4] * x * y + c[5] * y * z + c[6] * x * z +
      c[7] * x * y * z;
  }

  /// Newton's method for the parametric point of x, from r; as InverseMap.
  bool Inverse(const double x[3], double r[3]) const
  {
    auto residual = [&](const double* q, double f[3], double j[3][3])
    {
      const double p = q[0], s = q[1], t = q[2];
      for (int a = 0; a < 3; ++a)
      {
        const double c0 = this->C[0][a], c1 = this->C[1][a], c2 = this->C[2][a];
        const double c3 = this->C[3][a], c4 = this->C[4][a], c5 = this->C[5][a];
        const double c6 = this->C[6][a], c7 = this->C[7][a];
        f[a] = c0 + c1 * p + c2 * s + c3 * t + c4 * p * s + c5 * s * t + c6 * p * t +
          c7 * p * s * t - x[a];
        j[a][0] = c1 + c4 * s + c6 * t + c7 * s * t;
        j[a][1] = c2 + c4 * p + c5 * t + c7 * p * t;
        j[a][2] = c3 + c5 * s + c6 * p + c7 * p * s;
      }
    };
    return SolveNewton(ShapeHexahedron, residual, r);
  }
};

} // namespace meray

#endif
