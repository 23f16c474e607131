#include "vtkMERayGridCells.h"

#include "vtkMERayVolumeMapper.h"

#include "CellShapes.h"
#include "ExactPredicates.h"
#include "UnstructuredMesh.h"

#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkCellTypes.h"
#include "vtkDataArray.h"
#include "vtkObject.h"
#include "vtkSetGet.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <sstream>

namespace
{
bool IsRendered(int type)
{
  return type >= VTK_TETRA && type <= VTK_PYRAMID;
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
  for (vtkIdType c = 0; c < n && msg.tellp() == 0; ++c)
  {
    if (offsets[c + 1] < offsets[c])
    {
      msg << "the input grid's cell array is damaged: cell " << c << " ends at offset "
          << offsets[c + 1] << ", before it starts (" << offsets[c] << ")";
    }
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
  if (cells->IsStorage64Bit())
  {
    return OffsetsAreOrdered(cells->GetOffsetsArray64()->GetPointer(0), nCells, size, error);
  }
  return OffsetsAreOrdered(cells->GetOffsetsArray32()->GetPointer(0), nCells, size, error);
}

// Counts the vertices, lines and 2D cells (left out); false, with `error`, at the first cell of
// another type that is not rendered. Kinds come from the type id: VTK has no cell object for
// some types, and a grid may hold any byte as a type.
bool CountLowerDimensionalCells(
  vtkUnstructuredGrid* input, const std::uint8_t* typeCodes, vtkIdType& skipped, std::string& error)
{
  skipped = 0;
  for (vtkIdType c = 0; c < input->GetNumberOfCells(); ++c)
  {
    const int type = typeCodes[c];
    if (IsRendered(type))
    {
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
    msg
      << "cell " << c << " is a " << vtkCellTypes::GetClassNameFromTypeId(type)
      << " (VTK cell type " << type
      << "); meray renders linear 3D cells (tetrahedra, hexahedra, voxels, wedges, "
      << "pyramids): tessellate the grid first (vtkTessellatorFilter or vtkDataSetTriangleFilter)";
    error = msg.str();
    return false;
  }
  return true;
}

// Counts the hexahedra with repeated points that are wedges or pyramids; false, with `error`, at
// the first that is neither.
bool CountCollapsedHexahedra(vtkCellArray* cells, const std::uint8_t* typeCodes, vtkIdType nCells,
  vtkIdType& collapsed, std::string& error)
{
  collapsed = 0;
  for (vtkIdType c = 0; c < nCells; ++c)
  {
    if (typeCodes[c] != VTK_HEXAHEDRON)
    {
      continue;
    }
    vtkIdType npts;
    const vtkIdType* pts;
    cells->GetCellAtId(c, npts, pts);
    std::int64_t ids[8], out[8];
    std::copy(pts, pts + std::min<vtkIdType>(npts, 8), ids);
    const int shape = npts == 8 ? meray::CollapseHexahedron(ids, out) : VTK_HEXAHEDRON;
    if (shape == 0)
    {
      std::ostringstream msg;
      msg << "cell " << c << " is a hexahedron with repeated points that is neither a wedge nor "
          << "a pyramid: tetrahedralise the grid first (vtkDataSetTriangleFilter)";
      error = msg.str();
      return false;
    }
    collapsed += shape != VTK_HEXAHEDRON ? 1 : 0;
  }
  return true;
}
} // namespace

//------------------------------------------------------------------------------
bool vtkMERayGridCells::Convert(
  vtkUnstructuredGrid* input, meray::UnstructuredMesh& mesh, vtkObject* reporter)
{
  this->Error.clear();
  const vtkIdType nCells = input->GetNumberOfCells();
  vtkCellArray* cells = input->GetCells();
  vtkUnsignedCharArray* types = input->GetCellTypesArray();
  this->ReleaseCopies();
  if (!cells || !types || types->GetNumberOfTuples() != nCells)
  {
    return this->Fail("the input grid has no cell array or no cell types");
  }
  if (!CellArrayIsOrdered(cells, nCells, this->Error))
  {
    return false;
  }
  const std::uint8_t* typeCodes = types->GetPointer(0);
  vtkIdType skipped = 0;
  if (!CountLowerDimensionalCells(input, typeCodes, skipped, this->Error))
  {
    return false;
  }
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
  vtkIdType collapsed = 0;
  if (!CountCollapsedHexahedra(cells, typeCodes, nCells, collapsed, this->Error))
  {
    return false;
  }
  if (collapsed > 0)
  {
    vtkWarningWithObjectMacro(reporter,
      << collapsed << " hexahedra with repeated points are rendered as wedges or pyramids");
  }
  static_assert(sizeof(vtkTypeInt64) == sizeof(std::int64_t), "64-bit ids");
  const bool copyShapes = skipped > 0 || collapsed > 0;
  if (!copyShapes && cells->IsStorage64Bit())
  {
    mesh.SetCells(
      reinterpret_cast<const std::int64_t*>(cells->GetConnectivityArray64()->GetPointer(0)),
      reinterpret_cast<const std::int64_t*>(cells->GetOffsetsArray64()->GetPointer(0)), typeCodes,
      nCells);
  }
  else
  {
    this->CopyCells(input, nCells - skipped, collapsed > 0, copyShapes);
    mesh.SetCells(this->Connectivity.data(), this->Offsets.data(),
      copyShapes ? this->Shapes.data() : typeCodes, nCells - skipped);
  }
  mesh.SetNumberOfPoints(input->GetNumberOfPoints());
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayGridCells::CopyCells(
  vtkUnstructuredGrid* input, vtkIdType rendered, bool collapse, bool copyShapes)
{
  const vtkIdType nCells = input->GetNumberOfCells();
  const bool skipSome = rendered < nCells;
  vtkCellArray* cells = input->GetCells();
  const std::uint8_t* typeCodes = input->GetCellTypesArray()->GetPointer(0);
  this->Offsets.reserve(rendered + 1);
  this->Offsets.push_back(0);
  if (copyShapes)
  {
    this->Shapes.reserve(rendered);
  }
  if (skipSome)
  {
    this->CellIds.reserve(rendered);
  }
  for (vtkIdType c = 0; c < nCells; ++c)
  {
    int type = typeCodes[c];
    if (!IsRendered(type))
    {
      continue;
    }
    vtkIdType npts;
    const vtkIdType* pts;
    cells->GetCellAtId(c, npts, pts);
    if (type == VTK_HEXAHEDRON && npts == 8 && collapse)
    {
      std::int64_t ids[8], out[8];
      std::copy(pts, pts + 8, ids);
      type = meray::CollapseHexahedron(ids, out);
      npts = type == VTK_WEDGE ? 6 : (type == VTK_PYRAMID ? 5 : 8);
      this->Connectivity.insert(this->Connectivity.end(), out, out + npts);
    }
    else
    {
      this->Connectivity.insert(this->Connectivity.end(), pts, pts + npts);
    }
    this->Offsets.push_back(static_cast<std::int64_t>(this->Connectivity.size()));
    if (copyShapes)
    {
      this->Shapes.push_back(static_cast<std::uint8_t>(type));
    }
    if (skipSome)
    {
      this->CellIds.push_back(c);
    }
  }
  this->Connectivity.shrink_to_fit();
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
bool vtkMERayGridCells::AllCellsFlat(const meray::UnstructuredMesh& mesh, vtkDataArray* points)
{
  for (std::int64_t c = 0; c < mesh.GetNumberOfCells(); ++c)
  {
    const int shape = mesh.GetCellShape(c);
    const meray::ShapeFaces& faces = *meray::GetShapeFaces(shape);
    const std::int64_t* ids = mesh.GetCellPoints(c);
    double xyz[meray::MaxCellPoints][3];
    for (int k = 0; k < faces.Points; ++k)
    {
      points->GetTuple(ids[k], xyz[k]);
    }
    if (shape == meray::ShapeTetra)
    {
      if (meray::Orient3DSign(xyz[0], xyz[1], xyz[2], xyz[3]) != 0)
      {
        return false;
      }
      continue;
    }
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
    if (meray::SurfaceVolumeSign(xyz[0], corners, count, volume) != 0)
    {
      return false;
    }
  }
  return mesh.GetNumberOfCells() > 0;
}

//------------------------------------------------------------------------------
std::size_t vtkMERayGridCells::GetCopiedBytes() const
{
  return this->Connectivity.capacity() * sizeof(std::int64_t) +
    this->Offsets.capacity() * sizeof(std::int64_t) + this->Shapes.capacity() +
    this->CellIds.capacity() * sizeof(vtkIdType);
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
  this->Connectivity.clear();
  this->Connectivity.shrink_to_fit();
  this->Offsets.clear();
  this->Offsets.shrink_to_fit();
  this->Shapes.clear();
  this->Shapes.shrink_to_fit();
  this->CellIds.clear();
  this->CellIds.shrink_to_fit();
}
