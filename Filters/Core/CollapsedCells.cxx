#include "CollapsedCells.h"

#include "CellShapes.h"

#include <algorithm>
#include <array>

namespace meray
{

namespace
{
// Sorts a few values in place (std::sort on a short array draws GCC 12's false -Warray-bounds).
void SortFew(std::int64_t* v, int n)
{
  for (int k = 1; k < n; ++k)
  {
    const std::int64_t x = v[k];
    int j = k;
    for (; j > 0 && v[j - 1] > x; --j)
    {
      v[j] = v[j - 1];
    }
    v[j] = x;
  }
}

// A merged face: up to MaxFaceSize distinct corner ids in the face's cyclic order.
struct Face
{
  int Size = 0;
  std::int64_t Ids[MaxFaceSize] = {};

  // The ids in increasing order, -1 after them: the face's corner set, as a key.
  std::array<std::int64_t, MaxFaceSize> Sorted() const
  {
    std::array<std::int64_t, MaxFaceSize> s;
    s.fill(-1);
    std::copy(this->Ids, this->Ids + std::min(this->Size, MaxFaceSize), s.begin());
    SortFew(s.data(), std::min(this->Size, MaxFaceSize));
    return s;
  }
  bool Has(std::int64_t id) const
  {
    return std::find(this->Ids, this->Ids + this->Size, id) != this->Ids + this->Size;
  }
  // Whether a then b are consecutive in the face's cycle, in either direction.
  bool HasEdge(std::int64_t a, std::int64_t b) const
  {
    for (int k = 0; k < this->Size; ++k)
    {
      const std::int64_t p = this->Ids[k], q = this->Ids[(k + 1) % this->Size];
      if ((p == a && q == b) || (p == b && q == a))
      {
        return true;
      }
    }
    return false;
  }
};

// The face with consecutive repeats dropped; Size 0 when it has no area (fewer than three
// distinct corners, or a corner met twice: the face folded onto itself).
Face Merge(const std::int64_t* cell, const int* local, int size)
{
  Face f;
  for (int k = 0; k < size; ++k)
  {
    const std::int64_t id = cell[local[k]];
    if (f.Size == 0 || f.Ids[f.Size - 1] != id)
    {
      f.Ids[f.Size++] = id;
    }
  }
  if (f.Size > 1 && f.Ids[0] == f.Ids[f.Size - 1])
  {
    --f.Size;
  }
  const std::array<std::int64_t, MaxFaceSize> s = f.Sorted();
  bool repeats = false;
  for (int k = 1; k < f.Size && k < MaxFaceSize; ++k)
  {
    repeats = repeats || s[k] == s[k - 1];
  }
  if (f.Size < 3 || repeats)
  {
    f.Size = 0;
  }
  return f;
}
} // namespace

bool HasRepeatedPoints(const std::int64_t* ids, int n)
{
  if (n == 4)
  {
    // Tetrahedra, the common case of a first frame's pass over every cell: without branches.
    const std::int64_t a = ids[0], b = ids[1], c = ids[2], d = ids[3];
    return ((a == b) | (a == c) | (a == d) | (b == c) | (b == d) | (c == d)) != 0;
  }
  for (int i = 1; i < n; ++i)
  {
    for (int j = 0; j < i; ++j)
    {
      if (ids[i] == ids[j])
      {
        return true;
      }
    }
  }
  return false;
}

int CollapseCell(int shape, const std::int64_t* in, std::int64_t out[MaxCellPoints])
{
  const ShapeFaces* table = GetShapeFaces(shape);
  if (!table)
  {
    return 0;
  }
  const int n = std::min(table->Points, MaxCellPoints);
  if (!HasRepeatedPoints(in, n))
  {
    std::copy(in, in + n, out);
    return shape;
  }
  std::int64_t distinct[MaxCellPoints];
  std::copy(in, in + n, distinct);
  SortFew(distinct, n);
  const int points = static_cast<int>(std::unique(distinct, distinct + n) - distinct);
  if (points < 4)
  {
    return CollapsedFlat;
  }
  Face faces[MaxCellFaces];
  int count = 0;
  for (int f = 0; f < table->Faces; ++f)
  {
    const Face merged = Merge(in, table->Vertex[f], table->Size[f]);
    if (merged.Size == 0)
    {
      continue;
    }
    // Two faces on the same corners enclose nothing between them: both go.
    const auto key = merged.Sorted();
    auto twin = std::find_if(faces, faces + count, [&](const Face& g) { return g.Sorted() == key; });
    if (twin != faces + count)
    {
      *twin = faces[--count];
      continue;
    }
    faces[count++] = merged;
  }
  if (count == 0)
  {
    return CollapsedFlat;
  }
  int triangles = 0, quads = 0, polygons = 0;
  for (int f = 0; f < count; ++f)
  {
    (faces[f].Size == 3 ? triangles : (faces[f].Size == 4 ? quads : polygons)) += 1;
  }
  if (points == 4 && triangles == 4 && quads == 0)
  {
    std::copy(distinct, distinct + 4, out);
    return ShapeTetra;
  }
  if (points == 5 && triangles == 4 && quads == 1)
  {
    const Face& base = *std::find_if(faces, faces + count, [](const Face& g) { return g.Size == 4; });
    const std::int64_t apex =
      *std::find_if(distinct, distinct + 5, [&](std::int64_t id) { return !base.Has(id); });
    for (int f = 0; f < count; ++f)
    {
      if (faces[f].Size == 3 && !faces[f].Has(apex))
      {
        return 0;
      }
    }
    std::copy(base.Ids, base.Ids + 4, out);
    out[4] = apex;
    return ShapePyramid;
  }
  // Prisms: two disjoint n-gons (the ends) joined by n quads; for n = 4 every face is a quad,
  // and the ends are the first one and the one it shares no corner with.
  int sides = 0;
  if (points == 6 && triangles == 2 && quads == 3 && polygons == 0)
  {
    sides = 3;
  }
  else if (points == 8 && triangles == 0 && quads == 6 && polygons == 0)
  {
    sides = 4;
  }
  else if (points == 10 && triangles == 0 && quads == 5 && polygons == 2)
  {
    sides = 5;
  }
  if (sides == 0)
  {
    return 0;
  }
  const Face* ends[2] = { nullptr, nullptr };
  for (int f = 0; f < count && !ends[1]; ++f)
  {
    if (faces[f].Size != sides)
    {
      continue;
    }
    bool disjoint = true;
    for (int k = 0; ends[0] && k < sides; ++k)
    {
      disjoint = disjoint && !faces[f].Has(ends[0]->Ids[k]);
    }
    if (!ends[0])
    {
      ends[0] = &faces[f];
    }
    else if (disjoint)
    {
      ends[1] = &faces[f];
    }
  }
  if (!ends[1])
  {
    return 0; // the ends touch: no prism between them
  }
  // Each corner of one end is joined to its partner in the other by a side quad's edge.
  for (int k = 0; k < sides; ++k)
  {
    const std::int64_t a = ends[0]->Ids[k];
    out[k] = a;
    bool joined = false;
    for (int j = 0; j < sides && !joined; ++j)
    {
      const std::int64_t b = ends[1]->Ids[j];
      for (int f = 0; f < count && !joined; ++f)
      {
        joined = faces[f].Size == 4 && &faces[f] != ends[0] && &faces[f] != ends[1] &&
          faces[f].HasEdge(a, b);
      }
      out[k + sides] = b;
    }
    if (!joined)
    {
      return 0;
    }
  }
  return sides == 3 ? ShapeWedge : (sides == 4 ? ShapeHexahedron : ShapePentagonalPrism);
}

} // namespace meray
