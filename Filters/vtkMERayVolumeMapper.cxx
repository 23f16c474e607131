#include "vtkMERayVolumeMapper.h"

#include "vtkMERayCameraView.h"
#include "vtkMERayImageScaling.h"
#include "vtkMERayInputTracker.h"
#include "vtkMERayPythonLock.h"
#include "vtkMERayWindowImage.h"

#include "BoxDepths.h"
#include "PreIntegrationTable.h"
#include "QuadraticCells.h"
#include "Renderer.h"

#include "vtkCamera.h"
#include "vtkCellType.h"
#include "vtkCommand.h"
#include "vtkFloatArray.h"
#include "vtkObjectFactory.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTimerLog.h"
#include "vtkUnstructuredGrid.h"
#include "vtkVolume.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <new>
#include <sstream>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkMERayVolumeMapper);

// What the mapper keeps between frames: the core's renderer, the input it was given (with the
// change tracking that decides what a frame must redo) and the last frame's buffers.
struct vtkMERayVolumeMapper::Internals
{
  explicit Internals(vtkMERayVolumeMapper* owner)
    : Input(Renderer, owner)
  {
  }

  meray::Renderer Renderer;
  vtkMERayInputTracker Input;
  meray::PreIntegrationTable PreIntegration;
  vtkMERayWindowImage WindowImage;

  // Last frame.
  std::string Error;
  std::string BlankCause; // why the last frame was blank by construction, as warned; or empty
  std::int64_t WarnedDeclinedBytes = 0; // the declined ME records last warned of
  double PreprocessSeconds = 0.0, RenderSeconds = 0.0;
  float WindowSampleDistance = 0.0f; // of the last window render (0: none yet)
  double WindowSeconds = 0.0;        // time of the last window render
  std::vector<float> ImageF;
  std::vector<float> ImageScaled; // ImageF scaled up to the viewport (rays > 1 pixel apart)
  std::vector<double> DepthLimit;
  std::vector<double> DepthStart; // RayClipping: where each ray enters the box
  std::vector<meray::NamedStatistic> Statistics; // GetNumberOfLastStatistics' snapshot

  // Progress of the current call: the topology build, when there is one, takes
  // [0, TopologyShare] of it and the rays the rest.
  double TopologyShare = 0.5;
  bool BuiltTopology = false;
};

//------------------------------------------------------------------------------
vtkMERayVolumeMapper::vtkMERayVolumeMapper()
  : Internal(new Internals(this))
{
}

//------------------------------------------------------------------------------
vtkMERayVolumeMapper::~vtkMERayVolumeMapper() = default;

namespace
{
// A clamped setter that refuses NaN (NaN fails every comparison, so a clamp lets it through
// and the picture goes blank or wrong); true when the value changed.
template <class T>
bool SetClamped(vtkObject* self, const char* name, T& member, T value, T lo, T hi)
{
  if (std::isnan(value))
  {
    vtkErrorWithObjectMacro(self, << "Set" << name << ": NaN is not a value; " << name
                                  << " stays " << member);
    return false;
  }
  const T clamped = std::min(hi, std::max(lo, value));
  if (member == clamped)
  {
    return false;
  }
  member = clamped;
  self->Modified();
  return true;
}
}

void vtkMERayVolumeMapper::SetCellInterpolationTolerance(double tolerance)
{
  SetClamped(this, "CellInterpolationTolerance", this->CellInterpolationTolerance, tolerance,
    0.0, 1.0);
}
void vtkMERayVolumeMapper::SetMaximumOpacity(double opacity)
{
  SetClamped(this, "MaximumOpacity", this->MaximumOpacity, opacity, 0.0, 1.0);
}
void vtkMERayVolumeMapper::SetImageSampleDistance(float distance)
{
  SetClamped(this, "ImageSampleDistance", this->ImageSampleDistance, distance, 0.1f, 100.0f);
}
void vtkMERayVolumeMapper::SetMinimumImageSampleDistance(float distance)
{
  SetClamped(
    this, "MinimumImageSampleDistance", this->MinimumImageSampleDistance, distance, 0.1f, 100.0f);
}
void vtkMERayVolumeMapper::SetMaximumImageSampleDistance(float distance)
{
  SetClamped(
    this, "MaximumImageSampleDistance", this->MaximumImageSampleDistance, distance, 0.1f, 100.0f);
}
void vtkMERayVolumeMapper::SetRayOffset(double offset)
{
  SetClamped(this, "RayOffset", this->RayOffset, offset, 0.0, 1.0);
}
void vtkMERayVolumeMapper::SetRayClipBox(
  double xmin, double xmax, double ymin, double ymax, double zmin, double zmax)
{
  const double bounds[6] = { xmin, xmax, ymin, ymax, zmin, zmax };
  this->SetRayClipBox(bounds);
}
void vtkMERayVolumeMapper::SetRayClipBox(const double bounds[6])
{
  // Infinite faces are allowed (a face pushed out of the way); NaN bounds clip nothing sensibly.
  if (std::any_of(bounds, bounds + 6, [](double b) { return std::isnan(b); }))
  {
    vtkErrorMacro(<< "SetRayClipBox: NaN is not a bound; the box stays as it was");
    return;
  }
  if (!std::equal(bounds, bounds + 6, this->RayClipBox))
  {
    std::copy(bounds, bounds + 6, this->RayClipBox);
    this->Modified();
  }
}

//------------------------------------------------------------------------------
const char* vtkMERayVolumeMapper::GetModeAsString()
{
  return this->Mode == ME ? "ME" : "EME";
}

//------------------------------------------------------------------------------
const char* vtkMERayVolumeMapper::GetCellOrderAsString()
{
  switch (this->CellOrder)
  {
    case CELL_ORDER_INPUT:
      return "Input";
    case CELL_ORDER_SPACE_FILLING:
      return "SpaceFilling";
    default:
      return "Auto";
  }
}

//------------------------------------------------------------------------------
bool vtkMERayVolumeMapper::GetCellsReordered()
{
  return this->Internal->Input.GetCellsReordered();
}

//------------------------------------------------------------------------------
double vtkMERayVolumeMapper::GetCellSpread()
{
  return this->Internal->Input.GetCellSpread();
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
int vtkMERayVolumeMapper::GetCellTypeDimension(int type)
{
  // vtkCellType.h's ids: 0-16 linear, 21-37 quadratic and cubic, 41-42 point sets and
  // polyhedra, 51-56 parametric, 60-67 higher order, 68-74 Lagrange, 75-81 Bezier.
  static const signed char dimensions[82] = {
    0, 0, 0, 1, 1, 2, 2, 2, 2, 2,     // empty, vertex, poly vertex, line, poly line, 2D
    3, 3, 3, 3, 3, 3, 3,              // tetra, voxel, hexahedron, wedge, pyramid, prisms
    -1, -1, -1, -1,                   // 17-20
    1, 2, 2, 3, 3, 3, 3, 2, 3, 2,     // 21-30 quadratic
    3, 3, 3, 2, 1, 2, 3,              // 31-37
    -1, -1, -1,                       // 38-40
    3, 3,                             // convex point set, polyhedron
    -1, -1, -1, -1, -1, -1, -1, -1,   // 43-50
    1, 2, 2, 2, 3, 3,                 // 51-56 parametric
    -1, -1, -1,                       // 57-59
    1, 2, 2, 2, 3, 3, 3, 3,           // 60-67 higher order
    1, 2, 2, 3, 3, 3, 3,              // 68-74 Lagrange
    1, 2, 2, 3, 3, 3, 3               // 75-81 Bezier
  };
  return type >= 0 && type < 82 ? dimensions[type] : -1;
}

//------------------------------------------------------------------------------
vtkIdType vtkMERayVolumeMapper::GetNumberOfCellsOfType(int type)
{
  if (!this->Internal->Input.HasTopology() || type < VTK_TETRA || type > VTK_HEXAGONAL_PRISM)
  {
    return 0;
  }
  return static_cast<vtkIdType>(this->Internal->Input.GetMesh().GetShapeCounts()[type - VTK_TETRA]);
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::GetNumberOfLinearPieces(int type)
{
  int count, nodes;
  return meray::GetLinearPieces(type, count, nodes) ? count : 0;
}

//------------------------------------------------------------------------------
vtkIdType vtkMERayVolumeMapper::GetNumberOfSubdividedCellsOfType(int type)
{
  return this->Internal->Input.HasTopology() ? this->Internal->Input.GetNumberOfSubdividedCells(type)
                                             : 0;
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
} // namespace

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::ComputeMeshStatistics(vtkIdType counts[5])
{
  return this->Guard("ComputeMeshStatistics", 0, 0, [&] { return this->MeshStatistics(counts); });
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::MeshStatistics(vtkIdType counts[5])
{
  if (auto* alg = this->GetInputAlgorithm())
  {
    alg->UpdateWholeExtent();
  }
  this->BeginProgress(1.0);
  // Topology only: scalars and the transfer function are not needed for counts.
  if (!this->PrepareInput(nullptr))
  {
    return 0;
  }
  const meray::MeshStatistics stats = this->Internal->Input.GetMesh().ComputeStatistics();
  counts[0] = stats.Points;
  counts[1] = stats.BoundaryPoints;
  counts[2] = stats.Faces;
  counts[3] = stats.BoundaryFaces;
  counts[4] = stats.Cells;
  return 1;
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::Fail(const std::string& message)
{
  this->Internal->Error = message;
  vtkErrorMacro(<< message);
  return 0;
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::BeginProgress(double topologyShare)
{
  Internals& in = *this->Internal;
  // As VTK's executives do before RequestData: a new call starts unaborted, at 0.
  this->AbortExecute = 0;
  this->Progress = 0.0;
  in.TopologyShare = topologyShare;
  in.BuiltTopology = false;
  if (!this->HasObserver(vtkCommand::ProgressEvent))
  {
    in.Input.SetTopologyProgress(nullptr);
    return;
  }
  in.Input.SetTopologyProgress(
    [this](double fraction)
    {
      const vtkMERayPythonLock::Taken python; // observers may be Python
      Internals& state = *this->Internal;
      if (!state.BuiltTopology)
      {
        state.BuiltTopology = true;
        this->SetProgressText("Building the topology");
      }
      this->UpdateProgress(state.TopologyShare * fraction);
      return !this->AbortExecute;
    });
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::SetRayProgress(meray::RenderOptions& options)
{
  if (!this->HasObserver(vtkCommand::ProgressEvent))
  {
    return;
  }
  const double start = this->Internal->BuiltTopology ? this->Internal->TopologyShare : 0.0;
  this->SetProgressText("Casting rays");
  options.Progress = [this, start](double fraction)
  {
    const vtkMERayPythonLock::Taken python; // observers may be Python
    this->UpdateProgress(start + (1.0 - start) * fraction);
    return !this->AbortExecute;
  };
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::FailOrAbort(const std::string& message)
{
  if (!this->AbortExecute)
  {
    return this->Fail(message);
  }
  // Asked for, so not an error: no ErrorEvent, only the message.
  this->Internal->Error = "the render was aborted (AbortExecute set by an observer)";
  return 0;
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::WarnIfRaysDropped()
{
  const meray::FrameStatistics& stats = this->Internal->Renderer.GetLastFrameStatistics();
  const std::int64_t missing = std::max<std::int64_t>(stats.MissingRays, 0);
  if (stats.LostRays > 0 || missing > 0)
  {
    vtkWarningMacro(<< "this image is incomplete: " << stats.LostRays
                    << " rays lost in the mesh and " << missing
                    << " covered pixels never walked (their pixels are wrong; "
                    << "please report the scene)");
  }
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::WarnAboutLastFrame()
{
  this->WarnIfRaysDropped();
  this->WarnIfRecordsDeclined();
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::WarnIfRecordsDeclined()
{
  const std::int64_t declined =
    this->Internal->Renderer.GetLastFrameStatistics().DeclinedRecordBytes;
  // Once for a mesh (its declined size), whatever EME frames come in between.
  if (declined > 0 && declined != this->Internal->WarnedDeclinedBytes)
  {
    this->Internal->WarnedDeclinedBytes = declined;
    std::ostringstream gib;
    gib << std::fixed << std::setprecision(2) << static_cast<double>(declined) / (1 << 30);
    vtkWarningMacro(<< "ME mode: this mesh's records would take " << gib.str() << " GiB, more than "
                    << (this->RecordMemoryLimit >= 0 ? "RecordMemoryLimit allows"
                                                     : "three quarters of the memory available")
                    << ": ME walks the mesh's own arrays as EME does (the same image, at EME's "
                       "speed)");
  }
}

//------------------------------------------------------------------------------
bool vtkMERayVolumeMapper::CheckView(vtkCamera* camera, vtkVolume* vol, bool& blank)
{
  std::string error, cause;
  if (!vtkMERayCameraView::Diagnose(camera, vol, error, cause))
  {
    return this->Fail(error);
  }
  if (cause.empty() && this->Internal->Input.IsFlat())
  {
    cause = "all " + std::to_string(this->Internal->Input.GetMesh().GetNumberOfCells()) +
      " cells of the input grid have zero volume (the points of each lie in one plane, or all "
      "at one place): there is no inside to integrate, so the image is blank";
  }
  if (cause.empty() && this->MaximumOpacity == 0.0)
  {
    cause = "MaximumOpacity is 0: every ray stops before it takes any colour, so the image is "
            "blank";
  }
  blank = !cause.empty();
  if (cause != this->Internal->BlankCause)
  {
    if (blank)
    {
      vtkWarningMacro(<< cause);
    }
    this->Internal->BlankCause = cause;
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkMERayVolumeMapper::PrepareInput(vtkVolume* vol)
{
  Internals& in = *this->Internal;
  vtkMERayInputTracker& tracker = in.Input;
  in.Error.clear();
  tracker.BeginFrame(this->NumberOfThreads);
  const double start = vtkTimerLog::GetUniversalTime();
  vtkUnstructuredGrid* input = vtkUnstructuredGrid::SafeDownCast(this->GetInput());
  if (!input)
  {
    return this->Fail(
      this->GetInput() ? "the input is not a vtkUnstructuredGrid" : "no input grid");
  }
  if (input->GetNumberOfCells() == 0 || input->GetNumberOfPoints() == 0)
  {
    return this->Fail("the input grid is empty (no cells or no points)");
  }
  bool ok = tracker.UpdateTopology(input, this->PackNeighbors != 0, this->CellOrder) &&
    tracker.UpdatePoints(input);
  if (ok && vol)
  {
    ok = tracker.UpdateScalars(
           input, this->ScalarMode, this->ArrayAccessMode, this->ArrayId, this->ArrayName) &&
      tracker.UpdateTransferFunction(vol->GetProperty());
    if (ok)
    {
      tracker.WarnIfFieldIsInvisible();
    }
  }
  if (!ok)
  {
    return this->FailOrAbort(tracker.GetError());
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
  options.Vectorized = this->Vectorized != 0;
  options.WideVectors = this->WideVectors != 0;
  options.CountMissingRays = this->CountMissingRays != 0;
  options.RecordMemoryLimit = this->RecordMemoryLimit;
}

//------------------------------------------------------------------------------
bool vtkMERayVolumeMapper::ClipRays(
  const vtkMERayCameraView& view, std::vector<double>& depthLimit, meray::RenderOptions& options)
{
  Internals& in = *this->Internal;
  if (!this->RayClipping)
  {
    std::vector<double>().swap(in.DepthStart);
    return true;
  }
  const meray::View& frame = view.GetView();
  const std::size_t pixels = static_cast<std::size_t>(frame.Width) * frame.Height;
  if (!options.DepthLimit)
  {
    depthLimit.assign(pixels, std::numeric_limits<double>::infinity());
  }
  in.DepthStart.resize(pixels);
  // The box in the frame of the points the core holds (relative to their centre, far out).
  double box[6];
  const double* origin = in.Input.GetPointsOrigin();
  for (int k = 0; k < 6; ++k)
  {
    box[k] = this->RayClipBox[k] - (origin ? origin[k / 2] : 0.0);
  }
  if (!meray::ComputeBoxDepths(frame, box, in.DepthStart.data(), depthLimit.data()))
  {
    this->Fail("RayClipping: the view transform cannot be inverted");
    return false;
  }
  options.DepthStart = in.DepthStart.data();
  options.DepthLimit = depthLimit.data();
  return true;
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::RenderToImage(vtkVolume* vol, vtkCamera* camera, int width, int height,
  vtkFloatArray* rgba, vtkFloatArray* pathLength)
{
  return this->Guard("RenderToImage", width, height,
    [&] { return this->RenderImage(vol, camera, width, height, rgba, pathLength); });
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::ComputeRayView(
  vtkVolume* vol, vtkCamera* camera, int width, int height, double view[25])
{
  return this->Guard("ComputeRayView", width, height,
    [&] { return this->RayView(vol, camera, width, height, view); });
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::RayView(
  vtkVolume* vol, vtkCamera* camera, int width, int height, double view[25])
{
  if (!vol || !camera)
  {
    return this->Fail("ComputeRayView needs a volume and a camera");
  }
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536)
  {
    return this->Fail("ComputeRayView: image size must be in [1, 65536]");
  }
  if (auto* alg = this->GetInputAlgorithm())
  {
    alg->UpdateWholeExtent();
  }
  bool blank = false;
  if (!this->PrepareInput(vol) || !this->CheckView(camera, vol, blank))
  {
    return 0;
  }
  // As RenderImage builds it.
  const int w = std::max(1, static_cast<int>(width / this->ImageSampleDistance));
  const int h = std::max(1, static_cast<int>(height / this->ImageSampleDistance));
  const double* origin = this->Internal->Input.GetPointsOrigin();
  const vtkMERayCameraView cameraView(
    camera, vol, w, h, static_cast<double>(width) / height, this->RayOffset, origin);
  const meray::View& v = cameraView.GetView();
  view[0] = v.Type == meray::Projection::Perspective ? 1.0 : 0.0;
  view[1] = v.X0;
  view[2] = v.DX;
  view[3] = v.Y0;
  view[4] = v.DY;
  view[5] = v.PixelOffset;
  std::copy(v.DataToView, v.DataToView + 16, view + 6);
  for (int a = 0; a < 3; ++a)
  {
    view[22 + a] = origin ? origin[a] : 0.0;
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::RenderImage(vtkVolume* vol, vtkCamera* camera, int width, int height,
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
  // As Render() does: an input connection's pipeline is brought up to date first.
  if (auto* alg = this->GetInputAlgorithm())
  {
    alg->UpdateWholeExtent();
  }
  this->BeginProgress(0.5);
  bool blank = false;
  if (!this->PrepareInput(vol) || !this->CheckView(camera, vol, blank))
  {
    return 0;
  }
  // Rays are ImageSampleDistance pixels apart; a coarser image is scaled up to the size asked.
  const int w = std::max(1, static_cast<int>(width / this->ImageSampleDistance));
  const int h = std::max(1, static_cast<int>(height / this->ImageSampleDistance));
  const vtkMERayCameraView view(camera, vol, w, h, static_cast<double>(width) / height,
    this->RayOffset, in.Input.GetPointsOrigin());
  meray::RenderOptions options;
  this->FillRenderOptions(options);
  std::vector<double> depthLimit;
  if (!this->ClipRays(view, depthLimit, options))
  {
    return 0;
  }
  this->SetRayProgress(options);
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(width) * height);
  if (pathLength)
  {
    pathLength->SetNumberOfComponents(1);
    pathLength->SetNumberOfTuples(static_cast<vtkIdType>(width) * height);
  }
  // A VTK array that cannot allocate says so and stays empty: never write through it.
  const vtkIdType pixels = static_cast<vtkIdType>(width) * height;
  if (rgba->GetNumberOfTuples() != pixels ||
    (pathLength && pathLength->GetNumberOfTuples() != pixels))
  {
    throw std::bad_alloc();
  }
  float* out = rgba->GetPointer(0);
  float* outLength = pathLength ? pathLength->GetPointer(0) : nullptr;
  if (blank)
  {
    std::fill(out, out + 4 * pixels, 0.0f);
    if (outLength)
    {
      std::fill(outLength, outLength + pixels, 0.0f);
    }
    in.RenderSeconds = vtkTimerLog::GetUniversalTime() - start;
    return 1;
  }
  // At full resolution the rays write straight into the caller's arrays.
  const bool direct = w == width && h == height;
  std::vector<float> image(direct ? 0 : 4 * static_cast<std::size_t>(w) * h);
  std::vector<float> lengths(direct || !pathLength ? 0 : static_cast<std::size_t>(w) * h);
  bool rendered;
  {
    const vtkMERayPythonLock::Released python;
    rendered = in.Renderer.Render(view.GetView(), options, direct ? out : image.data(),
      direct ? outLength : (pathLength ? lengths.data() : nullptr));
  }
  if (!rendered)
  {
    return this->FailOrAbort(in.Renderer.Error());
  }
  this->WarnAboutLastFrame();
  if (!direct)
  {
    vtkMERayImageScaling::Bilinear(image.data(), w, h, 4, this->RayOffset, out, width, height);
    if (outLength)
    {
      vtkMERayImageScaling::Bilinear(
        lengths.data(), w, h, 1, this->RayOffset, outLength, width, height);
    }
  }
  in.RenderSeconds = vtkTimerLog::GetUniversalTime() - start;
  return 1;
}

//------------------------------------------------------------------------------
float vtkMERayVolumeMapper::ComputeWindowSampleDistance(vtkVolume* vol)
{
  const Internals& in = *this->Internal;
  if (!this->AutoAdjustSampleDistances)
  {
    return this->ImageSampleDistance;
  }
  const float lo = std::min(this->MinimumImageSampleDistance, this->MaximumImageSampleDistance);
  const float hi = std::max(this->MinimumImageSampleDistance, this->MaximumImageSampleDistance);
  const double allocated = vol->GetAllocatedRenderTime();
  if (allocated > 0.0 && allocated < 1.0 && in.WindowSeconds > 0.0 &&
    in.WindowSampleDistance > 0.0f)
  {
    // Render time scales with the number of rays, 1 / distance^2.
    const float adjusted =
      static_cast<float>(in.WindowSampleDistance * std::sqrt(in.WindowSeconds / allocated));
    return std::min(hi, std::max(lo, adjusted));
  }
  return lo;
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  int width = 0, height = 0;
  if (ren)
  {
    int originX, originY;
    ren->GetTiledSizeAndOrigin(&width, &height, &originX, &originY);
  }
  this->Guard("Render", width, height,
    [&]
    {
      this->RenderWindow(ren, vol);
      return 1;
    });
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::RenderWindow(vtkRenderer* ren, vtkVolume* vol)
{
  Internals& in = *this->Internal;
  const double start = vtkTimerLog::GetUniversalTime();
  if (!ren || !vol)
  {
    this->Fail("Render needs a renderer and a volume");
    return;
  }
  // Before anything that may report progress (the input's update, the topology, the rays);
  // every way out sets the window's GL state back (Draw() does it first, the guard then none).
  in.WindowImage.Capture(ren);
  struct RestoreOnExit
  {
    vtkMERayWindowImage& Image;
    ~RestoreOnExit() { this->Image.Restore(); }
  } restoreOnExit{ in.WindowImage };
  if (auto* alg = this->GetInputAlgorithm())
  {
    alg->UpdateWholeExtent();
  }
  this->BeginProgress(0.5);
  bool blank = false;
  if (!this->PrepareInput(vol) || !this->CheckView(ren->GetActiveCamera(), vol, blank) || blank)
  {
    return;
  }
  int width, height, originX, originY;
  ren->GetTiledSizeAndOrigin(&width, &height, &originX, &originY);
  if (width <= 0 || height <= 0)
  {
    return; // a viewport of no area: nothing to draw, nothing wrong
  }
  const float sampleDistance = this->ComputeWindowSampleDistance(vol);
  in.WindowSampleDistance = sampleDistance;
  const int w = std::max(1, static_cast<int>(width / sampleDistance));
  const int h = std::max(1, static_cast<int>(height / sampleDistance));
  const double aspect = static_cast<double>(width) / height;
  const vtkMERayCameraView view(
    ren->GetActiveCamera(), vol, w, h, aspect, this->RayOffset, in.Input.GetPointsOrigin());

  meray::RenderOptions options;
  const bool geometry = ren->GetNumberOfPropsRendered() > 0;
  if (geometry && this->IntermixIntersectingGeometry)
  {
    float* zbuffer = ren->GetRenderWindow()->GetZbufferData(
      originX, originY, originX + width - 1, originY + height - 1);
    if (zbuffer)
    {
      view.ComputeDepthLimits(zbuffer, width, height, sampleDistance, in.DepthLimit);
      delete[] zbuffer;
      options.DepthLimit = in.DepthLimit.data();
    }
  }
  this->FillRenderOptions(options);
  if (!options.DepthLimit)
  {
    std::vector<double>().swap(in.DepthLimit);
  }
  if (!this->ClipRays(view, in.DepthLimit, options))
  {
    return;
  }
  this->SetRayProgress(options);
  in.ImageF.resize(4 * static_cast<std::size_t>(w) * h);
  bool rendered;
  {
    const vtkMERayPythonLock::Released python;
    rendered = in.Renderer.Render(view.GetView(), options, in.ImageF.data(), nullptr);
  }
  if (!rendered)
  {
    this->FailOrAbort(in.Renderer.Error());
    return;
  }
  this->WarnAboutLastFrame();

  // Scaled up as RenderToImage() does, not by the display's filter, so that the window shows the
  // same picture.
  const std::vector<float>* image = &in.ImageF;
  if (w != width || h != height)
  {
    in.ImageScaled.resize(4 * static_cast<std::size_t>(width) * height);
    vtkMERayImageScaling::Bilinear(
      in.ImageF.data(), w, h, 4, this->RayOffset, in.ImageScaled.data(), width, height);
    image = &in.ImageScaled;
  }
  else
  {
    std::vector<float>().swap(in.ImageScaled);
  }
  // With geometry the image is depth-tested at the volume's nearest depth, so that geometry
  // wholly in front hides it, intermixed or not (the depth limits stop the rays at the rest).
  const float depth = geometry
    ? vtkMERayCameraView::NearestWindowDepth(ren->GetActiveCamera(), vol, aspect)
    : -1.0f;
  std::string error;
  if (!in.WindowImage.Draw(ren, image->data(), width, height, depth, error))
  {
    this->Fail(error);
    return;
  }
  in.RenderSeconds = vtkTimerLog::GetUniversalTime() - start;
  in.WindowSeconds = in.RenderSeconds;
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::Guard(
  const char* call, int width, int height, const std::function<int()>& body)
{
  try
  {
    return body();
  }
  catch (const std::bad_alloc&)
  {
    // Whatever was half-built is rebuilt by the next call (the topology is marked invalid
    // before it is built, the frame's buffers are resized again).
    std::ostringstream message;
    message << call << ": out of memory";
    const vtkIdType cells = this->GetInput() ? this->GetInput()->GetNumberOfCells() : 0;
    if (cells > 0)
    {
      message << (width > 0 ? " rendering " : " building the topology of ") << cells << " cells";
    }
    if (width > 0 && height > 0)
    {
      const double gib = 16.0 * width * height / (1024.0 * 1024.0 * 1024.0);
      message << " at " << width << " x " << height << " (the image alone takes "
              << std::setprecision(gib < 10 ? 2 : 3) << gib << " GiB of float RGBA";
      if (this->ImageSampleDistance < 1.0f)
      {
        const double rays = (width / this->ImageSampleDistance) * (height / this->ImageSampleDistance);
        message << ", and its rays, ImageSampleDistance " << this->ImageSampleDistance
                << " apart, " << std::setprecision(3) << 16.0 * rays / (1024.0 * 1024.0 * 1024.0)
                << " GiB more";
      }
      message << "; the topology and the rays need more)";
    }
    return this->Fail(message.str());
  }
  catch (const std::exception& e)
  {
    return this->Fail(std::string(call) + ": " + e.what());
  }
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
const char* vtkMERayVolumeMapper::GetLastWalkPath()
{
  return meray::WalkPathName(this->Internal->Renderer.GetLastFrameStatistics().Walk);
}
const char* vtkMERayVolumeMapper::GetLastScalarWalkReason()
{
  return meray::ScalarWalkReasonName(
    this->Internal->Renderer.GetLastFrameStatistics().ScalarReason);
}
vtkIdType vtkMERayVolumeMapper::GetLastVectorStepCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().Vector.Steps);
}
vtkIdType vtkMERayVolumeMapper::GetLastVectorExactStepCount()
{
  return static_cast<vtkIdType>(
    this->Internal->Renderer.GetLastFrameStatistics().Vector.ExactSteps);
}
vtkIdType vtkMERayVolumeMapper::GetLastVectorLaneCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().Vector.Lanes);
}
vtkIdType vtkMERayVolumeMapper::GetLastVectorHandBackCount(int reason)
{
  const meray::VectorWalkStatistics& v = this->Internal->Renderer.GetLastFrameStatistics().Vector;
  const std::uint64_t counts[] = { 0, v.LeftCells, v.Lost, v.Opaque, v.Budget, v.EntryAhead,
    v.DepthLimit };
  return reason >= 1 && reason <= 6 ? static_cast<vtkIdType>(counts[reason]) : 0;
}
vtkIdType vtkMERayVolumeMapper::GetLastVectorIntegrationCount(int reason)
{
  const meray::VectorWalkStatistics& v = this->Internal->Renderer.GetLastFrameStatistics().Vector;
  constexpr int reasons = sizeof(v.Integrations) / sizeof(v.Integrations[0]);
  return reason >= 0 && reason < reasons ? static_cast<vtkIdType>(v.Integrations[reason]) : 0;
}
vtkIdType vtkMERayVolumeMapper::GetLastLostRayCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().LostRays);
}
vtkTypeInt64 vtkMERayVolumeMapper::GetLastDeclinedRecordBytes()
{
  return static_cast<vtkTypeInt64>(
    this->Internal->Renderer.GetLastFrameStatistics().DeclinedRecordBytes);
}
vtkIdType vtkMERayVolumeMapper::GetLastMissingRayCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetLastFrameStatistics().MissingRays);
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
  return this->Internal->Input.GetRebuiltTopology();
}
bool vtkMERayVolumeMapper::GetLastFrameTransformedPoints()
{
  return this->Internal->Renderer.GetLastFrameStatistics().TransformedPoints;
}
bool vtkMERayVolumeMapper::GetLastFrameRebuiltTransferFunction()
{
  return this->Internal->Input.GetRebuiltTransferFunction();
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
double vtkMERayVolumeMapper::GetLastCellConversionSeconds()
{
  return this->Internal->Input.GetCellSeconds();
}
double vtkMERayVolumeMapper::GetLastTopologySeconds()
{
  return this->Internal->Input.GetTopologySeconds();
}
double vtkMERayVolumeMapper::GetLastArraySeconds()
{
  return this->Internal->Input.GetArraySeconds();
}
double vtkMERayVolumeMapper::GetLastViewSeconds()
{
  return this->Internal->Renderer.GetLastFrameStatistics().ViewSeconds;
}
double vtkMERayVolumeMapper::GetLastVisibilitySeconds()
{
  return this->Internal->Renderer.GetLastFrameStatistics().VisibilitySeconds;
}
double vtkMERayVolumeMapper::GetLastFrontFaceSeconds()
{
  return this->Internal->Renderer.GetLastFrameStatistics().FrontFaceSeconds;
}
double vtkMERayVolumeMapper::GetLastMissingRaySeconds()
{
  return this->Internal->Renderer.GetLastFrameStatistics().MissingRaySeconds;
}

vtkTypeInt64 vtkMERayVolumeMapper::GetNeighborBytes()
{
  const meray::UnstructuredMesh& mesh = this->Internal->Input.GetMesh();
  return static_cast<vtkTypeInt64>(mesh.GetNeighborBytes() + mesh.GetBoundaryFaceBytes());
}
vtkIdType vtkMERayVolumeMapper::GetNumberOfTangledCells()
{
  return this->Internal->Input.GetNumberOfTangledCells();
}

int vtkMERayVolumeMapper::GetNeighborBytesPerFace()
{
  const vtkMERayInputTracker& input = this->Internal->Input;
  return input.HasTopology() ? input.GetMesh().GetPackedNeighborWidth() : 0;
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
  return static_cast<vtkTypeInt64>(this->Internal->Input.GetCopiedBytes());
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
  return static_cast<vtkTypeInt64>(this->Internal->Input.GetMesh().GetPeakBuildBytes());
}
vtkTypeInt64 vtkMERayVolumeMapper::GetImageBytes()
{
  const Internals& in = *this->Internal;
  return static_cast<vtkTypeInt64>(
    (in.ImageF.capacity() + in.ImageScaled.capacity()) * sizeof(float) +
    (in.DepthLimit.capacity() + in.DepthStart.capacity()) * sizeof(double));
}

//------------------------------------------------------------------------------
int vtkMERayVolumeMapper::GetNumberOfLastStatistics()
{
  std::vector<meray::NamedStatistic>& r = this->Internal->Statistics;
  r.clear();
  meray::ListFrameStatistics(this->Internal->Renderer.GetLastFrameStatistics(), r);
  using Kind = meray::StatisticKind;
  auto add = [&r](const char* name, Kind kind, double value) { r.push_back({ name, kind, value }); };
  add("rebuilt_topology", Kind::Flag, this->GetLastFrameRebuiltTopology());
  add("cells_reordered", Kind::Flag, this->GetCellsReordered());
  add("cell_spread", Kind::Ratio, this->GetCellSpread());
  add("rebuilt_transfer_function", Kind::Flag, this->GetLastFrameRebuiltTransferFunction());
  add("seconds.preprocess", Kind::Seconds, this->GetLastPreprocessSeconds());
  add("seconds.cells", Kind::Seconds, this->GetLastCellConversionSeconds());
  add("seconds.topology", Kind::Seconds, this->GetLastTopologySeconds());
  add("seconds.arrays", Kind::Seconds, this->GetLastArraySeconds());
  add("seconds.total", Kind::Seconds, this->GetLastRenderSeconds());
  add("bytes.neighbors", Kind::Bytes, static_cast<double>(this->GetNeighborBytes()));
  add("bytes.view_points", Kind::Bytes, static_cast<double>(this->GetViewPointBytes()));
  add("bytes.face_cache", Kind::Bytes, static_cast<double>(this->GetFaceCacheBytes()));
  add("bytes.copied_arrays", Kind::Bytes, static_cast<double>(this->GetCopiedArrayBytes()));
  add("bytes.preintegration_table", Kind::Bytes,
    static_cast<double>(this->GetPreIntegrationTableBytes()));
  add("bytes.visibility", Kind::Bytes, static_cast<double>(this->GetVisibilityBytes()));
  add("bytes.auxiliary", Kind::Bytes, static_cast<double>(this->GetAuxiliaryBytes()));
  add("bytes.peak_topology", Kind::Bytes, static_cast<double>(this->GetPeakTopologyBytes()));
  add("bytes.image", Kind::Bytes, static_cast<double>(this->GetImageBytes()));
  add("cached_faces", Kind::Count, static_cast<double>(this->GetCachedFaceCount()));
  return static_cast<int>(r.size());
}

//------------------------------------------------------------------------------
const meray::NamedStatistic* vtkMERayVolumeMapper::LastStatistic(int i)
{
  const std::vector<meray::NamedStatistic>& r = this->Internal->Statistics;
  if (i < 0 || static_cast<std::size_t>(i) >= r.size())
  {
    vtkErrorMacro("statistic " << i << " does not exist: call GetNumberOfLastStatistics() "
                               << "first (it lists " << r.size() << ")");
    return nullptr;
  }
  return &r[static_cast<std::size_t>(i)];
}
const char* vtkMERayVolumeMapper::GetLastStatisticName(int i)
{
  const meray::NamedStatistic* s = this->LastStatistic(i);
  return s ? s->Name : "";
}
int vtkMERayVolumeMapper::GetLastStatisticKind(int i)
{
  const meray::NamedStatistic* s = this->LastStatistic(i);
  return s ? static_cast<int>(s->Kind) : -1;
}
double vtkMERayVolumeMapper::GetLastStatisticValue(int i)
{
  const meray::NamedStatistic* s = this->LastStatistic(i);
  return s ? s->Value : 0.0;
}
const char* vtkMERayVolumeMapper::GetLastStatisticText(int i)
{
  const meray::NamedStatistic* s = this->LastStatistic(i);
  return s ? s->Text : "";
}

vtkIdType vtkMERayVolumeMapper::GetCachedFaceCount()
{
  return static_cast<vtkIdType>(this->Internal->Renderer.GetCachedFaceCount());
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  this->Internal->WindowImage.ReleaseGraphicsResources(win);
}

//------------------------------------------------------------------------------
void vtkMERayVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  auto onOff = [](vtkTypeBool flag) { return flag ? "On" : "Off"; };
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << this->GetModeAsString() << "\n";
  os << indent << "RecordMemoryLimit: " << this->RecordMemoryLimit << "\n";
  os << indent << "Integrator: " << this->GetIntegratorAsString() << "\n";
  os << indent << "CellInterpolation: " << this->GetCellInterpolationAsString() << "\n";
  os << indent << "CellInterpolationTolerance: " << this->CellInterpolationTolerance << "\n";
  os << indent << "CellMaximumSubdivisions: " << this->CellMaximumSubdivisions << "\n";
  os << indent << "PreIntegrationTableSize: " << this->PreIntegrationTableSize << "\n";
  os << indent << "MaximumOpacity: " << this->MaximumOpacity << "\n";
  os << indent << "SkipEmptyCells: " << onOff(this->SkipEmptyCells) << "\n";
  os << indent << "CountMissingRays: " << onOff(this->CountMissingRays) << "\n";
  os << indent << "PackNeighbors: " << onOff(this->PackNeighbors) << "\n";
  os << indent << "CellOrder: " << this->GetCellOrderAsString() << "\n";
  os << indent << "Vectorized: " << onOff(this->Vectorized) << "\n";
  os << indent << "WideVectors: " << onOff(this->WideVectors) << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "ImageSampleDistance: " << this->ImageSampleDistance << "\n";
  os << indent << "AutoAdjustSampleDistances: " << onOff(this->AutoAdjustSampleDistances) << "\n";
  os << indent << "MinimumImageSampleDistance: " << this->MinimumImageSampleDistance << "\n";
  os << indent << "MaximumImageSampleDistance: " << this->MaximumImageSampleDistance << "\n";
  os << indent << "IntermixIntersectingGeometry: " << onOff(this->IntermixIntersectingGeometry)
     << "\n";
  os << indent << "RayOffset: " << this->RayOffset << "\n";
  os << indent << "RayClipping: " << onOff(this->RayClipping) << "\n";
  os << indent << "RayClipBox: (" << this->RayClipBox[0] << ", " << this->RayClipBox[1] << ", "
     << this->RayClipBox[2] << ", " << this->RayClipBox[3] << ", " << this->RayClipBox[4] << ", "
     << this->RayClipBox[5] << ")\n";
  os << indent << "NeighborBytes: " << this->GetNeighborBytes() << "\n";
  os << indent << "ViewPointBytes: " << this->GetViewPointBytes() << "\n";
  os << indent << "FaceCacheBytes: " << this->GetFaceCacheBytes() << " ("
     << this->GetCachedFaceCount() << " faces)\n";
  os << indent << "EntryListBytes: " << this->GetEntryListBytes() << "\n";
  os << indent << "CopiedArrayBytes: " << this->GetCopiedArrayBytes() << "\n";
  os << indent << "PreIntegrationTableBytes: " << this->GetPreIntegrationTableBytes() << "\n";
  os << indent << "VisibilityBytes: " << this->GetVisibilityBytes() << "\n";
  os << indent << "AuxiliaryBytes: " << this->GetAuxiliaryBytes() << "\n";
  os << indent << "PeakTopologyBytes: " << this->GetPeakTopologyBytes() << "\n";
  os << indent << "ImageBytes: " << this->GetImageBytes() << "\n";
  os << indent << "LastRayCount: " << this->GetLastRayCount() << "\n";
  os << indent << "LastLostRayCount: " << this->GetLastLostRayCount() << "\n";
  os << indent << "LastMissingRayCount: " << this->GetLastMissingRayCount() << "\n";
  os << indent << "LastRenderSeconds: " << this->GetLastRenderSeconds() << "\n";
  os << indent << "LastErrorMessage: " << this->GetLastErrorMessage() << "\n";
}
