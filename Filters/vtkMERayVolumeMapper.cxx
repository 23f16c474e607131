#include "vtkMERayVolumeMapper.h"

#include "CellShapes.h"
#include "ExactPredicates.h"
#include "PreIntegrationTable.h"
#include "Renderer.h"
#include "TransferFunction.h"
#include "UnstructuredMesh.h"

#include "vtkCamera.h"
#include "vtkCell.h"
#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkCellTypes.h"
#include "vtkColorTransferFunction.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPoints.h"
#include "vtkRayCastImageDisplayHelper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTimerLog.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkMERayVolumeMapper);

// Everything the glue keeps between frames, and the change tracking that decides what a frame
// must redo: mesh -> topology, points -> view-space points, scalars, property -> tables.
struct vtkMERayVolumeMapper::Internals
{
  meray::UnstructuredMesh Mesh;
  meray::Renderer Renderer;
  meray::TransferFunction Function;
  meray::PreIntegrationTable PreIntegration;

  // Copies, made only when the input's own arrays cannot be read in place.
  std::vector<std::int64_t> ConnectivityCopy;
  std::vector<std::int64_t> OffsetsCopy;
  std::vector<std::uint8_t> ShapesCopy;
  // Input cell id of each rendered cell, when 2D cells or vertices were left out (else empty).
  std::vector<vtkIdType> CellIds;
  std::vector<double> PointsCopy;
  std::vector<float> ScalarsCopy;

  // Change tracking.
  vtkUnstructuredGrid* TopologyInput = nullptr;
  const void* TopologyArrays[3] = { nullptr, nullptr, nullptr };
  vtkMTimeType TopologyTime = 0;
  vtkIdType TopologyPoints = -1;
  bool TopologyValid = false;
  bool TopologyPacked = true; // the PackNeighbors setting the topology was built with
  vtkIdType TangledCells = 0; // hexahedra and voxels of the current points that are tangled
  vtkDataArray* PointsArray = nullptr;
  vtkMTimeType PointsTime = 0;
  vtkDataArray* ScalarArray = nullptr;
  vtkMTimeType ScalarTime = 0;
  bool CellScalars = false;
  vtkVolumeProperty* FunctionProperty = nullptr;
  vtkMTimeType FunctionTime = 0;
  bool FunctionValid = false;

  // Last frame.
  std::string Error;
  bool RebuiltTopology = false, RebuiltFunction = false;
  double PreprocessSeconds = 0.0, RenderSeconds = 0.0;
  float WindowSampleDistance = 0.0f; // of the last window render (0: none yet)
  double WindowSeconds = 0.0;        // time of the last window render
  std::vector<float> ImageF;
  std::vector<unsigned char> Image;
  std::vector<double> DepthLimit;
  int MemorySize[2] = { 0, 0 };
};

//------------------------------------------------------------------------------
vtkMERayVolumeMapper::vtkMERayVolumeMapper()
  : Internal(new Internals)
{
  this->ImageDisplayHelper = vtkRayCastImageDisplayHelper::New();
}

//------------------------------------------------------------------------------
vtkMERayVolumeMapper::~vtkMERayVolumeMapper()
{
  if (this->ImageDisplayHelper)
  {
    this->ImageDisplayHelper->Delete();
  }
}

//------------------------------------------------------------------------------
const char* vtkMERayVolumeMapper::GetModeAsString()
{
  return this->Mode == ME ? "ME" : "EME";
}

//------------------------------------------------------------------------------
float vtkMERayVolumeMapper::GetLastImageSampleDistance()
{
  return this->Internal->WindowSampleDistance;
}

//------------------------------------------------------------------------------
const char* vtkMERayVolumeMapper::GetCellInterpolationAsString()
{
  return this->CellInterpolation == NATIVE_INTERPOLATION ? "Native" : "Faces";
}

//------------------------------------------------------------------------------
vtkIdType vtkMERayVolumeMapper::GetNumberOfCellsOfType(int type)
{
  if (!this->Internal->TopologyValid || type < VTK_TETRA || type > VTK_PYRAMID)
  {
    return 0;
  }
  return static_cast<vtkIdType>(this->Internal->Mesh.GetShapeCounts()[type - VTK_TETRA]);
}

//------------------------------------------------------------------------------
const char* vtkMERayVolumeMapper::GetIntegratorAsString()
{
  switch (this->Integrator)
  {
    case THESIS_INTEGRATOR:
      return "Thesis";
    case PREINTEGRATED_INTEGRATOR:
      return "PreIntegrated";
    case HOMOGENEOUS_INTEGRATOR:
      return "Homogeneous";
    case REFERENCE_INTEGRATOR:
      return "Reference";
    default:
      return "Linear";
  }
}

namespace
{
// The core's integrator settings for the mapper's Integrator (the enums share their values);
// builds the pre-integration table when PreIntegrated needs it, releases it otherwise.
void FillIntegratorOptions(
  int integrator, int tableSize, meray::PreIntegrationTable& table, meray::RenderOptions& options)
{
  static_assert(
    static_cast<int>(meray::IntegratorType::Thesis) == vtkMERayVolumeMapper::THESIS_INTEGRATOR &&
      static_cast<int>(meray::IntegratorType::PreIntegrated) ==
        vtkMERayVolumeMapper::PREINTEGRATED_INTEGRATOR &&
      static_cast<int>(meray::IntegratorType::Homogeneous) ==
        vtkMERayVolumeMapper::HOMOGENEOUS_INTEGRATOR &&
      static_cast<int>(meray::IntegratorType::Reference) ==
        vtkMERayVolumeMapper::REFERENCE_INTEGRATOR,
    "mapper and core integrator values");
  options.Integrator = static_cast<meray::IntegratorType>(integrator);
  if (options.Integrator == meray::IntegratorType::PreIntegrated)
  {
    table.Build(tableSize);
    options.PreIntegration = &table;
  }
  else if (table.GetSize() > 0)
  {
    table.Release();
  }
}

// A transfer function seen node by node: `Node(i, values)` returns node i's position and
// fills its values (followed by midpoint and sharpness), `Value(s, values)` evaluates it.
struct NodeSource
{
  int Size;
  int Components;
  bool LinearSpace; // interpolates linearly in the values' space (RGB for colours)
  const double* Range;
  std::function<double(int, double*)> Node;
  std::function<void(double, double*)> Value;
};

// Node lists of a transfer function, values scaled by `scale`: its own nodes when it is
// piecewise linear, else 1025 samples over its range (HSV/Lab spaces, midpoints and sharpness
// are not linear). An empty function is zero.
void ExtractNodes(
  const NodeSource& src, double scale, std::vector<double>& x, std::vector<double>& values)
{
  x.clear();
  values.clear();
  const int nc = src.Components;
  if (src.Size == 0)
  {
    x = { 0.0 };
    values.assign(nc, 0.0);
    return;
  }
  double node[8];
  bool linear = src.LinearSpace;
  for (int i = 0; i < src.Size && linear; ++i)
  {
    src.Node(i, node);
    linear = node[nc] == 0.5 && node[nc + 1] == 0.0;
  }
  if (linear)
  {
    for (int i = 0; i < src.Size; ++i)
    {
      const double position = src.Node(i, node);
      if (!x.empty() && position <= x.back())
      {
        continue; // duplicate node positions: keep the first
      }
      x.push_back(position);
      for (int c = 0; c < nc; ++c)
      {
        values.push_back(node[c] * scale);
      }
    }
    return;
  }
  const int samples = src.Range[1] > src.Range[0] ? 1025 : 1;
  for (int i = 0; i < samples; ++i)
  {
    const double s = samples == 1
      ? src.Range[0]
      : src.Range[0] + (src.Range[1] - src.Range[0]) * i / (samples - 1);
    src.Value(s, node);
    x.push_back(s);
    for (int c = 0; c < nc; ++c)
    {
      values.push_back(node[c] * scale);
    }
  }
}

void ColorNodes(vtkColorTransferFunction* ctf, std::vector<double>& x, std::vector<double>& rgb)
{
  NodeSource src{ ctf ? ctf->GetSize() : 0, 3, ctf && ctf->GetColorSpace() == VTK_CTF_RGB,
    ctf ? ctf->GetRange() : nullptr,
    [ctf](int i, double* v)
    {
      double node[6];
      ctf->GetNodeValue(i, node);
      std::copy(node + 1, node + 6, v);
      return node[0];
    },
    [ctf](double s, double* v) { ctf->GetColor(s, v); } };
  ExtractNodes(src, 1.0, x, rgb);
}

void PiecewiseNodes(
  vtkPiecewiseFunction* pwf, double scale, std::vector<double>& x, std::vector<double>& y)
{
  NodeSource src{ pwf ? pwf->GetSize() : 0, 1, true, pwf ? pwf->GetRange() : nullptr,
    [pwf](int i, double* v)
    {
      double node[4];
      pwf->GetNodeValue(i, node);
      std::copy(node + 1, node + 4, v);
      return node[0];
    },
    [pwf](double s, double* v) { v[0] = pwf->GetValue(s); } };
  ExtractNodes(src, scale, x, y);
}

bool AllFinite(vtkDataArray* array, int component)
{
  const vtkIdType n = array->GetNumberOfTuples();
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

// Fills `view` for `camera` with an image of width x height; `projection` receives the
// camera's projection matrix (NDC z in [-1, 1]).
// `aspect` is the viewport's: with a sample distance the coarse image's own width / height
// differs by the truncation of both.
void BuildView(vtkCamera* camera, vtkVolume* vol, int width, int height, double aspect,
  double rayOffset, meray::View& view, vtkMatrix4x4* projection)
{
  projection->DeepCopy(camera->GetProjectionTransformMatrix(aspect, -1.0, 1.0));
  // Data -> world (the volume's matrix) -> camera -> the core's view frame, whose z looks
  // forward (VTK's camera looks down -z).
  vtkNew<vtkMatrix4x4> dataToCamera;
  vtkMatrix4x4::Multiply4x4(camera->GetViewTransformMatrix(), vol->GetMatrix(), dataToCamera);
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      view.DataToView[4 * r + c] = (r == 2 ? -1.0 : 1.0) * dataToCamera->GetElement(r, c);
    }
  }
  view.Width = width;
  view.Height = height;
  view.PixelOffset = rayOffset;
  const double* p = projection->GetData(); // row-major
  if (camera->GetParallelProjection())
  {
    // ndc = P00 x + P03  =>  x = (ndc - P03) / P00, with ndc = 2 (i + offset) / W - 1.
    view.Type = meray::Projection::Parallel;
    view.X0 = (-1.0 - p[3]) / p[0];
    view.DX = 2.0 / (width * p[0]);
    view.Y0 = (-1.0 - p[7]) / p[5];
    view.DY = 2.0 / (height * p[5]);
  }
  else
  {
    // ndc = P00 u - P02 for a point (u Z, v Z, -Z) of camera space  =>  u = (ndc + P02) / P00.
    view.Type = meray::Projection::Perspective;
    view.X0 = (-1.0 + p[2]) / p[0];
    view.DX = 2.0 / (width * p[0]);
    view.Y0 = (-1.0 + p[6]) / p[5];
    view.DY = 2.0 / (height * p[5]);
  }
}

// Depth t of the core's view frame for a window depth value in [0, 1].
double WindowDepthToT(double depth, const double* p, bool parallel)
{
  if (depth >= 1.0)
  {
    return std::numeric_limits<double>::infinity();
  }
  const double ndc = 2.0 * depth - 1.0;
  if (parallel)
  {
    return -(ndc - p[11]) / p[10]; // ndc = P22 z_c + P23, t = -z_c
  }
  return p[11] / (ndc + p[10]); // ndc = -P22 + P23 / Z
}
} // namespace

int vtkMERayVolumeMapper::ComputeMeshStatistics(vtkIdType counts[5])
{
  // Topology only: scalars and the transfer function are not needed for counts.
  if (!this->PrepareInput(nullptr))
  {
    return 0;
  }
  const meray::MeshStatistics stats = this->Internal->Mesh.ComputeStatistics();
  counts[0] = stats.Points;
  counts[1] = stats.BoundaryPoints;
  counts[2] = stats.Faces;
  counts[3] = stats.BoundaryFaces;
  counts[4] = stats.Cells;
  return 1;
}

int vtkMERayVolumeMapper::Fail(const std::string& message)
{
  this->Internal->Error = message;
  vtkErrorMacro(<< message);
  return 0;
}

bool vtkMERayVolumeMapper::BuildCells(vtkUnstructuredGrid* input)
{
  Internals& in = *this->Internal;
  const vtkIdType nCells = input->GetNumberOfCells();
  const vtkIdType nPoints = input->GetNumberOfPoints();
  vtkCellArray* cells = input->GetCells();
  vtkUnsignedCharArray* types = input->GetCellTypesArray();
  in.ConnectivityCopy.clear();
  in.ConnectivityCopy.shrink_to_fit();
  in.OffsetsCopy.clear();
  in.OffsetsCopy.shrink_to_fit();
  in.ShapesCopy.clear();
  in.ShapesCopy.shrink_to_fit();
  in.CellIds.clear();
  in.CellIds.shrink_to_fit();
  if (!cells || !types || types->GetNumberOfTuples() != nCells)
  {
    return this->Fail("the input grid has no cell array or no cell types");
  }
  // Linear 3D cells are rendered; 2D cells, lines and vertices are left out with a warning;
  // anything else is refused (a silently missing cell would be a hole in the picture).
  vtkIdType skipped = 0;
  const std::uint8_t* typeCodes = types->GetPointer(0);
  int dimension[256]; // per cell type, asked of the first cell of that type
  std::fill(dimension, dimension + 256, -1);
  for (vtkIdType c = 0; c < nCells; ++c)
  {
    const int type = typeCodes[c];
    if (type >= VTK_TETRA && type <= VTK_PYRAMID)
    {
      continue;
    }
    if (dimension[type] < 0)
    {
      dimension[type] = type == VTK_EMPTY_CELL ? 0 : input->GetCell(c)->GetCellDimension();
    }
    if (dimension[type] < 3)
    {
      ++skipped;
      continue;
    }
    std::ostringstream msg;
    msg
      << "cell " << c << " is a " << vtkCellTypes::GetClassNameFromTypeId(type)
      << " (VTK cell type " << type
      << "); meray renders linear 3D cells (tetrahedra, hexahedra, voxels, wedges, "
      << "pyramids): tessellate the grid first (vtkTessellatorFilter or vtkDataSetTriangleFilter)";
    return this->Fail(msg.str());
  }
  if (skipped == nCells)
  {
    return this->Fail("the input grid has no 3D cells (only vertices, lines or 2D cells)");
  }
  if (skipped > 0)
  {
    vtkWarningMacro(<< skipped << " of " << nCells
                    << " cells are vertices, lines or 2D cells; they are not rendered");
  }
  // Hexahedra with repeated points that are wedges or pyramids are rendered as such.
  vtkIdType collapsed = 0;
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
      return this->Fail(msg.str());
    }
    collapsed += shape != VTK_HEXAHEDRON ? 1 : 0;
  }
  if (collapsed > 0)
  {
    vtkWarningMacro(<< collapsed
                    << " hexahedra with repeated points are rendered as wedges or pyramids");
  }
  static_assert(sizeof(vtkTypeInt64) == sizeof(std::int64_t), "64-bit ids");
  const std::int64_t* connectivity = nullptr;
  const std::int64_t* offsets = nullptr;
  const std::uint8_t* shapes = typeCodes;
  const bool copyShapes = skipped > 0 || collapsed > 0;
  if (skipped == 0 && collapsed == 0 && cells->IsStorage64Bit())
  {
    // The grid's own arrays, used in place.
    connectivity =
      reinterpret_cast<const std::int64_t*>(cells->GetConnectivityArray64()->GetPointer(0));
    offsets = reinterpret_cast<const std::int64_t*>(cells->GetOffsetsArray64()->GetPointer(0));
  }
  else
  {
    in.OffsetsCopy.reserve(nCells - skipped + 1);
    in.OffsetsCopy.push_back(0);
    if (copyShapes)
    {
      in.ShapesCopy.reserve(nCells - skipped);
    }
    if (skipped > 0)
    {
      in.CellIds.reserve(nCells - skipped);
    }
    for (vtkIdType c = 0; c < nCells; ++c)
    {
      int type = typeCodes[c];
      if (!(type >= VTK_TETRA && type <= VTK_PYRAMID))
      {
        continue;
      }
      vtkIdType npts;
      const vtkIdType* pts;
      cells->GetCellAtId(c, npts, pts);
      if (type == VTK_HEXAHEDRON && npts == 8 && collapsed > 0)
      {
        std::int64_t ids[8], out[8];
        std::copy(pts, pts + 8, ids);
        type = meray::CollapseHexahedron(ids, out);
        npts = type == VTK_WEDGE ? 6 : (type == VTK_PYRAMID ? 5 : 8);
        in.ConnectivityCopy.insert(in.ConnectivityCopy.end(), out, out + npts);
      }
      else
      {
        in.ConnectivityCopy.insert(in.ConnectivityCopy.end(), pts, pts + npts);
      }
      in.OffsetsCopy.push_back(static_cast<std::int64_t>(in.ConnectivityCopy.size()));
      if (copyShapes)
      {
        in.ShapesCopy.push_back(static_cast<std::uint8_t>(type));
      }
      if (skipped > 0)
      {
        in.CellIds.push_back(c);
      }
    }
    in.ConnectivityCopy.shrink_to_fit();
    connectivity = in.ConnectivityCopy.data();
    offsets = in.OffsetsCopy.data();
    if (copyShapes)
    {
      shapes = in.ShapesCopy.data();
    }
  }
  in.Mesh.SetCells(connectivity, offsets, shapes, nCells - skipped);
  in.Mesh.SetNumberOfPoints(nPoints);
  return true;
}

bool vtkMERayVolumeMapper::PrepareInput(vtkVolume* vol)
{
  Internals& in = *this->Internal;
  vtkMERayVolumeMapper* self = this;
  const int threads = this->NumberOfThreads;
  const int scalarMode = this->ScalarMode, accessMode = this->ArrayAccessMode;
  const int arrayId = this->ArrayId;
  const char* arrayName = this->ArrayName;
  in.Error.clear();
  in.RebuiltTopology = in.RebuiltFunction = false;
  const double start = vtkTimerLog::GetUniversalTime();
  vtkUnstructuredGrid* input = vtkUnstructuredGrid::SafeDownCast(this->GetInput());
  if (!input)
  {
    return this->Fail(
      this->GetInput() ? "the input is not a vtkUnstructuredGrid" : "no input grid");
  }
  const vtkIdType nCells = input->GetNumberOfCells();
  const vtkIdType nPoints = input->GetNumberOfPoints();
  if (nCells == 0 || nPoints == 0)
  {
    return this->Fail("the input grid is empty (no cells or no points)");
  }

  // Topology: redone only when the cells changed. vtkCellArray's own time does not include
  // its arrays' (VTK 9.1), so both arrays and the array objects themselves are tracked. (An
  // edit through vtkCellArray::ReplaceCellAtId changes no time at all: call Modified() on the
  // cell array after one.)
  vtkCellArray* cells = input->GetCells();
  vtkMTimeType cellTime = input->GetCellTypesArray() ? input->GetCellTypesArray()->GetMTime() : 0;
  const void* cellArrays[3] = { cells, nullptr, nullptr };
  if (cells)
  {
    cellTime = std::max(cellTime, cells->GetMTime());
    cellArrays[1] = cells->GetConnectivityArray();
    cellArrays[2] = cells->GetOffsetsArray();
    cellTime = std::max(cellTime, cells->GetConnectivityArray()->GetMTime());
    cellTime = std::max(cellTime, cells->GetOffsetsArray()->GetMTime());
  }
  if (!in.TopologyValid || in.TopologyInput != input || in.TopologyTime != cellTime ||
    in.TopologyPoints != nPoints || !std::equal(cellArrays, cellArrays + 3, in.TopologyArrays) ||
    in.TopologyPacked != (this->PackNeighbors != 0))
  {
    in.TopologyValid = false;
    if (!this->BuildCells(input))
    {
      return false;
    }
    in.Mesh.SetNumberOfPoints(nPoints);
    in.Mesh.SetPackNeighbors(this->PackNeighbors != 0);
    in.TopologyPacked = this->PackNeighbors != 0;
    if (!in.Mesh.Build(false, threads))
    {
      return this->Fail("bad mesh: " + in.Mesh.Error());
    }
    in.Renderer.SetMesh(&in.Mesh);
    in.TopologyInput = input;
    in.TopologyTime = cellTime;
    std::copy(cellArrays, cellArrays + 3, in.TopologyArrays);
    in.TopologyPoints = nPoints;
    in.TopologyValid = true;
    in.RebuiltTopology = true;
    in.PointsArray = nullptr;
    in.ScalarArray = nullptr;
  }

  // Points: referenced in place when float or double.
  vtkDataArray* points = input->GetPoints() ? input->GetPoints()->GetData() : nullptr;
  if (!points || points->GetNumberOfComponents() != 3)
  {
    return this->Fail("the input grid has no 3D points");
  }
  if (points != in.PointsArray || points->GetMTime() != in.PointsTime)
  {
    in.PointsArray = nullptr;
    if (!AllFinite(points, -1))
    {
      return this->Fail("the input grid has NaN or infinite point coordinates");
    }
    in.PointsCopy.clear();
    in.PointsCopy.shrink_to_fit();
    if (auto* f = vtkFloatArray::FastDownCast(points))
    {
      in.Renderer.SetPoints(f->GetPointer(0));
    }
    else if (auto* d = vtkDoubleArray::FastDownCast(points))
    {
      in.Renderer.SetPoints(d->GetPointer(0));
    }
    else
    {
      in.PointsCopy.resize(3 * nPoints);
      for (vtkIdType i = 0; i < 3 * nPoints; ++i)
      {
        in.PointsCopy[i] = points->GetComponent(i / 3, static_cast<int>(i % 3));
      }
      in.Renderer.SetPoints(in.PointsCopy.data());
    }
    in.PointsArray = points;
    in.PointsTime = points->GetMTime();
    in.TangledCells = this->CountTangledCells(points);
    if (in.TangledCells > 0)
    {
      vtkWarningMacro(<< in.TangledCells
                      << " hexahedra or voxels are tangled (the edges at their corners are not "
                         "all oriented alike: the cell folds through itself and has no "
                         "well-defined inside); rays through them may be integrated wrongly. "
                         "Untangle the mesh.");
    }
  }
  if (!vol)
  {
    in.PreprocessSeconds = vtkTimerLog::GetUniversalTime() - start;
    return true;
  }

  // Scalars, chosen as by VTK's other mappers.
  int cellFlag = 0;
  vtkDataArray* scalars =
    vtkAbstractMapper::GetScalars(input, scalarMode, accessMode, arrayId, arrayName, cellFlag);
  if (!scalars)
  {
    std::ostringstream msg;
    msg << "no numeric scalars to render";
    if (accessMode == VTK_GET_ARRAY_BY_NAME && arrayName)
    {
      msg << " (array '" << arrayName << "' is missing or not numeric)";
    }
    else if (accessMode == VTK_GET_ARRAY_BY_ID && arrayId >= 0)
    {
      msg << " (array #" << arrayId << " is missing or not numeric)";
    }
    msg << ": set active scalars or select a point or cell array";
    return this->Fail(msg.str());
  }
  const bool perCell = cellFlag != 0;
  const vtkIdType expected = perCell ? nCells : nPoints;
  // With 2D cells left out, cell scalars are gathered for the rendered cells.
  const bool gather = perCell && !in.CellIds.empty();
  if (scalars->GetNumberOfTuples() != expected)
  {
    std::ostringstream msg;
    msg << "scalar array '" << (scalars->GetName() ? scalars->GetName() : "") << "' has "
        << scalars->GetNumberOfTuples() << " tuples, expected " << expected;
    return this->Fail(msg.str());
  }
  if (scalars != in.ScalarArray || scalars->GetMTime() != in.ScalarTime ||
    perCell != in.CellScalars)
  {
    in.ScalarArray = nullptr;
    if (!AllFinite(scalars, 0))
    {
      return this->Fail(std::string("scalar array '") +
        (scalars->GetName() ? scalars->GetName() : "") + "' holds NaN or infinite values");
    }
    if (scalars->GetNumberOfComponents() > 1)
    {
      vtkWarningWithObjectMacro(self,
        "scalar array has " << scalars->GetNumberOfComponents()
                            << " components; rendering component 0");
    }
    in.ScalarsCopy.clear();
    in.ScalarsCopy.shrink_to_fit();
    auto* f = vtkFloatArray::FastDownCast(scalars);
    auto* d = vtkDoubleArray::FastDownCast(scalars);
    if (gather)
    {
      in.ScalarsCopy.resize(in.CellIds.size());
      for (std::size_t i = 0; i < in.CellIds.size(); ++i)
      {
        in.ScalarsCopy[i] = static_cast<float>(scalars->GetComponent(in.CellIds[i], 0));
      }
      in.Renderer.SetScalars(in.ScalarsCopy.data(), perCell);
    }
    else if (f && f->GetNumberOfComponents() == 1)
    {
      in.Renderer.SetScalars(f->GetPointer(0), perCell);
    }
    else if (d && d->GetNumberOfComponents() == 1)
    {
      in.Renderer.SetScalars(d->GetPointer(0), perCell);
    }
    else
    {
      in.ScalarsCopy.resize(expected);
      for (vtkIdType i = 0; i < expected; ++i)
      {
        in.ScalarsCopy[i] = static_cast<float>(scalars->GetComponent(i, 0));
      }
      in.Renderer.SetScalars(in.ScalarsCopy.data(), perCell);
    }
    in.ScalarArray = scalars;
    in.ScalarTime = scalars->GetMTime();
    in.CellScalars = perCell;
  }

  // Transfer-function tables: redone only when the property or its functions changed.
  vtkVolumeProperty* property = vol->GetProperty();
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
  if (!in.FunctionValid || in.FunctionProperty != property || in.FunctionTime != functionTime)
  {
    in.FunctionValid = false;
    const double unitDistance = property->GetScalarOpacityUnitDistance(0);
    if (!(unitDistance > 0.0))
    {
      return this->Fail("ScalarOpacityUnitDistance must be positive");
    }
    std::vector<double> cx, crgb, ox, otau;
    bool clampColor = true;
    if (gray)
    {
      std::vector<double> gy;
      PiecewiseNodes(grayFunction, 1.0, cx, gy);
      for (double g : gy)
      {
        crgb.insert(crgb.end(), { g, g, g });
      }
      clampColor = grayFunction ? grayFunction->GetClamping() != 0 : true;
    }
    else
    {
      ColorNodes(color, cx, crgb);
      clampColor = color ? color->GetClamping() != 0 : true;
    }
    PiecewiseNodes(opacity, 1.0 / unitDistance, ox, otau);
    in.Function.SetColor(cx, crgb, clampColor);
    in.Function.SetAttenuation(ox, otau, opacity ? opacity->GetClamping() != 0 : true);
    if (!in.Function.Build())
    {
      return this->Fail("invalid transfer function (negative or non-finite values)");
    }
    in.Renderer.SetTransferFunction(&in.Function);
    in.FunctionProperty = property;
    in.FunctionTime = functionTime;
    in.FunctionValid = true;
    in.RebuiltFunction = true;
  }
  in.PreprocessSeconds = vtkTimerLog::GetUniversalTime() - start;
  return true;
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::FillRenderOptions(meray::RenderOptions& options)
{
  options.Mode = this->Mode == ME ? meray::TraversalMode::ME : meray::TraversalMode::EME;
  FillIntegratorOptions(
    this->Integrator, this->PreIntegrationTableSize, this->Internal->PreIntegration, options);
  options.MaxOpacity = this->MaximumOpacity;
  options.NumberOfThreads = this->NumberOfThreads;
  options.Interpolation = this->CellInterpolation == NATIVE_INTERPOLATION
    ? meray::CellInterpolation::Native
    : meray::CellInterpolation::Faces;
  options.CellTolerance = this->CellInterpolationTolerance;
  options.CellMaxDepth = this->CellMaximumSubdivisions;
  options.SkipEmptyCells = this->SkipEmptyCells != 0;
  if (this->Mode == EME)
  {
    this->Internal->Renderer.ReleaseFaceCache();
  }
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::RenderToImage(vtkVolume* vol, vtkCamera* camera, int width, int height,
  vtkFloatArray* rgba, vtkFloatArray* pathLength)
{
  Internals& in = *this->Internal;
  const double start = vtkTimerLog::GetUniversalTime();
  if (!vol || !camera || !rgba)
  {
    return this->Fail("RenderToImage needs a volume, a camera and an output array");
  }
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536)
  {
    return this->Fail("RenderToImage: image size must be in [1, 65536]");
  }
  if (!this->PrepareInput(vol))
  {
    return 0;
  }
  // Render at the sample distance, then scale up (bilinear) to the requested size.
  const int w = std::max(1, static_cast<int>(width / this->ImageSampleDistance));
  const int h = std::max(1, static_cast<int>(height / this->ImageSampleDistance));
  meray::View view;
  vtkNew<vtkMatrix4x4> projection;
  BuildView(
    camera, vol, w, h, static_cast<double>(width) / height, this->RayOffset, view, projection);
  meray::RenderOptions options;
  this->FillRenderOptions(options);
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(width) * height);
  if (pathLength)
  {
    pathLength->SetNumberOfComponents(1);
    pathLength->SetNumberOfTuples(static_cast<vtkIdType>(width) * height);
  }
  float* out = rgba->GetPointer(0);
  float* outLength = pathLength ? pathLength->GetPointer(0) : nullptr;
  // At full resolution the rays write straight into the caller's arrays; with a sample
  // distance the coarse image goes to scratch first and is scaled up below.
  const bool direct = w == width && h == height;
  std::vector<float> image(direct ? 0 : 4 * static_cast<std::size_t>(w) * h);
  std::vector<float> lengths(direct || !pathLength ? 0 : static_cast<std::size_t>(w) * h);
  if (!in.Renderer.Render(view, options, direct ? out : image.data(),
        direct ? outLength : (pathLength ? lengths.data() : nullptr)))
  {
    return this->Fail(in.Renderer.Error());
  }
  if (direct)
  {
    in.RenderSeconds = vtkTimerLog::GetUniversalTime() - start;
    return 1;
  }
  else
  {
    // Bilinear: output pixel centre (x + 0.5) * w / width - offset in rendered pixels.
    for (int y = 0; y < height; ++y)
    {
      const double fy = std::min(std::max((y + 0.5) * h / height - this->RayOffset, 0.0), h - 1.0);
      const int y0 = std::min(static_cast<int>(fy), h - 1), y1 = std::min(y0 + 1, h - 1);
      const double wy = fy - y0;
      for (int x = 0; x < width; ++x)
      {
        const double fx = std::min(std::max((x + 0.5) * w / width - this->RayOffset, 0.0), w - 1.0);
        const int x0 = std::min(static_cast<int>(fx), w - 1), x1 = std::min(x0 + 1, w - 1);
        const double wx = fx - x0;
        auto at = [&](const float* src, int comps, int c, int px, int py)
        { return src[comps * (static_cast<std::size_t>(py) * w + px) + c]; };
        for (int c = 0; c < 4; ++c)
        {
          out[4 * (static_cast<std::size_t>(y) * width + x) + c] = static_cast<float>((1 - wy) *
              ((1 - wx) * at(image.data(), 4, c, x0, y0) + wx * at(image.data(), 4, c, x1, y0)) +
            wy * ((1 - wx) * at(image.data(), 4, c, x0, y1) + wx * at(image.data(), 4, c, x1, y1)));
        }
        if (outLength)
        {
          outLength[static_cast<std::size_t>(y) * width + x] = static_cast<float>((1 - wy) *
              ((1 - wx) * at(lengths.data(), 1, 0, x0, y0) +
                wx * at(lengths.data(), 1, 0, x1, y0)) +
            wy *
              ((1 - wx) * at(lengths.data(), 1, 0, x0, y1) +
                wx * at(lengths.data(), 1, 0, x1, y1)));
        }
      }
    }
  }
  in.RenderSeconds = vtkTimerLog::GetUniversalTime() - start;
  return 1;
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  Internals& in = *this->Internal;
  const double start = vtkTimerLog::GetUniversalTime();
  if (!ren || !vol)
  {
    this->Fail("Render needs a renderer and a volume");
    return;
  }
  if (auto* alg = this->GetInputAlgorithm())
  {
    alg->UpdateWholeExtent();
  }
  if (!this->PrepareInput(vol))
  {
    return;
  }
  int width, height, originX, originY;
  ren->GetTiledSizeAndOrigin(&width, &height, &originX, &originY);
  // The distance between rays: fixed, or adjusted to the time the volume was allocated.
  float sampleDistance = this->ImageSampleDistance;
  if (this->AutoAdjustSampleDistances)
  {
    const float lo = std::min(this->MinimumImageSampleDistance, this->MaximumImageSampleDistance);
    const float hi = std::max(this->MinimumImageSampleDistance, this->MaximumImageSampleDistance);
    const double allocated = vol->GetAllocatedRenderTime();
    sampleDistance = lo;
    if (allocated > 0.0 && allocated < 1.0 && in.WindowSeconds > 0.0 &&
      in.WindowSampleDistance > 0.0f)
    {
      // Render time scales with the number of rays, 1 / distance^2.
      sampleDistance =
        static_cast<float>(in.WindowSampleDistance * std::sqrt(in.WindowSeconds / allocated));
      sampleDistance = std::min(hi, std::max(lo, sampleDistance));
    }
  }
  in.WindowSampleDistance = sampleDistance;
  const int w = std::max(1, static_cast<int>(width / sampleDistance));
  const int h = std::max(1, static_cast<int>(height / sampleDistance));
  meray::View view;
  vtkNew<vtkMatrix4x4> projection;
  BuildView(ren->GetActiveCamera(), vol, w, h, static_cast<double>(width) / height, this->RayOffset,
    view, projection);

  // Opaque geometry: rays stop at the z-buffer depth, converted to the core's depth t.
  meray::RenderOptions options;
  const bool intermix = this->IntermixIntersectingGeometry && ren->GetNumberOfPropsRendered() > 0;
  if (intermix)
  {
    float* zbuffer = ren->GetRenderWindow()->GetZbufferData(
      originX, originY, originX + width - 1, originY + height - 1);
    if (zbuffer)
    {
      in.DepthLimit.resize(static_cast<std::size_t>(w) * h);
      const double* p = projection->GetData();
      for (int j = 0; j < h; ++j)
      {
        const int y =
          std::min(height - 1, static_cast<int>((j + this->RayOffset) * sampleDistance));
        for (int i = 0; i < w; ++i)
        {
          const int x =
            std::min(width - 1, static_cast<int>((i + this->RayOffset) * sampleDistance));
          in.DepthLimit[static_cast<std::size_t>(j) * w + i] =
            WindowDepthToT(zbuffer[static_cast<std::size_t>(y) * width + x], p,
              view.Type == meray::Projection::Parallel);
        }
      }
      delete[] zbuffer;
      options.DepthLimit = in.DepthLimit.data();
    }
  }
  this->FillRenderOptions(options);
  in.ImageF.resize(4 * static_cast<std::size_t>(w) * h);
  if (!in.Renderer.Render(view, options, in.ImageF.data(), nullptr))
  {
    this->Fail(in.Renderer.Error());
    return;
  }

  // The display helper wants unsigned char RGBA in a power-of-two texture (at least 32).
  int memory[2] = { 32, 32 };
  while (memory[0] < w)
  {
    memory[0] *= 2;
  }
  while (memory[1] < h)
  {
    memory[1] *= 2;
  }
  in.Image.assign(4 * static_cast<std::size_t>(memory[0]) * memory[1], 0);
  for (int j = 0; j < h; ++j)
  {
    for (int i = 0; i < w; ++i)
    {
      const float* src = in.ImageF.data() + 4 * (static_cast<std::size_t>(j) * w + i);
      unsigned char* dst = in.Image.data() + 4 * (static_cast<std::size_t>(j) * memory[0] + i);
      for (int c = 0; c < 4; ++c)
      {
        dst[c] =
          static_cast<unsigned char>(std::min(255.0f, std::max(0.0f, src[c] * 255.0f + 0.5f)));
      }
    }
  }
  int viewportSize[2] = { w, h };
  int inUse[2] = { w, h };
  int origin[2] = { 0, 0 };
  // Like VTK's ray-cast mapper: with geometry, draw the image at the volume's nearest depth.
  float depth = -1.0f;
  if (intermix)
  {
    double bounds[6];
    vol->GetBounds(bounds);
    vtkNew<vtkMatrix4x4> worldToNdc;
    const double aspect = static_cast<double>(width) / height;
    vtkMatrix4x4::Multiply4x4(
      ren->GetActiveCamera()->GetProjectionTransformMatrix(aspect, 0.0, 1.0),
      ren->GetActiveCamera()->GetViewTransformMatrix(), worldToNdc);
    double minimum = 1.0;
    for (int k = 0; k < 8; ++k)
    {
      double corner[4] = { bounds[k & 1], bounds[2 + ((k >> 1) & 1)], bounds[4 + ((k >> 2) & 1)],
        1.0 };
      double out[4];
      worldToNdc->MultiplyPoint(corner, out);
      if (out[3] != 0.0)
      {
        minimum = std::min(minimum, out[2] / out[3]);
      }
    }
    depth = static_cast<float>(std::max(0.0, minimum));
  }
  this->ImageDisplayHelper->RenderTexture(
    vol, ren, memory, viewportSize, inUse, origin, depth, in.Image.data());
  in.RenderSeconds = vtkTimerLog::GetUniversalTime() - start;
  in.WindowSeconds = in.RenderSeconds;
}

//------------------------------------------------------------------------------
const char* vtkMERayVolumeMapper::GetLastErrorMessage()
{
  return this->Internal->Error.c_str();
}

vtkIdType vtkMERayVolumeMapper::GetLastRayCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().Rays);
}
vtkIdType vtkMERayVolumeMapper::GetLastEntryCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().Entries);
}
vtkIdType vtkMERayVolumeMapper::GetLastStepCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().Steps);
}
vtkIdType vtkMERayVolumeMapper::GetLastLostRayCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().LostRays);
}
vtkIdType vtkMERayVolumeMapper::GetLastPredicateCount()
{
  return static_cast<vtkIdType>(
    this->Internal->Renderer.GetLastFrameStatistics().Predicates.Evaluations);
}
vtkIdType vtkMERayVolumeMapper::GetLastExactPredicateCount()
{
  return static_cast<vtkIdType>(
    this->Internal->Renderer.GetLastFrameStatistics().Predicates.ExactCalls);
}

vtkIdType vtkMERayVolumeMapper::GetLastCellPieceCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().CellPieces);
}

vtkIdType vtkMERayVolumeMapper::GetLastInverseMapFailureCount()
{
  return static_cast<vtkIdType>(
    this->Internal->Renderer.GetLastFrameStatistics().InverseMapFailures);
}
bool vtkMERayVolumeMapper::GetLastFrameRebuiltTopology()
{
  return this->Internal->RebuiltTopology;
}
bool vtkMERayVolumeMapper::GetLastFrameTransformedPoints()
{
  return this->Internal->Renderer.GetLastFrameStatistics().TransformedPoints;
}
bool vtkMERayVolumeMapper::GetLastFrameRebuiltTransferFunction()
{
  return this->Internal->RebuiltFunction;
}
bool vtkMERayVolumeMapper::GetLastFrameRebuiltVisibleCells()
{
  return this->Internal->Renderer.GetLastFrameStatistics().RebuiltVisibility;
}
vtkIdType vtkMERayVolumeMapper::GetLastVisibleCellCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().VisibleCells);
}
double vtkMERayVolumeMapper::GetLastPreprocessSeconds()
{
  return this->Internal->PreprocessSeconds;
}
double vtkMERayVolumeMapper::GetLastSetupSeconds()
{
  return this->Internal->Renderer.GetLastFrameStatistics().SetupSeconds;
}
double vtkMERayVolumeMapper::GetLastRaySeconds()
{
  return this->Internal->Renderer.GetLastFrameStatistics().RaySeconds;
}
double vtkMERayVolumeMapper::GetLastRenderSeconds()
{
  return this->Internal->RenderSeconds;
}

vtkTypeInt64 vtkMERayVolumeMapper::GetNeighborBytes()
{
  return static_cast<vtkTypeInt64>(
    this->Internal->Mesh.GetNeighborBytes() + this->Internal->Mesh.GetBoundaryFaceBytes());
}
vtkIdType vtkMERayVolumeMapper::CountTangledCells(vtkDataArray* points)
{
  Internals& in = *this->Internal;
  const std::int64_t* counts = in.Mesh.GetShapeCounts();
  if (counts[meray::ShapeHexahedron - meray::ShapeTetra] +
      counts[meray::ShapeVoxel - meray::ShapeTetra] ==
    0)
  {
    return 0;
  }
  auto orient = [](const double* a, const double* b, const double* c, const double* d)
  { return meray::Orient3DSign(a, b, c, d); };
  vtkIdType tangled = 0;
  for (std::int64_t c = 0; c < in.Mesh.GetNumberOfCells(); ++c)
  {
    const int shape = in.Mesh.GetCellShape(c);
    if (shape != meray::ShapeHexahedron && shape != meray::ShapeVoxel)
    {
      continue;
    }
    const std::int64_t* ids = in.Mesh.GetCellPoints(c);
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

vtkIdType vtkMERayVolumeMapper::GetNumberOfTangledCells()
{
  return this->Internal->TangledCells;
}

int vtkMERayVolumeMapper::GetNeighborBytesPerFace()
{
  return this->Internal->TopologyValid ? this->Internal->Mesh.GetPackedNeighborWidth() : 0;
}
vtkTypeInt64 vtkMERayVolumeMapper::GetViewPointBytes()
{
  return static_cast<vtkTypeInt64>(this->Internal->Renderer.GetViewPointBytes());
}
vtkTypeInt64 vtkMERayVolumeMapper::GetFaceCacheBytes()
{
  return static_cast<vtkTypeInt64>(this->Internal->Renderer.GetFaceCacheBytes());
}
vtkTypeInt64 vtkMERayVolumeMapper::GetEntryListBytes()
{
  return static_cast<vtkTypeInt64>(this->Internal->Renderer.GetLastFrameStatistics().EntryBytes);
}
vtkTypeInt64 vtkMERayVolumeMapper::GetCopiedArrayBytes()
{
  const Internals& in = *this->Internal;
  return static_cast<vtkTypeInt64>(in.ConnectivityCopy.capacity() * sizeof(std::int64_t) +
    in.PointsCopy.capacity() * sizeof(double) + in.ScalarsCopy.capacity() * sizeof(float) +
    in.OffsetsCopy.capacity() * sizeof(std::int64_t) + in.ShapesCopy.capacity() +
    in.CellIds.capacity() * sizeof(vtkIdType));
}
vtkTypeInt64 vtkMERayVolumeMapper::GetPreIntegrationTableBytes()
{
  return static_cast<vtkTypeInt64>(this->Internal->PreIntegration.GetBytes());
}
vtkTypeInt64 vtkMERayVolumeMapper::GetVisibilityBytes()
{
  return static_cast<vtkTypeInt64>(this->Internal->Renderer.GetVisibilityBytes());
}
vtkTypeInt64 vtkMERayVolumeMapper::GetAuxiliaryBytes()
{
  return this->GetNeighborBytes() + this->GetViewPointBytes() + this->GetFaceCacheBytes() +
    this->GetEntryListBytes() + this->GetCopiedArrayBytes() + this->GetPreIntegrationTableBytes() +
    this->GetVisibilityBytes();
}
vtkTypeInt64 vtkMERayVolumeMapper::GetPeakTopologyBytes()
{
  return static_cast<vtkTypeInt64>(this->Internal->Mesh.GetPeakBuildBytes());
}
vtkTypeInt64 vtkMERayVolumeMapper::GetImageBytes()
{
  const Internals& in = *this->Internal;
  return static_cast<vtkTypeInt64>(in.ImageF.capacity() * sizeof(float) + in.Image.capacity() +
    in.DepthLimit.capacity() * sizeof(double));
}

vtkIdType vtkMERayVolumeMapper::GetCachedFaceCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetCachedFaceCount());
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  if (this->ImageDisplayHelper)
  {
    this->ImageDisplayHelper->ReleaseGraphicsResources(win);
  }
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << this->GetModeAsString() << "\n";
  os << indent << "Integrator: " << this->GetIntegratorAsString() << "\n";
  os << indent << "PreIntegrationTableSize: " << this->PreIntegrationTableSize << "\n";
  os << indent << "MaximumOpacity: " << this->MaximumOpacity << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "ImageSampleDistance: " << this->ImageSampleDistance << "\n";
  os << indent
     << "IntermixIntersectingGeometry: " << (this->IntermixIntersectingGeometry ? "On" : "Off")
     << "\n";
  os << indent << "RayOffset: " << this->RayOffset << "\n";
  os << indent << "AutoAdjustSampleDistances: " << this->AutoAdjustSampleDistances << "\n";
  os << indent << "MinimumImageSampleDistance: " << this->MinimumImageSampleDistance << "\n";
  os << indent << "MaximumImageSampleDistance: " << this->MaximumImageSampleDistance << "\n";
  os << indent << "CellInterpolation: " << this->GetCellInterpolationAsString() << "\n";
  os << indent << "CellInterpolationTolerance: " << this->CellInterpolationTolerance << "\n";
  os << indent << "CellMaximumSubdivisions: " << this->CellMaximumSubdivisions << "\n";
  os << indent << "NeighborBytes: " << this->GetNeighborBytes() << "\n";
  os << indent << "ViewPointBytes: " << this->GetViewPointBytes() << "\n";
  os << indent << "FaceCacheBytes: " << this->GetFaceCacheBytes() << " ("
     << this->GetCachedFaceCount() << " faces)\n";
  os << indent << "EntryListBytes: " << this->GetEntryListBytes() << "\n";
  os << indent << "CopiedArrayBytes: " << this->GetCopiedArrayBytes() << "\n";
  os << indent << "PreIntegrationTableBytes: " << this->GetPreIntegrationTableBytes() << "\n";
  os << indent << "AuxiliaryBytes: " << this->GetAuxiliaryBytes() << "\n";
  os << indent << "PeakTopologyBytes: " << this->GetPeakTopologyBytes() << "\n";
  os << indent << "ImageBytes: " << this->GetImageBytes() << "\n";
  os << indent << "LastRayCount: " << this->GetLastRayCount() << "\n";
  os << indent << "LastLostRayCount: " << this->GetLastLostRayCount() << "\n";
  os << indent << "LastRenderSeconds: " << this->GetLastRenderSeconds() << "\n";
  os << indent << "LastErrorMessage: " << this->GetLastErrorMessage() << "\n";
}
