#include "vtkMERayInputTracker.h"

#include "vtkMERayGridAccess.h"
#include "vtkMERayPythonLock.h"
#include "vtkMERayTransferFunction.h"

#include "Renderer.h"

#include "vtkAbstractMapper.h"
#include "vtkCellArray.h"
#include "vtkColorTransferFunction.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkObject.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPoints.h"
#include "vtkSetGet.h"
#include "vtkTimerLog.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <utility>

namespace
{
// Whether the values of a float or double array at `first`, `first + stride`, ... (`count` of
// them) are all finite: read in place, without a virtual call per value.
template <typename T>
bool AllFiniteValues(const T* values, vtkIdType first, vtkIdType stride, vtkIdType count)
{
  for (vtkIdType i = 0; i < count; ++i)
  {
    if (!std::isfinite(values[first + i * stride]))
    {
      return false;
    }
  }
  return true;
}

// Whether every value of `component` (every component when negative) is finite.
bool AllFinite(vtkDataArray* array, int component)
{
  const vtkIdType n = array->GetNumberOfTuples();
  const int components = array->GetNumberOfComponents();
  const vtkIdType first = component >= 0 ? component : 0;
  const vtkIdType stride = component >= 0 ? components : 1;
  const vtkIdType count = component >= 0 ? n : n * components;
  if (auto* f = vtkFloatArray::FastDownCast(array))
  {
    return AllFiniteValues(f->GetPointer(0), first, stride, count);
  }
  if (auto* d = vtkDoubleArray::FastDownCast(array))
  {
    return AllFiniteValues(d->GetPointer(0), first, stride, count);
  }
  for (vtkIdType i = 0; i < n; ++i)
  {
    if (component >= 0)
    {
      if (!std::isfinite(array->GetComponent(i, component)))
      {
        return false;
      }
      continue;
    }
    for (int c = 0; c < array->GetNumberOfComponents(); ++c)
    {
      if (!std::isfinite(array->GetComponent(i, c)))
      {
        return false;
      }
    }
  }
  return true;
}

// The memory of an array stored as one block (an SOA or implicit array has none: the tracker
// copies those, so an edit of one leaves a stale picture, never a read out of bounds).
std::pair<const void*, std::size_t> Memory(vtkDataArray* array)
{
  if (!array || !array->HasStandardMemoryLayout() || array->GetNumberOfValues() == 0)
  {
    return { nullptr, 0 };
  }
  return { array->GetVoidPointer(0),
    static_cast<std::size_t>(array->GetNumberOfValues()) * array->GetDataTypeSize() };
}

std::string ArrayName(vtkDataArray* array)
{
  return array->GetName() ? array->GetName() : "";
}
} // namespace

//------------------------------------------------------------------------------
vtkMERayInputTracker::vtkMERayInputTracker(meray::Renderer& renderer, vtkObject* reporter)
  : Renderer(renderer)
  , Reporter(reporter)
{
}

//------------------------------------------------------------------------------
void vtkMERayInputTracker::BeginFrame(int numberOfThreads)
{
  this->Threads = numberOfThreads;
  this->Error.clear();
  this->RebuiltTopology = this->RebuiltFunction = false;
  this->CellSeconds = this->TopologySeconds = this->ArraySeconds = 0.0;
}

//------------------------------------------------------------------------------
meray::ArrayFingerprint vtkMERayInputTracker::Take(vtkDataArray* array) const
{
  const auto memory = Memory(array);
  return meray::ArrayFingerprint::Of(memory.first, memory.second, this->Threads);
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::SameContent(const meray::ArrayFingerprint& taken, vtkDataArray* array)
{
  const auto memory = Memory(array);
  return taken.SameValues(memory.first, memory.second, this->Threads);
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::Unchanged(
  const meray::ArrayFingerprint& taken, vtkDataArray* array, const char* what)
{
  const auto memory = Memory(array);
  if (taken.Matches(memory.first, memory.second, this->Threads))
  {
    return true;
  }
  vtkWarningWithObjectMacro(this->Reporter,
    << "the " << what
    << " of the input grid changed without a Modified() call (VTK 9.1's "
       "vtkCellArray::ReplaceCellAtId, SetValue or a write through a NumPy view call none): "
       "meray redoes what it derived from them. Call Modified() on what you edit in place.");
  return false;
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::UpdateTopology(
  vtkUnstructuredGrid* input, bool packNeighbors, int cellOrder)
{
  const vtkIdType nPoints = input->GetNumberOfPoints();
  vtkCellArray* cells = input->GetCells();
  vtkDataArray* types = vtkMERayGridAccess::CellTypes(input);
  vtkMTimeType cellTime = types ? types->GetMTime() : 0;
  const void* cellArrays[3] = { cells, nullptr, nullptr };
  vtkDataArray* contents[3] = { types, nullptr, nullptr };
  if (cells)
  {
    cellTime = std::max(cellTime, cells->GetMTime());
    cellArrays[1] = cells->GetConnectivityArray();
    cellArrays[2] = cells->GetOffsetsArray();
    contents[1] = cells->GetConnectivityArray();
    contents[2] = cells->GetOffsetsArray();
    cellTime = std::max(cellTime, cells->GetConnectivityArray()->GetMTime());
    cellTime = std::max(cellTime, cells->GetOffsetsArray()->GetMTime());
  }
  // How polyhedra are split depends on their points (the apex a cell is star-shaped from, or
  // its centre): with polyhedra, moved points are a new topology too.
  vtkDataArray* points = input->GetPoints() ? input->GetPoints()->GetData() : nullptr;
  const bool polyhedra = this->Cells.GetNumberOfSubdividedCells(VTK_POLYHEDRON) > 0;
  const bool sameArrays = this->TopologyValid && this->TopologyInput == input &&
    this->TopologyTime == cellTime && this->TopologyPoints == nPoints &&
    std::equal(cellArrays, cellArrays + 3, this->TopologyArrays) &&
    this->TopologyPacked == packNeighbors && this->TopologyCellOrder == cellOrder;
  if (sameArrays && this->Unchanged(this->TopologyContent[0], contents[0], "cell types") &&
    this->Unchanged(this->TopologyContent[1], contents[1], "cell connectivity") &&
    this->Unchanged(this->TopologyContent[2], contents[2], "cell offsets") &&
    (!polyhedra ||
      (points == this->TopologyPointsArray && points->GetMTime() == this->TopologyPointsTime &&
        this->Unchanged(this->TopologyPointsContent, points, "point coordinates"))))
  {
    return true;
  }
  // New arrays holding the same cells, as a reader gives for each time step of a simulation
  // on one mesh: the topology stays (only its arrays change), so a time series costs no
  // rebuild per step. (The same arrays edited in place were just compared: not again.)
  // Arrays without one block of memory (SOA, implicit) have no fingerprint to compare.
  const bool fingerprinted = contents[0] && contents[1] && contents[2] &&
    Memory(contents[0]).first && Memory(contents[1]).first && Memory(contents[2]).first;
  if (!sameArrays && this->TopologyValid && !polyhedra && this->TopologyPoints == nPoints &&
    this->TopologyPacked == packNeighbors && this->TopologyCellOrder == cellOrder &&
    fingerprinted && this->SameContent(this->TopologyContent[0], contents[0]) &&
    this->SameContent(this->TopologyContent[1], contents[1]) &&
    this->SameContent(this->TopologyContent[2], contents[2]) &&
    this->Cells.ReadFrom(input, this->Mesh))
  {
    this->RememberTopologySource(input, cellTime, cellArrays, points);
    // The same values, now in these arrays: the next frame compares them in place (with the
    // old arrays' memory, an unchanged step warned that its cells had changed).
    for (int k = 0; k < 3; ++k)
    {
      this->TopologyContent[k].Data = Memory(contents[k]).first;
    }
    return true;
  }
  this->TopologyValid = false;
  const double start = vtkTimerLog::GetUniversalTime();
  if (!this->Cells.Convert(input, this->Mesh, this->Reporter, this->Threads, cellOrder))
  {
    return this->Fail(this->Cells.GetError());
  }
  const double converted = vtkTimerLog::GetUniversalTime();
  this->CellSeconds = converted - start;
  this->Mesh.SetNumberOfPoints(nPoints + this->Cells.GetNumberOfCentres());
  this->Mesh.SetPackNeighbors(packNeighbors);
  this->TopologyPacked = packNeighbors;
  this->TopologyCellOrder = cellOrder;
  bool built;
  {
    const vtkMERayPythonLock::Released python;
    built = this->Mesh.Build(false, this->Threads);
  }
  this->TopologySeconds = vtkTimerLog::GetUniversalTime() - converted;
  if (!built)
  {
    return this->Fail("bad mesh: " + this->NameInputCell(this->Mesh.Error()));
  }
  this->Renderer.SetMesh(&this->Mesh);
  this->RememberTopologySource(input, cellTime, cellArrays, points);
  for (int k = 0; k < 3; ++k)
  {
    this->TopologyContent[k] = this->Take(contents[k]);
  }
  this->TopologyPoints = nPoints;
  if (this->Cells.GetNumberOfSubdividedCells(VTK_POLYHEDRON) > 0)
  {
    this->TopologyPointsContent = this->Take(points);
  }
  this->TopologyValid = true;
  this->RebuiltTopology = true;
  this->PointsArray = nullptr;
  this->ScalarArray = nullptr;
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayInputTracker::RememberTopologySource(vtkUnstructuredGrid* input,
  vtkMTimeType cellTime, const void* const cellArrays[3], vtkDataArray* points)
{
  this->TopologyInput = input;
  this->TopologyTime = cellTime;
  std::copy(cellArrays, cellArrays + 3, this->TopologyArrays);
  this->TopologyPointsArray = points;
  this->TopologyPointsTime = points ? points->GetMTime() : 0;
}

//------------------------------------------------------------------------------
std::string vtkMERayInputTracker::NameInputCell(const std::string& message) const
{
  // The topology numbers the cells it was given: where cells were left out, cut into pieces
  // or reordered, each "cell N" (and "cells N and M") of its message is one of those, not the
  // input's cell N.
  const std::vector<vtkIdType>& ids = this->Cells.GetCellIds();
  if (ids.empty())
  {
    return message;
  }
  auto name = [&](const std::string& digits)
  {
    const auto rendered = std::stoull(digits);
    if (rendered >= ids.size())
    {
      return digits;
    }
    if (this->Cells.GetCellIdsPermute())
    {
      // Only reordered (vtkMERayVolumeMapper::CellOrder): the rendered number means nothing.
      return std::to_string(ids[rendered]);
    }
    return digits + " (rendered from the input's cell " + std::to_string(ids[rendered]) + ")";
  };
  auto digitsAt = [&](std::size_t i)
  {
    std::size_t end = i;
    while (end < message.size() && end - i < 18 &&
      std::isdigit(static_cast<unsigned char>(message[end])))
    {
      ++end;
    }
    return end;
  };
  std::string out;
  std::size_t i = 0;
  for (std::size_t at = message.find("cell", i); at != std::string::npos;
       at = message.find("cell", i))
  {
    std::size_t p = at + 4;
    p += p < message.size() && message[p] == 's' ? 1 : 0;
    if (p >= message.size() || message[p] != ' ')
    {
      out += message.substr(i, p - i);
      i = p;
      continue;
    }
    ++p;
    out += message.substr(i, p - i);
    i = p;
    for (std::size_t end = digitsAt(i); end > i; end = digitsAt(i))
    {
      out += name(message.substr(i, end - i));
      i = end;
      if (message.compare(i, 5, " and ") != 0 || digitsAt(i + 5) == i + 5)
      {
        break;
      }
      out += " and ";
      i += 5;
    }
  }
  return out + message.substr(i);
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::UpdatePoints(vtkUnstructuredGrid* input)
{
  vtkDataArray* points = input->GetPoints() ? input->GetPoints()->GetData() : nullptr;
  if (!points || points->GetNumberOfComponents() != 3)
  {
    return this->Fail("the input grid has no 3D points");
  }
  if (points == this->PointsArray && points->GetMTime() == this->PointsTime &&
    this->Unchanged(this->PointsContent, points, "point coordinates"))
  {
    return true;
  }
  this->PointsArray = nullptr;
  const double start = vtkTimerLog::GetUniversalTime();
  if (!AllFinite(points, -1))
  {
    return this->Fail("the input grid has NaN or infinite point coordinates");
  }
  this->ReferencePoints(points);
  this->PointsArray = points;
  this->PointsTime = points->GetMTime();
  this->PointsContent = this->Take(points);
  this->TangledCells = vtkMERayGridCells::CountTangledCells(this->Mesh, points);
  if (this->TangledCells > 0)
  {
    vtkWarningWithObjectMacro(
      this->Reporter, << this->TangledCells
                      << " hexahedra or voxels are tangled (the edges at their corners are not "
                         "all oriented alike: the cell folds through itself and has no "
                         "well-defined inside); rays through them may be integrated wrongly. "
                         "Untangle the mesh.");
  }
  const vtkIdType folded = this->Cells.CountFoldedCells(this->Mesh, points);
  if (folded > 0)
  {
    vtkWarningWithObjectMacro(this->Reporter,
      << folded << " quadratic cells or polyhedra fold through themselves (their linear pieces "
                   "are not all oriented alike: nodes out of VTK's order, or curvature that "
                   "inverts the cell); rays through them may be integrated wrongly. Check the "
                   "node order the file was written in.");
  }
  this->Flat = this->Cells.AllCellsFlat(this->Mesh, points);
  this->ArraySeconds += vtkTimerLog::GetUniversalTime() - start;
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayInputTracker::ReferencePoints(vtkDataArray* points)
{
  this->PointsCopy.clear();
  this->PointsCopy.shrink_to_fit();
  // A grid far from the origin against its extent (1e15 away, extent 1): view points computed
  // from its coordinates lose its shape to the rounding of ~1e15-sized products (a tenth of
  // its extent). Copied relative to its centre instead (each difference exact: the axes it is
  // far along have coordinates of one sign within a factor 2 of the centre; the others keep a
  // zero origin); the camera view maps them back (vtkMERayCameraView).
  this->Relative = false;
  double range[3][2], extent = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    points->GetRange(range[a], a);
    extent = std::max(extent, range[a][1] - range[a][0]);
  }
  for (int a = 0; a < 3; ++a)
  {
    const double centre = 0.5 * range[a][0] + 0.5 * range[a][1];
    const bool far = std::fabs(centre) > 0x1p20 * extent && range[a][0] * range[a][1] > 0.0;
    this->Origin[a] = far ? centre : 0.0;
    this->Relative = this->Relative || far;
  }
  const vtkIdType centres = this->Cells.GetNumberOfCentres();
  if (this->Relative || centres > 0)
  {
    const vtkIdType n = points->GetNumberOfTuples();
    this->PointsCopy.resize(3 * (n + centres));
    for (vtkIdType i = 0; i < n + centres; ++i)
    {
      double xyz[3];
      this->Cells.GetPoint(points, i, xyz);
      for (int a = 0; a < 3; ++a)
      {
        this->PointsCopy[3 * i + a] = xyz[a] - this->Origin[a];
      }
    }
    this->Renderer.SetPoints(this->PointsCopy.data());
    return;
  }
  if (auto* f = vtkFloatArray::FastDownCast(points))
  {
    this->Renderer.SetPoints(f->GetPointer(0));
  }
  else if (auto* d = vtkDoubleArray::FastDownCast(points))
  {
    this->Renderer.SetPoints(d->GetPointer(0));
  }
  else
  {
    const vtkIdType n = 3 * points->GetNumberOfTuples();
    this->PointsCopy.resize(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      this->PointsCopy[i] = points->GetComponent(i / 3, static_cast<int>(i % 3));
    }
    this->Renderer.SetPoints(this->PointsCopy.data());
  }
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::UpdateScalars(vtkUnstructuredGrid* input, int scalarMode,
  int arrayAccessMode, int arrayId, const char* arrayName)
{
  int cellFlag = 0;
  vtkDataArray* scalars =
    vtkAbstractMapper::GetScalars(input, scalarMode, arrayAccessMode, arrayId, arrayName, cellFlag);
  if (!scalars)
  {
    std::ostringstream msg;
    msg << "no numeric scalars to render";
    if (arrayAccessMode == VTK_GET_ARRAY_BY_NAME && arrayName)
    {
      msg << " (array '" << arrayName << "' is missing or not numeric)";
    }
    else if (arrayAccessMode == VTK_GET_ARRAY_BY_ID && arrayId >= 0)
    {
      msg << " (array #" << arrayId << " is missing or not numeric)";
    }
    msg << ": set active scalars or select a point or cell array";
    return this->Fail(msg.str());
  }
  const bool perCell = cellFlag != 0;
  const vtkIdType expected = perCell ? input->GetNumberOfCells() : input->GetNumberOfPoints();
  if (scalars->GetNumberOfTuples() != expected)
  {
    std::ostringstream msg;
    msg << "scalar array '" << ArrayName(scalars) << "' has " << scalars->GetNumberOfTuples()
        << " tuples, expected " << expected;
    return this->Fail(msg.str());
  }
  if (scalars == this->ScalarArray && scalars->GetMTime() == this->ScalarTime &&
    perCell == this->CellScalars && this->Unchanged(this->ScalarContent, scalars, "scalars"))
  {
    return true;
  }
  this->ScalarArray = nullptr;
  const double start = vtkTimerLog::GetUniversalTime();
  if (!AllFinite(scalars, 0))
  {
    return this->Fail("scalar array '" + ArrayName(scalars) + "' holds NaN or infinite values");
  }
  if (scalars->GetNumberOfComponents() > 1)
  {
    vtkWarningWithObjectMacro(this->Reporter,
      "scalar array has " << scalars->GetNumberOfComponents()
                          << " components; rendering component 0");
  }
  this->ReferenceScalars(scalars, perCell);
  scalars->GetRange(this->ScalarRange, 0);
  this->CheckVisibility = true;
  this->ScalarArray = scalars;
  this->ScalarTime = scalars->GetMTime();
  this->ScalarContent = this->Take(scalars);
  this->CellScalars = perCell;
  this->ArraySeconds += vtkTimerLog::GetUniversalTime() - start;
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayInputTracker::ReferenceScalars(vtkDataArray* scalars, bool perCell)
{
  this->ScalarsCopy.clear();
  this->ScalarsCopy.shrink_to_fit();
  this->ScalarsCopyD.clear();
  this->ScalarsCopyD.shrink_to_fit();
  const std::vector<vtkIdType>& cellIds = this->Cells.GetCellIds();
  const vtkIdType centres = this->Cells.GetNumberOfCentres();
  if (!perCell && centres > 0)
  {
    // The centres' values after the input's, in double: no rounding beyond the mean's.
    const vtkIdType n = scalars->GetNumberOfTuples();
    this->ScalarsCopyD.resize(n + centres);
    for (vtkIdType i = 0; i < n; ++i)
    {
      this->ScalarsCopyD[i] = scalars->GetComponent(i, 0);
    }
    for (vtkIdType k = 0; k < centres; ++k)
    {
      this->ScalarsCopyD[n + k] = this->Cells.GetCentreValue(scalars, k);
    }
    this->Renderer.SetScalars(this->ScalarsCopyD.data(), perCell);
    return;
  }
  auto* f = vtkFloatArray::FastDownCast(scalars);
  auto* d = vtkDoubleArray::FastDownCast(scalars);
  if (perCell && !cellIds.empty() && f)
  {
    // Cells were left out, cut or reordered: the scalars of the rendered ones, gathered.
    this->ScalarsCopy.resize(cellIds.size());
    for (std::size_t i = 0; i < cellIds.size(); ++i)
    {
      this->ScalarsCopy[i] = f->GetValue(cellIds[i] * f->GetNumberOfComponents());
    }
    this->Renderer.SetScalars(this->ScalarsCopy.data(), perCell);
  }
  else if (perCell && !cellIds.empty())
  {
    // In double, as the input's cells would be read in place: a float copy would round them.
    this->ScalarsCopyD.resize(cellIds.size());
    for (std::size_t i = 0; i < cellIds.size(); ++i)
    {
      this->ScalarsCopyD[i] = scalars->GetComponent(cellIds[i], 0);
    }
    this->Renderer.SetScalars(this->ScalarsCopyD.data(), perCell);
  }
  else if (f && f->GetNumberOfComponents() == 1)
  {
    this->Renderer.SetScalars(f->GetPointer(0), perCell);
  }
  else if (d && d->GetNumberOfComponents() == 1)
  {
    this->Renderer.SetScalars(d->GetPointer(0), perCell);
  }
  else
  {
    const vtkIdType n = scalars->GetNumberOfTuples();
    this->ScalarsCopy.resize(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      this->ScalarsCopy[i] = static_cast<float>(scalars->GetComponent(i, 0));
    }
    this->Renderer.SetScalars(this->ScalarsCopy.data(), perCell);
  }
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::UpdateTransferFunction(vtkVolumeProperty* property)
{
  if (!property)
  {
    return this->Fail("the volume has no vtkVolumeProperty");
  }
  vtkMTimeType functionTime = property->GetMTime();
  vtkPiecewiseFunction* opacity = property->GetScalarOpacity(0);
  const bool gray = property->GetColorChannels(0) == 1;
  vtkColorTransferFunction* color = gray ? nullptr : property->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* grayFunction = gray ? property->GetGrayTransferFunction(0) : nullptr;
  for (vtkObject* o : { static_cast<vtkObject*>(opacity), static_cast<vtkObject*>(color),
         static_cast<vtkObject*>(grayFunction) })
  {
    functionTime = std::max(functionTime, o ? o->GetMTime() : 0);
  }
  if (this->FunctionValid && this->FunctionProperty == property &&
    this->FunctionTime == functionTime)
  {
    return true;
  }
  this->FunctionValid = false;
  if (!vtkMERayTransferFunction::Convert(property, this->Function, this->Error))
  {
    return false;
  }
  this->Renderer.SetTransferFunction(&this->Function);
  this->FunctionProperty = property;
  this->FunctionTime = functionTime;
  this->FunctionValid = true;
  this->RebuiltFunction = true;
  this->CheckVisibility = true;
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayInputTracker::WarnIfFieldIsInvisible()
{
  // A constant field is a homogeneous medium, rendered as such where the transfer function
  // gives it an opacity; only a blank picture is worth a warning.
  if (!this->CheckVisibility || !this->ScalarArray)
  {
    return;
  }
  this->CheckVisibility = false;
  const double lo = this->ScalarRange[0], hi = this->ScalarRange[1];
  if (!this->Function.IsTransparentOn(lo, hi))
  {
    return;
  }
  const std::string name = ArrayName(this->ScalarArray);
  if (lo == hi)
  {
    vtkWarningWithObjectMacro(this->Reporter,
      << "scalar array '" << name << "' is constant (every value is " << lo
      << ") and the opacity transfer function is 0 there: the image is blank. Give that "
      << "value an opacity (a homogeneous medium) or render another array");
    return;
  }
  vtkWarningWithObjectMacro(this->Reporter,
    << "the opacity transfer function is 0 over the whole range [" << lo << ", " << hi
    << "] of scalar array '" << name << "' (no opacity node above 0 there, or none at all): the "
    << "image is blank. Give that range an opacity (vtkPiecewiseFunction::AddPoint)");
}

//------------------------------------------------------------------------------
std::size_t vtkMERayInputTracker::GetCopiedBytes() const
{
  return this->Cells.GetCopiedBytes() + this->PointsCopy.capacity() * sizeof(double) +
    this->ScalarsCopy.capacity() * sizeof(float) + this->ScalarsCopyD.capacity() * sizeof(double);
}

//------------------------------------------------------------------------------
bool vtkMERayInputTracker::Fail(const std::string& message)
{
  this->Error = message;
  return false;
}
