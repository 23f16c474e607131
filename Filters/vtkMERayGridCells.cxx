#include "vtkMERayGridCells.h"

#include "vtkMERayGridAccess.h"
#include "vtkMERayLagrangeCells.h"
#include "vtkMERayVolumeMapper.h"

#include "CellOrder.h"
#include "CellShapes.h"
#include "CollapsedCells.h"
#include "ExactPredicates.h"
#include "Parallel.h"
#include "Polyhedra.h"
#include "QuadraticCells.h"
#include "UnstructuredMesh.h"

#include "vtkCell.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkCellTypes.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkGenericCell.h"
#include "vtkObject.h"
#include "vtkSetGet.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkPoints.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

namespace
{
// The sign of the volume of a cell of `shape` with point ids `ids` at `xyz` (exact; 0: flat):
// its surface, split as the renderer splits it, encloses it.
int ShapeVolumeSign(int shape, const std::int64_t* ids, const double (*xyz)[3])
{
  if (shape == meray::ShapeTetra)
  {
    return meray::Orient3DSign(xyz[0], xyz[1], xyz[2], xyz[3]);
  }
  const meray::ShapeFaces& faces = *meray::GetShapeFaces(shape);
  meray::CellTriangle triangles[meray::MaxCellTriangles];
  const int count = meray::GetCellTriangles(faces, ids, triangles);
  const double* corners[3 * meray::MaxCellTriangles];
  for (int t = 0; t < count; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      corners[3 * t + k] = xyz[triangles[t].V[k]];
    }
  }
  double volume;
  return meray::SurfaceVolumeSign(xyz[0], corners, count, volume);
}

bool IsRendered(int type)
{
  return type >= VTK_TETRA && type <= VTK_HEXAGONAL_PRISM;
}


// Whether `offsets` (n + 1 of them) run from 0 to `size` without decreasing: what every read of
// a cell's points (vtkCellArray::GetCellAtId, the core's mesh) trusts. A grid built by hand or
// edited in place may hold anything there.
template <typename T>
bool OffsetsAreOrdered(const T* offsets, vtkIdType n, vtkIdType size, std::string& error)
{
  std::ostringstream msg;
  if (offsets[0] != 0)
  {
    msg << "the input grid's cell array is damaged: the first cell offset is " << offsets[0]
        << ", not 0";
  }
  vtkIdType backwards = n;
  for (vtkIdType c = 0; c < n; ++c)
  {
    if (offsets[c + 1] < offsets[c])
    {
      backwards = c;
      break;
    }
  }
  if (msg.tellp() == 0 && backwards < n)
  {
    msg << "the input grid's cell array is damaged: cell " << backwards << " ends at offset "
        << offsets[backwards + 1] << ", before it starts (" << offsets[backwards] << ")";
  }
  if (msg.tellp() == 0 && offsets[n] != size)
  {
    msg << "the input grid's cell array is damaged: its cells end at offset " << offsets[n]
        << " but it holds " << size << " point ids";
  }
  error = msg.str();
  return error.empty();
}

bool CellArrayIsOrdered(vtkCellArray* cells, vtkIdType nCells, std::string& error)
{
  vtkDataArray* offsets = cells->GetOffsetsArray();
  if (!offsets || offsets->GetNumberOfValues() != nCells + 1)
  {
    std::ostringstream msg;
    msg << "the input grid's cell array is damaged: " << (offsets ? offsets->GetNumberOfValues() : 0)
        << " cell offsets for " << nCells << " cells (expected " << nCells + 1 << ")";
    error = msg.str();
    return false;
  }
  const vtkIdType size = cells->GetConnectivityArray()->GetNumberOfValues();
  if (const vtkTypeInt64* o64 = vtkMERayGridAccess::Offsets64(cells))
  {
    return OffsetsAreOrdered(o64, nCells, size, error);
  }
  if (const vtkTypeInt32* o32 = vtkMERayGridAccess::Offsets32(cells))
  {
    return OffsetsAreOrdered(o32, nCells, size, error);
  }
  // Another storage (implicit offsets of cells of one size, VTK >= 9.6): read value by value.
  std::vector<vtkTypeInt64> values(static_cast<std::size_t>(nCells) + 1);
  for (vtkIdType c = 0; c <= nCells; ++c)
  {
    values[c] = static_cast<vtkTypeInt64>(offsets->GetComponent(c, 0));
  }
  return OffsetsAreOrdered(values.data(), nCells, size, error);
}

// Counts the vertices, lines and 2D cells (left out) and the quadratic cells (cut into linear
// pieces, per type in `subdivided`, their pieces in `pieces`); false, with `error`, at the first
// cell of another type that is not rendered, or a quadratic cell with the wrong number of
// nodes. Kinds come from the type id: VTK has no cell object for some types, and a grid may
// hold any byte as a type.
bool CountCells(vtkUnstructuredGrid* input, const std::uint8_t* typeCodes, vtkIdType& skipped,
  vtkIdType (&subdivided)[256], vtkIdType& pieces, vtkMERayLagrangeCells& lagrange,
  std::string& error)
{
  vtkDataArray* degrees = input->GetCellData()->GetHigherOrderDegrees();
  skipped = pieces = 0;
  std::fill(subdivided, subdivided + 256, 0);
  vtkCellArray* cells = input->GetCells();
  for (vtkIdType c = 0; c < input->GetNumberOfCells(); ++c)
  {
    const int type = typeCodes[c];
    if (IsRendered(type))
    {
      continue;
    }
    if (type == VTK_POLYHEDRON)
    {
      ++subdivided[type]; // into tetrahedra, as many as its faces' fans make (CopyCells)
      continue;
    }
    if (vtkMERayLagrangeCells::IsLagrange(type))
    {
      std::string why;
      const auto* lattice = lagrange.GetPieces(type, cells->GetCellSize(c), degrees, c, why);
      if (!lattice)
      {
        std::ostringstream msg;
        msg << "cell " << c << " (a " << vtkMERayGridAccess::CellClassName(type) << ") " << why;
        error = msg.str();
        return false;
      }
      ++subdivided[type];
      pieces += static_cast<vtkIdType>(lattice->size());
      continue;
    }
    int count, nodes;
    if (meray::GetLinearPieces(type, count, nodes))
    {
      if (cells->GetCellSize(c) != nodes)
      {
        std::ostringstream msg;
        msg << "cell " << c << " (a " << vtkMERayGridAccess::CellClassName(type) << ") has "
            << cells->GetCellSize(c) << " points instead of " << nodes;
        error = msg.str();
        return false;
      }
      ++subdivided[type];
      pieces += count;
      continue;
    }
    const int dimension = vtkMERayVolumeMapper::GetCellTypeDimension(type);
    if (dimension >= 0 && dimension < 3)
    {
      ++skipped;
      continue;
    }
    std::ostringstream msg;
    if (dimension < 0)
    {
      msg << "cell " << c << " has cell type " << type
          << ", which is no VTK cell type: the grid is damaged";
      error = msg.str();
      return false;
    }
    msg << "cell " << c << " is a " << vtkMERayGridAccess::CellClassName(type)
        << " (VTK cell type " << type
        << "); meray renders linear 3D cells (tetrahedra, hexahedra, voxels, wedges, "
        << "pyramids, pentagonal and hexagonal prisms), polyhedra, and the quadratic ones of "
        << "10, 12, 13, 15, 18, 20 and 27 nodes: "
        << "tessellate the grid first (vtkTessellatorFilter or vtkDataSetTriangleFilter)";
    error = msg.str();
    return false;
  }
  return true;
}

// Counts the linear cells with repeated points: `collapsed` are another cell (a hexahedron
// that is a wedge, a wedge that is a tetrahedron, ...), `flat` have no volume and are left
// out; false, with `error`, at the first that is neither.
bool CountCollapsedCells(vtkCellArray* cells, const std::uint8_t* typeCodes, vtkIdType nCells,
  int threads, vtkIdType& collapsed, vtkIdType& flat, std::string& error)
{
  collapsed = flat = 0;
  // In place where the ids are 64-bit, else through the cell array. The first frame of a large
  // mesh pays for this pass: with 64-bit ids it first looks, on every thread, whether any cell
  // repeats a point at all (almost no mesh has one), and only then walks the cells one by one.
  const vtkTypeInt64* connectivity = vtkMERayGridAccess::Connectivity64(cells);
  const vtkTypeInt64* offsets = vtkMERayGridAccess::Offsets64(cells);
  if (connectivity && offsets)
  {
    std::vector<char> found(static_cast<std::size_t>(meray::ResolveThreadCount(threads)), 0);
    meray::ParallelForBlocks(nCells, static_cast<int>(found.size()),
      [&](std::int64_t begin, std::int64_t end, int t)
      {
        bool any = false;
        for (std::int64_t c = begin; c < end; ++c)
        {
          const vtkIdType npts = offsets[c + 1] - offsets[c];
          any |= IsRendered(typeCodes[c]) && npts <= meray::MaxCellPoints &&
            meray::HasRepeatedPoints(
              reinterpret_cast<const std::int64_t*>(connectivity + offsets[c]), static_cast<int>(npts));
        }
        found[t] = any;
      });
    if (std::find(found.begin(), found.end(), 1) == found.end())
    {
      return true;
    }
  }
  for (vtkIdType c = 0; c < nCells; ++c)
  {
    if (!IsRendered(typeCodes[c]))
    {
      continue;
    }
    std::int64_t ids[meray::MaxCellPoints], out[meray::MaxCellPoints];
    vtkIdType npts;
    if (connectivity && offsets)
    {
      npts = offsets[c + 1] - offsets[c];
      std::copy(connectivity + offsets[c],
        connectivity + offsets[c] + std::min<vtkIdType>(npts, meray::MaxCellPoints), ids);
    }
    else
    {
      const vtkIdType* pts;
      cells->GetCellAtId(c, npts, pts);
      std::copy(pts, pts + std::min<vtkIdType>(npts, meray::MaxCellPoints), ids);
    }
    const int n = static_cast<int>(std::min<vtkIdType>(npts, meray::MaxCellPoints));
    if (npts != meray::GetShapeFaces(typeCodes[c])->Points || !meray::HasRepeatedPoints(ids, n))
    {
      continue; // a wrong point count is the topology build's to report
    }
    const int shape = meray::CollapseCell(typeCodes[c], ids, out);
    if (shape == 0)
    {
      std::ostringstream msg;
      msg << "cell " << c << " is a " << vtkMERayGridAccess::CellClassName(typeCodes[c])
          << " whose repeated points make none of the linear cells: tetrahedralise the grid "
             "first (vtkDataSetTriangleFilter)";
      error = msg.str();
      return false;
    }
    (shape == meray::CollapsedFlat ? flat : collapsed) += 1;
  }
  return true;
}
} // namespace

//------------------------------------------------------------------------------
bool vtkMERayGridCells::ReadFrom(vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh)
{
  // Polyhedra are split by their face streams, higher-order cells by their degrees: arrays
  // the topology's fingerprints do not cover.
  if (std::accumulate(this->Subdivided + VTK_POLYHEDRON, this->Subdivided + 256, vtkIdType(0)) > 0)
  {
    return false;
  }
  vtkCellArray* cells = input->GetCells();
  const std::uint8_t* typeCodes = vtkMERayGridAccess::CellTypeCodes(input, this->TypeCodes);
  const vtkTypeInt64* connectivity64 = cells ? vtkMERayGridAccess::Connectivity64(cells) : nullptr;
  const vtkTypeInt64* offsets64 = cells ? vtkMERayGridAccess::Offsets64(cells) : nullptr;
  if (!typeCodes || (!this->CopiedCells && (!connectivity64 || !offsets64)))
  {
    return false;
  }
  this->Types = typeCodes;
  if (this->CopiedCells)
  {
    this->SetCopies(mesh);
  }
  else
  {
    mesh.SetCells(reinterpret_cast<const std::int64_t*>(connectivity64),
      reinterpret_cast<const std::int64_t*>(offsets64), typeCodes, input->GetNumberOfCells());
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkMERayGridCells::Convert(vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh,
  vtkObject* reporter, int threads, int cellOrder)
{
  this->Error.clear();
  this->Reordered = this->Permuted = false;
  this->CellSpread = 0.0;
  const vtkIdType nCells = input->GetNumberOfCells();
  vtkCellArray* cells = input->GetCells();
  vtkDataArray* types = vtkMERayGridAccess::CellTypes(input);
  this->ReleaseCopies();
  if (!cells || !types || types->GetNumberOfTuples() != nCells)
  {
    return this->Fail("the input grid has no cell array or no cell types");
  }
  if (!CellArrayIsOrdered(cells, nCells, this->Error))
  {
    return false;
  }
  const std::uint8_t* typeCodes = vtkMERayGridAccess::CellTypeCodes(input, this->TypeCodes);
  this->Types = typeCodes;
  vtkIdType skipped = 0, pieces = 0;
  if (!CountCells(
        input, typeCodes, skipped, this->Subdivided, pieces, this->Lagrange, this->Error))
  {
    return false;
  }
  const vtkIdType subdivided =
    std::accumulate(this->Subdivided, this->Subdivided + 256, vtkIdType(0));
  if (skipped == nCells)
  {
    return this->Fail("the input grid has no 3D cells (only vertices, lines or 2D cells)");
  }
  if (skipped > 0)
  {
    vtkWarningWithObjectMacro(
      reporter, << skipped << " of " << nCells
                << " cells are vertices, lines or 2D cells; they are not rendered");
  }
  vtkIdType collapsed = 0, flat = 0;
  if (!CountCollapsedCells(cells, typeCodes, nCells, threads, collapsed, flat, this->Error))
  {
    return false;
  }
  if (collapsed > 0)
  {
    vtkWarningWithObjectMacro(reporter,
      << collapsed << " cells with repeated points are rendered as the cells they collapse to "
      << "(hexahedra as wedges or pyramids, wedges as pyramids or tetrahedra, ...)");
  }
  if (flat > 0)
  {
    vtkWarningWithObjectMacro(reporter,
      << flat << " cells with repeated points have no volume (fewer than 4 distinct points, or "
      << "faces that close on each other); they are left out");
  }
  static_assert(sizeof(vtkTypeInt64) == sizeof(std::int64_t), "64-bit ids");
  const bool copyShapes = skipped > 0 || collapsed > 0 || flat > 0 || subdivided > 0;
  const vtkTypeInt64* connectivity64 = vtkMERayGridAccess::Connectivity64(cells);
  const vtkTypeInt64* offsets64 = vtkMERayGridAccess::Offsets64(cells);
  this->CopiedShapes = copyShapes;
  this->CopiedCells = copyShapes || !connectivity64 || !offsets64;
  if (!this->CopiedCells)
  {
    mesh.SetCells(reinterpret_cast<const std::int64_t*>(connectivity64),
      reinterpret_cast<const std::int64_t*>(offsets64), typeCodes, nCells);
  }
  else
  {
    const vtkIdType estimate = nCells - skipped - flat - subdivided + pieces;
    vtkIdType collapsedPieces = 0, flatPieces = 0;
    if (!this->CopyCells(input, estimate, collapsed + flat > 0, copyShapes, collapsedPieces,
          flatPieces))
    {
      return false;
    }
    if (collapsedPieces + flatPieces > 0)
    {
      vtkWarningWithObjectMacro(reporter,
        << "quadratic cells with repeated nodes: " << collapsedPieces
        << " of their linear pieces are rendered as the cells they collapse to, " << flatPieces
        << " have no volume and are left out");
    }
    const auto rendered = static_cast<vtkIdType>(this->Offsets.size()) - 1;
    mesh.SetCells(this->Connectivity.data(), this->Offsets.data(),
      copyShapes ? this->Shapes.data() : typeCodes, rendered);
  }
  this->InputPoints = input->GetNumberOfPoints();
  mesh.SetNumberOfPoints(this->InputPoints + this->GetNumberOfCentres());
  this->OrderCells(input, mesh, cellOrder, threads);
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::OrderCells(
  vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh, int cellOrder, int threads)
{
  vtkPoints* points = input->GetPoints();
  const vtkIdType nPoints = input->GetNumberOfPoints();
  const std::int64_t rendered = mesh.GetNumberOfCells();
  // Polyhedra's centres are points of no input array: their cells keep the input's order.
  // Past the topology's limit of cells the build refuses the mesh: no copy to make first.
  if (cellOrder == vtkMERayVolumeMapper::CELL_ORDER_INPUT || !points || rendered < 2 ||
    rendered > std::numeric_limits<std::int32_t>::max() || this->GetNumberOfCentres() > 0)
  {
    return;
  }
  auto* f = vtkFloatArray::FastDownCast(points->GetData());
  auto* d = vtkDoubleArray::FastDownCast(points->GetData());
  if (!f && !d)
  {
    return;
  }
  const std::int64_t* connectivity = mesh.GetConnectivity();
  const std::int64_t* offsets = mesh.GetOffsets(); // null: tetrahedra
  auto base = [&](std::int64_t c) { return offsets ? offsets[c] : 4 * c; };
  // The pieces of one input cell (quadratic, Lagrange) stay together and in their order, as
  // CountFoldedCells reads them: the curve orders input cells, each at all its pieces' points.
  std::vector<std::int64_t> groupStart, groupOffsets;
  if (!this->CellIds.empty())
  {
    for (std::int64_t c = 0; c < rendered; ++c)
    {
      if (c == 0 || this->CellIds[c] != this->CellIds[c - 1])
      {
        groupStart.push_back(c);
        groupOffsets.push_back(base(c));
      }
    }
    groupStart.push_back(rendered);
    groupOffsets.push_back(base(rendered));
  }
  const bool grouped = !groupStart.empty();
  const std::int64_t groups = grouped ? static_cast<std::int64_t>(groupStart.size()) - 1 : rendered;
  const meray::CellList list{ connectivity, grouped ? groupOffsets.data() : offsets, 4, groups };
  this->CellSpread = f ? meray::ConsecutiveCellSpread(list, f->GetPointer(0), nPoints)
                       : meray::ConsecutiveCellSpread(list, d->GetPointer(0), nPoints);
  if (cellOrder == vtkMERayVolumeMapper::CELL_ORDER_AUTO &&
    !(this->CellSpread > meray::ScatteredCellSpread))
  {
    return;
  }
  std::vector<std::int64_t> order = f
    ? meray::MortonCellOrder(list, f->GetPointer(0), nPoints, threads)
    : meray::MortonCellOrder(list, d->GetPointer(0), nPoints, threads);
  if (grouped)
  {
    std::vector<std::int64_t> pieces;
    pieces.reserve(static_cast<std::size_t>(rendered));
    for (std::int64_t g : order)
    {
      for (std::int64_t c = groupStart[g]; c < groupStart[g + 1]; ++c)
      {
        pieces.push_back(c);
      }
    }
    order = std::move(pieces);
  }
  this->CopyInOrder(mesh, order, threads);
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::CopyInOrder(
  meray::UnstructuredMesh& mesh, const std::vector<std::int64_t>& order, int threads)
{
  const std::int64_t rendered = mesh.GetNumberOfCells();
  const std::int64_t* connectivity = mesh.GetConnectivity();
  const std::int64_t* offsets = mesh.GetOffsets(); // null: tetrahedra
  const std::uint8_t* shapes = mesh.GetShapes();
  auto base = [&](std::int64_t c) { return offsets ? offsets[c] : 4 * c; };
  // Tetrahedra only (the common case) need neither offsets nor shapes: 9 bytes a cell less.
  // Four ids each too: a "tetrahedron" of another count (which the topology's checks refuse)
  // keeps its offsets, not to be copied into four slots.
  bool tetrahedra = !shapes ||
    std::all_of(shapes, shapes + rendered, [](std::uint8_t s) { return s == meray::ShapeTetra; });
  for (std::int64_t c = 0; tetrahedra && offsets && c < rendered; ++c)
  {
    tetrahedra = offsets[c + 1] - offsets[c] == 4;
  }
  std::vector<std::int64_t> newOffsets;
  if (!tetrahedra)
  {
    newOffsets.resize(static_cast<std::size_t>(rendered) + 1);
    newOffsets[0] = 0;
    for (std::int64_t r = 0; r < rendered; ++r)
    {
      const std::int64_t c = order[r];
      newOffsets[r + 1] = newOffsets[r] + base(c + 1) - base(c);
    }
  }
  std::vector<std::int64_t> newConnectivity(
    static_cast<std::size_t>(tetrahedra ? 4 * rendered : newOffsets[rendered]));
  std::vector<std::uint8_t> newShapes(tetrahedra ? 0 : static_cast<std::size_t>(rendered));
  std::vector<vtkIdType> newIds(static_cast<std::size_t>(rendered));
  meray::ParallelForBlocks(rendered, meray::ResolveThreadCount(threads),
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t r = begin; r < end; ++r)
      {
        const std::int64_t c = order[r];
        std::copy(connectivity + base(c), connectivity + base(c + 1),
          newConnectivity.begin() + (tetrahedra ? 4 * r : newOffsets[r]));
        if (!tetrahedra)
        {
          newShapes[r] = shapes[c];
        }
        newIds[r] = this->CellIds.empty() ? c : this->CellIds[c];
      }
    });
  this->Permuted = this->CellIds.empty();
  this->Connectivity = std::move(newConnectivity);
  this->Offsets = std::move(newOffsets);
  this->Shapes = std::move(newShapes);
  this->CellIds = std::move(newIds);
  this->CopiedCells = this->CopiedShapes = true;
  this->Reordered = true;
  this->SetCopies(mesh);
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::SetCopies(meray::UnstructuredMesh& mesh) const
{
  if (this->Offsets.empty()) // reordered tetrahedra (OrderCells)
  {
    mesh.SetCells(
      this->Connectivity.data(), static_cast<std::int64_t>(this->Connectivity.size() / 4));
    return;
  }
  mesh.SetCells(this->Connectivity.data(), this->Offsets.data(),
    this->CopiedShapes ? this->Shapes.data() : this->Types,
    static_cast<std::int64_t>(this->Offsets.size()) - 1);
}

//------------------------------------------------------------------------------
double vtkMERayGridCells::GetCentreValue(vtkDataArray* values, vtkIdType k) const
{
  const std::int64_t* ids = this->CentreIds.data() + this->CentreOffsets[k];
  return meray::PolyhedronMean(ids,
    static_cast<std::size_t>(this->CentreOffsets[k + 1] - this->CentreOffsets[k]),
    [&](std::int64_t id) { return values->GetComponent(id, 0); });
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::GetCentre(vtkDataArray* points, vtkIdType k, double xyz[3]) const
{
  const std::int64_t* ids = this->CentreIds.data() + this->CentreOffsets[k];
  const auto n = static_cast<std::size_t>(this->CentreOffsets[k + 1] - this->CentreOffsets[k]);
  for (int a = 0; a < 3; ++a)
  {
    xyz[a] =
      meray::PolyhedronMean(ids, n, [&](std::int64_t id) { return points->GetComponent(id, a); });
  }
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::GetPoint(vtkDataArray* points, vtkIdType id, double xyz[3]) const
{
  if (id < this->InputPoints)
  {
    points->GetTuple(id, xyz);
  }
  else
  {
    this->GetCentre(points, id - this->InputPoints, xyz);
  }
}

//------------------------------------------------------------------------------
bool vtkMERayGridCells::CopyCells(vtkUnstructuredGrid* input, vtkIdType rendered, bool collapse,
  bool copyShapes, vtkIdType& collapsedPieces, vtkIdType& flatPieces)
{
  const vtkIdType nCells = input->GetNumberOfCells();
  const bool mapped = rendered != nCells ||
    std::any_of(this->Subdivided, this->Subdivided + 256, [](vtkIdType n) { return n > 0; });
  vtkCellArray* cells = input->GetCells();
  const std::uint8_t* typeCodes = this->Types;
  this->Offsets.reserve(rendered + 1);
  this->Offsets.push_back(0);
  if (copyShapes)
  {
    this->Shapes.reserve(rendered);
  }
  if (mapped)
  {
    this->CellIds.reserve(rendered);
  }
  std::vector<std::int64_t> tets;
  auto add = [&](const auto* ids, vtkIdType n, int shape, vtkIdType c)
  {
    this->Connectivity.insert(this->Connectivity.end(), ids, ids + n);
    this->Offsets.push_back(static_cast<std::int64_t>(this->Connectivity.size()));
    if (copyShapes)
    {
      this->Shapes.push_back(static_cast<std::uint8_t>(shape));
    }
    if (mapped)
    {
      this->CellIds.push_back(c);
    }
  };
  // One linear piece of a cut cell (corners `nodes` into the cell's points `pts`): as it is,
  // or, where its nodes repeat (FEA codes export wedges and tetrahedra as degenerate cells),
  // as what it collapses to, or nothing.
  auto addPiece = [&](int shape, const auto* nodes, const vtkIdType* pts, int type, vtkIdType c)
  {
    std::int64_t ids[meray::MaxCellPoints], out[meray::MaxCellPoints];
    const int n = meray::GetShapeFaces(shape)->Points;
    for (int k = 0; k < n; ++k)
    {
      ids[k] = pts[nodes[k]];
    }
    if (!meray::HasRepeatedPoints(ids, n))
    {
      add(ids, n, shape, c);
      return true;
    }
    shape = meray::CollapseCell(shape, ids, out);
    if (shape == 0)
    {
      std::ostringstream msg;
      msg << "cell " << c << " is a " << vtkMERayGridAccess::CellClassName(type)
          << " whose repeated nodes make a piece that is none of the linear cells: "
             "tessellate the grid first (vtkTessellatorFilter)";
      this->Error = msg.str();
      return false;
    }
    if (shape == meray::CollapsedFlat)
    {
      ++flatPieces;
      return true;
    }
    ++collapsedPieces;
    add(out, meray::GetShapeFaces(shape)->Points, shape, c);
    return true;
  };
  for (vtkIdType c = 0; c < nCells; ++c)
  {
    int type = typeCodes[c];
    vtkIdType npts;
    const vtkIdType* pts;
    int count, nodes;
    if (vtkMERayLagrangeCells::IsLagrange(type))
    {
      std::string why;
      cells->GetCellAtId(c, npts, pts);
      const auto* lattice = this->Lagrange.GetPieces(
        type, npts, input->GetCellData()->GetHigherOrderDegrees(), c, why);
      for (const vtkMERayLagrangeCells::Piece& piece : *lattice) // checked by CountCells
      {
        if (!addPiece(piece.Shape, piece.Nodes.data(), pts, type, c))
        {
          return false;
        }
      }
      continue;
    }
    if (type == VTK_POLYHEDRON)
    {
      if (!this->AddPolyhedron(input, c, tets))
      {
        return false;
      }
      for (std::size_t k = 0; k < tets.size(); k += 4)
      {
        add(tets.data() + k, 4, meray::ShapeTetra, c);
      }
      continue;
    }
    if (const meray::LinearPiece* pieces = meray::GetLinearPieces(type, count, nodes))
    {
      cells->GetCellAtId(c, npts, pts);
      for (int p = 0; p < count; ++p)
      {
        if (!addPiece(pieces[p].Shape, pieces[p].Nodes, pts, type, c))
        {
          return false;
        }
      }
      continue;
    }
    if (!IsRendered(type))
    {
      continue;
    }
    cells->GetCellAtId(c, npts, pts);
    if (collapse && npts == meray::GetShapeFaces(type)->Points)
    {
      std::int64_t ids[meray::MaxCellPoints], out[meray::MaxCellPoints];
      std::copy(pts, pts + npts, ids);
      if (meray::HasRepeatedPoints(ids, static_cast<int>(npts)))
      {
        type = meray::CollapseCell(type, ids, out);
        if (type != meray::CollapsedFlat)
        {
          add(out, meray::GetShapeFaces(type)->Points, type, c);
        }
        continue;
      }
    }
    add(pts, npts, type, c);
  }
  this->Connectivity.shrink_to_fit();
  return true;
}

//------------------------------------------------------------------------------
bool vtkMERayGridCells::AddPolyhedron(
  vtkUnstructuredGrid* input, vtkIdType c, std::vector<std::int64_t>& tets)
{
  tets.clear();
  vtkNew<vtkIdList> stream;
  input->GetFaceStream(c, stream);
  const vtkIdType size = stream->GetNumberOfIds(), nPoints = input->GetNumberOfPoints();
  std::vector<std::vector<std::int64_t>> faces;
  std::string why;
  vtkIdType k = 1;
  if (size == 0)
  {
    why = "the grid has no faces for it (a polyhedron is stored with its face stream)";
  }
  for (vtkIdType f = 0; why.empty() && f < stream->GetId(0); ++f)
  {
    const vtkIdType n = k < size ? stream->GetId(k) : -1;
    if (n < 0 || k + 1 + n > size)
    {
      why = "its face stream is shorter than it says";
      break;
    }
    faces.emplace_back();
    for (vtkIdType i = 0; i < n; ++i)
    {
      const vtkIdType id = stream->GetId(k + 1 + i);
      if (id < 0 || id >= nPoints)
      {
        std::ostringstream msg;
        msg << "a face refers to point " << id << ", outside [0, " << nPoints << ")";
        why = msg.str();
        break;
      }
      faces.back().push_back(id);
    }
    k += 1 + n;
  }
  vtkPoints* points = input->GetPoints();
  std::vector<std::int64_t> centre;
  if (why.empty() &&
    meray::DecomposePolyhedron(
      faces, [&](std::int64_t id, double* xyz) { points->GetPoint(id, xyz); }, tets, centre, why))
  {
    if (!centre.empty())
    {
      const std::int64_t id = nPoints + this->GetNumberOfCentres();
      std::replace(tets.begin(), tets.end(), meray::PolyhedronCentre, id);
      this->CentreIds.insert(this->CentreIds.end(), centre.begin(), centre.end());
      this->CentreOffsets.push_back(static_cast<std::int64_t>(this->CentreIds.size()));
    }
    return true;
  }
  std::ostringstream msg;
  msg << "cell " << c << " is a polyhedron meray cannot split into tetrahedra of its vertices: "
      << why;
  this->Error = msg.str();
  return false;
}

//------------------------------------------------------------------------------
vtkIdType vtkMERayGridCells::CountTangledCells(
  const meray::UnstructuredMesh& mesh, vtkDataArray* points)
{
  const std::int64_t* counts = mesh.GetShapeCounts();
  if (counts[meray::ShapeHexahedron - meray::ShapeTetra] +
      counts[meray::ShapeVoxel - meray::ShapeTetra] ==
    0)
  {
    return 0;
  }
  auto orient = [](const double* a, const double* b, const double* c, const double* d)
  { return meray::Orient3DSign(a, b, c, d); };
  vtkIdType tangled = 0;
  for (std::int64_t c = 0; c < mesh.GetNumberOfCells(); ++c)
  {
    const int shape = mesh.GetCellShape(c);
    if (shape != meray::ShapeHexahedron && shape != meray::ShapeVoxel)
    {
      continue;
    }
    const std::int64_t* ids = mesh.GetCellPoints(c);
    double xyz[8][3];
    const double* corners[8];
    for (int k = 0; k < 8; ++k)
    {
      points->GetTuple(ids[k], xyz[k]);
      corners[k] = xyz[k];
    }
    tangled += meray::IsTangledCell(shape, corners, orient) ? 1 : 0;
  }
  return tangled;
}

//------------------------------------------------------------------------------
int vtkMERayGridCells::VolumeSign(
  const meray::UnstructuredMesh& mesh, std::int64_t c, vtkDataArray* points) const
{
  const int shape = mesh.GetCellShape(c);
  const meray::ShapeFaces& faces = *meray::GetShapeFaces(shape);
  const std::int64_t* ids = mesh.GetCellPoints(c);
  double xyz[meray::MaxCellPoints][3];
  for (int k = 0; k < faces.Points; ++k)
  {
    this->GetPoint(points, ids[k], xyz[k]);
  }
  return ShapeVolumeSign(shape, ids, xyz);
}

//------------------------------------------------------------------------------
bool vtkMERayGridCells::AllCellsFlat(
  const meray::UnstructuredMesh& mesh, vtkDataArray* points) const
{
  for (std::int64_t c = 0; c < mesh.GetNumberOfCells(); ++c)
  {
    if (this->VolumeSign(mesh, c, points) != 0)
    {
      return false;
    }
  }
  return mesh.GetNumberOfCells() > 0;
}

//------------------------------------------------------------------------------
vtkIdType vtkMERayGridCells::CountFoldedCells(
  const meray::UnstructuredMesh& mesh, vtkDataArray* points) const
{
  if (std::none_of(this->Subdivided, this->Subdivided + 256, [](vtkIdType n) { return n > 0; }))
  {
    return 0;
  }
  // A piece's orientation in its cell's parametric shape (VTK's parametric node coordinates),
  // per quadratic type and piece: pieces are listed in any orientation, so a cell folds where
  // a piece's sign in the mesh differs from its sign there. Polyhedra's cones all have their
  // polyhedron's orientation (Polyhedra.h): there, a sign that differs from the others.
  std::map<int, std::vector<int>> reference;
  auto referenceSigns = [&](int type) -> const std::vector<int>&
  {
    auto found = reference.find(type);
    if (found != reference.end())
    {
      return found->second;
    }
    std::vector<int>& signs = reference[type];
    int count, nodes;
    const meray::LinearPiece* pieces = meray::GetLinearPieces(type, count, nodes);
    vtkSmartPointer<vtkCell> cell = vtkSmartPointer<vtkCell>::Take(
      vtkGenericCell::InstantiateCell(type));
    const double* pcoords = cell ? cell->GetParametricCoords() : nullptr;
    for (int p = 0; pieces && pcoords && p < count; ++p)
    {
      const int shape = pieces[p].Shape;
      const meray::ShapeFaces& faces = *meray::GetShapeFaces(shape);
      double xyz[meray::MaxCellPoints][3];
      std::int64_t local[meray::MaxCellPoints];
      for (int k = 0; k < faces.Points; ++k)
      {
        std::copy(pcoords + 3 * pieces[p].Nodes[k], pcoords + 3 * pieces[p].Nodes[k] + 3, xyz[k]);
        local[k] = pieces[p].Nodes[k];
      }
      signs.push_back(ShapeVolumeSign(shape, local, xyz));
    }
    return signs;
  };
  // The pieces of one input cell are consecutive (CopyCells).
  vtkIdType folded = 0;
  const std::int64_t n = mesh.GetNumberOfCells();
  for (std::int64_t c = 0; c < n;)
  {
    const vtkIdType input = this->CellIds[c];
    const int type = this->Types[input];
    // Polyhedra's cones and Lagrange cells' lattice pieces all have their cell's orientation.
    const std::vector<int>* signs =
      type == VTK_POLYHEDRON || vtkMERayLagrangeCells::IsLagrange(type) ? nullptr
                                                                        : &referenceSigns(type);
    int count = 0, nodes = 0;
    const meray::LinearPiece* pieces = meray::GetLinearPieces(type, count, nodes);
    std::int64_t end = c;
    while (end < n && this->CellIds[end] == input)
    {
      ++end;
    }
    // A cell with collapsed pieces (repeated nodes) has them in other shapes and orders: only
    // its own pieces, as the table lists them, are compared with the table.
    bool comparable = !signs || (end - c == count && signs->size() == std::size_t(count));
    for (std::int64_t k = c; comparable && signs && k < end; ++k)
    {
      comparable = mesh.GetCellShape(k) == pieces[k - c].Shape;
    }
    bool positive = false, negative = false;
    for (std::int64_t k = c; comparable && k < end; ++k)
    {
      const int sign = this->VolumeSign(mesh, k, points) * (signs ? (*signs)[k - c] : 1);
      positive = positive || sign > 0;
      negative = negative || sign < 0;
    }
    folded += positive && negative ? 1 : 0;
    c = end;
  }
  return folded;
}

//------------------------------------------------------------------------------
std::size_t vtkMERayGridCells::GetCopiedBytes() const
{
  return this->Connectivity.capacity() * sizeof(std::int64_t) +
    this->Offsets.capacity() * sizeof(std::int64_t) + this->Shapes.capacity() +
    this->CellIds.capacity() * sizeof(vtkIdType) + this->GetCentreBytes();
}

//------------------------------------------------------------------------------
std::size_t vtkMERayGridCells::GetCentreBytes() const
{
  // The offsets' leading 0 is there with no centre too: no copy of the input's.
  if (this->CentreIds.capacity() == 0)
  {
    return 0;
  }
  return (this->CentreOffsets.capacity() + this->CentreIds.capacity()) * sizeof(std::int64_t);
}

//------------------------------------------------------------------------------
bool vtkMERayGridCells::Fail(const std::string& message)
{
  this->Error = message;
  return false;
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::ReleaseCopies()
{
  this->CentreOffsets.assign(1, 0);
  this->CentreOffsets.shrink_to_fit();
  this->CentreIds.clear();
  this->CentreIds.shrink_to_fit();
  this->Connectivity.clear();
  this->Connectivity.shrink_to_fit();
  this->Offsets.clear();
  this->Offsets.shrink_to_fit();
  this->Shapes.clear();
  this->Shapes.shrink_to_fit();
  this->CellIds.clear();
  this->CellIds.shrink_to_fit();
}
