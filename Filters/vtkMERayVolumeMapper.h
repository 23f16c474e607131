/**
 * @class   vtkMERayVolumeMapper
 * @brief   Memory-efficient, robust ray-cast volume mapper for unstructured grids of linear
 *          3D cells (tetrahedra, hexahedra, voxels, wedges, pyramids, mixed).
 *
 * vtkMERayVolumeMapper implements the ME-Ray and EME-Ray methods (Pina 2005): rays enter the
 * mesh at its front-facing boundary faces and walk from cell to face neighbour; a ray that
 * leaves a non-convex mesh re-enters at its next entry face, and unconnected parts that
 * overlap in depth are composited in true depth order. Every exit decision is made by exact
 * edge-side predicates with symbolic tie-breaking, so rays through vertices and along edges or
 * faces are never lost.
 *
 * Tetrahedra, hexahedra (curved faces included), voxels, wedges and pyramids are rendered
 * natively, in any mix, without tetrahedralising: each quadrilateral face is crossed as two
 * triangles split along the diagonal through its smallest point id, a rule both cells of the
 * face apply alike, so there are no cracks between cells. Quadratic cells (10, 12, 13, 15, 18,
 * 20 and 27 nodes) are rendered as linear cells of their own nodes (GetNumberOfLinearPieces()):
 * exact where their edges are straight. Vertices, lines and 2D cells in the grid are left out
 * with a warning; other 3D cells (Lagrange and Bezier cells, polyhedra) are refused with an
 * error (tessellate them first, e.g. with vtkTessellatorFilter).
 *
 * Scalars are chosen like VTK's other mappers (SetScalarMode, SelectScalarArray, default
 * active scalars): point scalars are interpolated linearly inside each tetrahedron and, in
 * the other cells, as CellInterpolation says; cell scalars are constant per cell. Colour and
 * scalar opacity come from the vtkVolumeProperty (component 0) with the convention of VTK's
 * unstructured integrators: attenuation = opacity / ScalarOpacityUnitDistance, premultiplied
 * colours composited front to back, so images compare pixel by pixel with
 * vtkUnstructuredGridVolumeRayCastMapper's.
 *
 * Two modes: ME caches, lazily, the ray-intersection parameters of every face some ray exits
 * through and updates them in place when the camera moves; EME stores no faces. Both produce
 * the same image. The mapper renders inside a render window (its float image blended 1:1 onto
 * the window's framebuffer, honouring the z-buffer of opaque geometry, so the window shows
 * RenderToImage()'s image rounded once to the framebuffer's bytes) or, with RenderToImage(),
 * with no window or display at all.
 *
 * The floating-point settings are clamped to their ranges like VTK's (vtkSetClampMacro), and
 * NaN, which a clamp lets through, is refused: an error, the setting unchanged.
 *
 * Work is redone only when its input changed, judged by modification times: the topology when
 * the cell array, its connectivity or offsets, or the cell types change; the view-space points
 * when the camera, the volume's matrix or the points change; the tables when the property or
 * its functions change. Edits in place that change no modification time (VTK 9.1's
 * vtkCellArray::ReplaceCellAtId, SetValue, writes through NumPy views) are found too, by a
 * fingerprint of each array the renderer reads in place, compared every frame (its cost:
 * docs/robustness.md), and redone with a warning: call Modified() after such edits. The camera's clipping
 * range is not applied: rays integrate the whole mesh in front of the eye, up to opaque
 * geometry.
 *
 * A scene whose picture is blank by construction (MaximumOpacity 0, an opacity function that
 * is 0 over the scalars' range, a view-up along the direction of view, a singular volume
 * matrix, cells that all have zero volume) renders transparent with one warning per cause; a
 * camera with no view (its focal point at its position, ParallelScale 0, NaN) and colour nodes
 * outside [0, 1] are errors.
 *
 * From Python, the topology build and the ray casting run without the interpreter lock, so
 * other Python threads (a GUI's, a server's, another mapper's render) go on meanwhile;
 * progress observers are called with the lock held. As in C++, another thread must then not
 * change the input grid's arrays nor use the same mapper until the render returns.
 *
 * Progress and abort follow VTK's algorithm conventions. When the mapper has ProgressEvent
 * observers, Render(), RenderToImage() and ComputeMeshStatistics() call UpdateProgress():
 * GetProgress() increases from 0 to 1 over the call, about every 1 % of the work, always from
 * the thread that called the render (never from worker threads). When the call also builds
 * the topology, the build takes the first half (GetProgressText() "Building the topology"),
 * the rays the rest ("Casting rays"). An observer that calls SetAbortExecute(1) (or sets
 * AbortExecute) stops the call at the next report: the worker threads finish the tile they
 * are on and the call returns early; RenderToImage() returns 0 with GetLastErrorMessage()
 * saying it was aborted, with no error event (the image is incomplete); Render() draws
 * nothing. Each call clears AbortExecute first, and the next one is complete: an aborted
 * topology build is redone, nothing half-built is kept. Without ProgressEvent observers no
 * progress work is done at all.
 *
 * @sa vtkUnstructuredGridVolumeRayCastMapper vtkUnstructuredGridVolumeZSweepMapper
 */
#ifndef vtkMERayVolumeMapper_h
#define vtkMERayVolumeMapper_h

#include "merayFiltersModule.h" // for export macro
#include "vtkUnstructuredGridVolumeMapper.h"

#include <functional> // for std::function
#include <memory>     // for std::unique_ptr
#include <string>     // for std::string

class vtkCamera;
class vtkFloatArray;
#ifndef __VTK_WRAP__
class vtkMERayCameraView;
namespace meray
{
struct NamedStatistic;
struct RenderOptions;
}
#include <vector> // for std::vector
#endif

class MERAYFILTERS_EXPORT vtkMERayVolumeMapper : public vtkUnstructuredGridVolumeMapper
{
public:
  static vtkMERayVolumeMapper* New();
  vtkTypeMacro(vtkMERayVolumeMapper, vtkUnstructuredGridVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Values of Mode.
  enum
  {
    ME = 0,
    EME = 1
  };
  /// Values of Integrator.
  enum
  {
    LINEAR_INTEGRATOR = 0,
    THESIS_INTEGRATOR = 1,
    PREINTEGRATED_INTEGRATOR = 2,
    HOMOGENEOUS_INTEGRATOR = 3,
    REFERENCE_INTEGRATOR = 4
  };
  /// Values of CellInterpolation.
  enum
  {
    FACE_INTERPOLATION = 0,
    NATIVE_INTERPOLATION = 1
  };
  /// Values of CellOrder.
  enum
  {
    CELL_ORDER_AUTO = 0,
    CELL_ORDER_INPUT = 1,
    CELL_ORDER_SPACE_FILLING = 2
  };

  ///@{
  /**
   * Traversal mode: EME (default: no face storage) or ME (memory for speed: in a tetrahedral
   * mesh a 32-byte record per cell, its point ids and neighbours, and per point, its view
   * position and scalar (32 bytes each; what it adds per tetrahedron is measured in
   * docs/performance/benchmarks.md), which the walk reads instead of the separate arrays; in other meshes lazily cached face parameters). Both give the same
   * image, bit for bit on tetrahedra. With meray's edge-based exact predicates an exit point
   * costs a few multiplications from values the walk already has, so cached faces would save
   * no work (docs/performance.md).
   */
  vtkSetClampMacro(Mode, int, ME, EME);
  vtkGetMacro(Mode, int);
  void SetModeToME() { this->SetMode(ME); }
  void SetModeToEME() { this->SetMode(EME); }
  const char* GetModeAsString();
  ///@}

  ///@{
  /**
   * ME in a tetrahedral mesh: the most bytes its records may take (32 a cell and 32 a point).
   * Where they would take more, ME walks the mesh's own arrays as EME does (the same image, at
   * EME's speed), warns (once for a mesh), and GetLastDeclinedRecordBytes() gives what they would
   * have taken. -1 (default): three quarters of the memory available when they are built (the
   * kernel's MemAvailable, or a control group's limit), so that ME never runs the machine out
   * of memory on a mesh EME renders; 0: never build them.
   */
  vtkSetClampMacro(RecordMemoryLimit, vtkTypeInt64, -1, VTK_TYPE_INT64_MAX);
  vtkGetMacro(RecordMemoryLimit, vtkTypeInt64);
  /// Bytes of ME records the last frame declined (see RecordMemoryLimit); 0 when built.
  vtkTypeInt64 GetLastDeclinedRecordBytes();
  ///@}

  ///@{
  /**
   * Ray integrator. LINEAR_INTEGRATOR: exact emission-absorption for colour and attenuation
   * linear along each piece, segments split at every transfer-function node.
   * THESIS_INTEGRATOR: the thesis' second-order update (Pina 2005, eqs. 12-13).
   * PREINTEGRATED_INTEGRATOR (default): partial pre-integration (Moreland & Angel 2004):
   * Linear's model and splitting with the transmittance integral looked up in a
   * PreIntegrationTableSize^2 table (error O(1/size^2); optically thin pieces, most of a fine
   * mesh, take it from a series instead, error < 2.6e-9); the default because it is faster than
   * Linear for an image error far below 1/255 (docs/integrators.md: the runs and figures).
   * HOMOGENEOUS_INTEGRATOR: colour and attenuation constant per segment (at its midpoint scalar):
   * exact for cell scalars. REFERENCE_INTEGRATOR: split at the nodes and adaptive long-double
   * quadrature to ~1e-13 per piece; slow, for measuring the others' error (docs/integrators.md).
   */
  vtkSetClampMacro(Integrator, int, LINEAR_INTEGRATOR, REFERENCE_INTEGRATOR);
  vtkGetMacro(Integrator, int);
  void SetIntegratorToLinear() { this->SetIntegrator(LINEAR_INTEGRATOR); }
  void SetIntegratorToThesis() { this->SetIntegrator(THESIS_INTEGRATOR); }
  void SetIntegratorToPreIntegrated() { this->SetIntegrator(PREINTEGRATED_INTEGRATOR); }
  void SetIntegratorToHomogeneous() { this->SetIntegrator(HOMOGENEOUS_INTEGRATOR); }
  void SetIntegratorToReference() { this->SetIntegrator(REFERENCE_INTEGRATOR); }
  const char* GetIntegratorAsString();
  ///@}

  ///@{
  /**
   * How point scalars vary along a ray inside a cell that is not a tetrahedron.
   * FACE_INTERPOLATION (default, the thesis): interpolated on the entry and exit triangles,
   * linear in between. NATIVE_INTERPOLATION: the cell's own interpolation functions
   * (trilinear in hexahedra, as vtkHexahedron), evaluated at the ray's points by Newton's
   * method and sub-stepped until linear within CellInterpolationTolerance.
   */
  vtkSetClampMacro(CellInterpolation, int, FACE_INTERPOLATION, NATIVE_INTERPOLATION);
  vtkGetMacro(CellInterpolation, int);
  void SetCellInterpolationToFaces() { this->SetCellInterpolation(FACE_INTERPOLATION); }
  void SetCellInterpolationToNative() { this->SetCellInterpolation(NATIVE_INTERPOLATION); }
  const char* GetCellInterpolationAsString();
  ///@}

  ///@{
  /**
   * Native interpolation: largest deviation of the scalar from linear along a piece, as a
   * fraction of the transfer function's scalar range (default 1e-3; 0 always subdivides
   * CellMaximumSubdivisions times), and how many times an interval may be split in three
   * (default 3: at most 81 pieces per cell; in [0, 8]).
   */
  virtual void SetCellInterpolationTolerance(double tolerance); // in [0, 1]
  double GetCellInterpolationToleranceMinValue() { return 0.0; }
  double GetCellInterpolationToleranceMaxValue() { return 1.0; }
  vtkGetMacro(CellInterpolationTolerance, double);
  vtkSetClampMacro(CellMaximumSubdivisions, int, 0, 8);
  vtkGetMacro(CellMaximumSubdivisions, int);
  ///@}

  ///@{
  /**
   * Rows (= columns) of the PREINTEGRATED_INTEGRATOR's table, in [2, 8192], default 128
   * (128 KiB of doubles). The table does not depend on the transfer function: it is built at
   * the first frame with that integrator and this size, and released with another integrator.
   */
  vtkSetClampMacro(PreIntegrationTableSize, int, 2, 8192);
  vtkGetMacro(PreIntegrationTableSize, int);
  ///@}

  ///@{
  /**
   * Early ray termination: a ray stops once its opacity reaches this value, in [0, 1].
   * Default 0.99 (as vtkUnstructuredGridVolumeRayCastMapper); 1 integrates every ray fully.
   */
  virtual void SetMaximumOpacity(double opacity); // in [0, 1]
  double GetMaximumOpacityMinValue() { return 0.0; }
  double GetMaximumOpacityMaxValue() { return 1.0; }
  vtkGetMacro(MaximumOpacity, double);
  ///@}

  ///@{
  /**
   * Empty-space skipping (default on): cells whose scalars all lie where the scalar opacity
   * is zero are neither walked nor integrated; rays enter the visible cells at their faces
   * shared with skipped cells, as at the boundary of a non-convex mesh, so the image is the
   * same (those cells add nothing; with early ray termination, MaximumOpacity < 1, a ray may
   * stop at another point of its last cells: up to 1 - MaximumOpacity) and no ray is lost. An
   * eye inside a skipped cell turns skipping off for that frame. The visible cells are recomputed
   * when the transfer function, the scalars or the mesh change (GetLastFrameRebuiltVisibleCells()),
   * in one pass over the cells. RenderToImage() with a path-length array walks every cell
   * (path lengths are geometric).
   */
  vtkSetMacro(SkipEmptyCells, vtkTypeBool);
  vtkGetMacro(SkipEmptyCells, vtkTypeBool);
  vtkBooleanMacro(SkipEmptyCells, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Count missing rays (default on): after each frame, every pixel whose ray was not walked
   * is tested, independently of the walk's entry set-up and with exact predicates, for whether
   * its ray crosses the mesh's boundary (in front of the depth buffer, when intermixing
   * geometry); such a ray vanished without being lost. GetLastMissingRayCount() gives the
   * count (always 0 unless the renderer is broken; -1 when not counted). It costs a grid over
   * the boundary triangles per frame and exact side tests at the empty pixels near the
   * silhouette.
   */
  vtkSetMacro(CountMissingRays, vtkTypeBool);
  vtkGetMacro(CountMissingRays, vtkTypeBool);
  vtkBooleanMacro(CountMissingRays, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Store face neighbours packed (default on): as differences between neighbour and cell ids
   * in 2 or 3 bytes each when all but 1/1000 of them fit (the rest looked up), else 4 bytes.
   * Meshes whose cell order follows space (from structured data, TetGen, most FEM codes) pack
   * into 2 bytes: 8 instead of 16 bytes per tetrahedron. Off: always 4 bytes (for
   * measurements). GetNeighborBytesPerFace() tells what the topology uses.
   */
  vtkSetMacro(PackNeighbors, vtkTypeBool);
  vtkGetMacro(PackNeighbors, vtkTypeBool);
  vtkBooleanMacro(PackNeighbors, vtkTypeBool);
  int GetNeighborBytesPerFace();
  ///@}

  ///@{
  /**
   * The order the walk holds the cells in. CELL_ORDER_AUTO (default): along a space-filling
   * (Morton) curve of their centroids when the input's order is scattered -- consecutive cells
   * apart by more than 4 typical edges at the median, as a mesher's insertion order leaves
   * them (gmsh's) --, else the input's. CELL_ORDER_INPUT: always the input's, no copy.
   * CELL_ORDER_SPACE_FILLING: always along the curve. The image is the same; a reordered
   * mesh costs a copy of its cells (40 bytes a tetrahedron, in GetCopiedArrayBytes()),
   * and its neighbours pack narrower. docs/cell-order.md measures both. Changing it rebuilds
   * the topology. GetCellsReordered() tells what the last topology used, GetCellSpread() the
   * spread it measured (0: not measured).
   */
  vtkSetClampMacro(CellOrder, int, CELL_ORDER_AUTO, CELL_ORDER_SPACE_FILLING);
  vtkGetMacro(CellOrder, int);
  void SetCellOrderToAuto() { this->SetCellOrder(CELL_ORDER_AUTO); }
  void SetCellOrderToInput() { this->SetCellOrder(CELL_ORDER_INPUT); }
  void SetCellOrderToSpaceFilling() { this->SetCellOrder(CELL_ORDER_SPACE_FILLING); }
  const char* GetCellOrderAsString();
  bool GetCellsReordered();
  double GetCellSpread();
  ///@}

  ///@{
  /**
   * The vectorised walk (default on): four rays walked at once with AVX2 where the CPU has
   * AVX2 and FMA and the mesh is all tetrahedra with point scalars; the image is the scalar
   * walk's bit for bit. Elsewhere the scalar walk runs whatever this says:
   * GetLastWalkPath() and GetLastScalarWalkReason() tell which ran and why.
   */
  vtkSetMacro(Vectorized, vtkTypeBool);
  vtkGetMacro(Vectorized, vtkTypeBool);
  vtkBooleanMacro(Vectorized, vtkTypeBool);
  ///@}

  ///@{
  /**
   * With the vectorised walk (default on): eight rays at once where the CPU also has AVX-512
   * (F and DQ), the same image again. Off keeps the four-lane AVX2 walk.
   */
  vtkSetMacro(WideVectors, vtkTypeBool);
  vtkGetMacro(WideVectors, vtkTypeBool);
  vtkBooleanMacro(WideVectors, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Number of threads rendering tiles, in [0, 1024]; 0 (default) uses all hardware threads.
   * The image does not depend on it.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /**
   * Distance between rays in screen pixels, in [0.1, 100] (default 1). Values above 1 render a
   * coarser image that is scaled up bilinearly, the same way in a window and by RenderToImage().
   */
  virtual void SetImageSampleDistance(float distance); // in [0.1, 100]
  float GetImageSampleDistanceMinValue() { return 0.1f; }
  float GetImageSampleDistanceMaxValue() { return 100.0f; }
  vtkGetMacro(ImageSampleDistance, float);
  ///@}

  ///@{
  /**
   * Interactive use, as vtkUnstructuredGridVolumeRayCastMapper's option of the same name (off
   * by default here, so that ImageSampleDistance is what you set): when on, a window render
   * whose volume was allocated less than a second (an interactor moving the camera asks for
   * about 1/DesiredUpdateRate) scales the distance between rays by the square root of the last
   * render time over the allocated time, within [MinimumImageSampleDistance,
   * MaximumImageSampleDistance] (in pixels, defaults 1 and 10); a still render (a longer
   * allocation) returns to MinimumImageSampleDistance, full quality. RenderToImage() is not
   * affected.
   */
  vtkSetMacro(AutoAdjustSampleDistances, vtkTypeBool);
  vtkGetMacro(AutoAdjustSampleDistances, vtkTypeBool);
  vtkBooleanMacro(AutoAdjustSampleDistances, vtkTypeBool);
  virtual void SetMinimumImageSampleDistance(float distance); // in [0.1, 100]
  float GetMinimumImageSampleDistanceMinValue() { return 0.1f; }
  float GetMinimumImageSampleDistanceMaxValue() { return 100.0f; }
  vtkGetMacro(MinimumImageSampleDistance, float);
  virtual void SetMaximumImageSampleDistance(float distance); // in [0.1, 100]
  float GetMaximumImageSampleDistanceMinValue() { return 0.1f; }
  float GetMaximumImageSampleDistanceMaxValue() { return 100.0f; }
  vtkGetMacro(MaximumImageSampleDistance, float);
  /// The distance between rays the last window render used.
  float GetLastImageSampleDistance();
  ///@}

  ///@{
  /**
   * Stop rays at the depth of opaque geometry already in the z-buffer (default on), as
   * vtkUnstructuredGridVolumeRayCastMapper does.
   */
  vtkSetMacro(IntermixIntersectingGeometry, vtkTypeBool);
  vtkGetMacro(IntermixIntersectingGeometry, vtkTypeBool);
  vtkBooleanMacro(IntermixIntersectingGeometry, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Ray clipping to a box of data space (off by default): only the part of each ray inside
   * RayClipBox (xmin, xmax, ymin, ymax, zmin, zmax; infinite values allowed) is integrated;
   * the cells in front of it are walked but add nothing. Renders of boxes that partition space
   * composite, in the boxes' depth order, to the render of the whole: every segment of a ray
   * is integrated by exactly one of them, and two boxes compute the depth of their shared face
   * alike. The ParaView plugin's ranks clip so to their k-d tree regions (with the cells that
   * straddle a region's faces on both sides). Both Render() and RenderToImage() clip.
   */
  vtkSetMacro(RayClipping, vtkTypeBool);
  vtkGetMacro(RayClipping, vtkTypeBool);
  vtkBooleanMacro(RayClipping, vtkTypeBool);
  virtual void SetRayClipBox(double xmin, double xmax, double ymin, double ymax, double zmin,
    double zmax);
  virtual void SetRayClipBox(const double bounds[6]);
  vtkGetVector6Macro(RayClipBox, double);
  ///@}

  ///@{
  /**
   * Where each ray crosses its pixel, in pixels from the pixel's lower-left corner: 0.5
   * (default) casts through pixel centres; 0 matches vtkUnstructuredGridVolumeRayCastMapper,
   * whose rays pass through pixel corners (useful for pixel-by-pixel comparisons).
   */
  virtual void SetRayOffset(double offset); // in [0, 1]
  double GetRayOffsetMinValue() { return 0.0; }
  double GetRayOffsetMaxValue() { return 1.0; }
  vtkGetMacro(RayOffset, double);
  ///@}

  /**
   * Renders into a render window (called by the volume). Rays stop at opaque geometry when
   * IntermixIntersectingGeometry is on.
   */
  void Render(vtkRenderer* ren, vtkVolume* vol) override;

  /**
   * Renders `vol` seen by `camera` into an image of width x height pixels with no render
   * window and no display. `rgba` receives width * height tuples of 4 floats (premultiplied
   * colour and opacity in [0, 1], rows from the bottom). `pathLength`, if given, receives the
   * length each ray travelled inside the mesh (1 component). Returns 1 on success, 0 on error
   * (see GetLastErrorMessage()).
   */
  int RenderToImage(vtkVolume* vol, vtkCamera* camera, int width, int height, vtkFloatArray* rgba,
    vtkFloatArray* pathLength = nullptr);

  /**
   * The rays RenderToImage() would cast for `vol` seen by `camera` at width x height, as 25
   * numbers in `view`: [0] 1 for a perspective view, 0 for a parallel one; ray (i, j) of the
   * (width / ImageSampleDistance) x (height / ImageSampleDistance) rays goes through
   * x = [1] + (i + [5]) [2], y = [3] + (j + [5]) [4] of the view frame (perspective: its
   * direction (x, y, 1) from the eye at the origin; parallel: along z from z = 0), [5] the
   * RayOffset; [6..21] the row-major 4x4 transform from data coordinates minus the origin
   * [22..24] to the view frame, whose z looks forward. The origin is 0 but for a mesh far from
   * the origin against its extent, whose points the renderer takes relative to their centre.
   * Independent checks (the exact oracle) use it to cast the very same rays. Returns 0 on bad
   * input (see GetLastErrorMessage()).
   */
  int ComputeRayView(vtkVolume* vol, vtkCamera* camera, int width, int height, double view[25]);

  /**
   * Builds (if needed) the topology of the current input and reports its counts: points,
   * boundary points, faces (triangles and quadrilaterals), boundary faces, cells (thesis
   * Table 3). Returns 0 on bad input.
   */
  int ComputeMeshStatistics(vtkIdType counts[5]);

  /**
   * Hexahedra and voxels of the current input whose corners are not all oriented alike
   * (tangled: the cell folds through itself), counted with exact predicates whenever the
   * points or cells change; a warning says so when there are any.
   */
  vtkIdType GetNumberOfTangledCells();

  /**
   * The dimension of VTK cell type `type` decided from the type id alone (0 to 3), or -1 for
   * an id that is no VTK cell type. Grids can hold any byte as a cell type, and VTK has no cell
   * object for some types (GetCell() returns null), so the mapper and the command-line tool
   * never ask a cell object.
   */
  static int GetCellTypeDimension(int type);

  /**
   * Number of rendered cells of a VTK cell type (VTK_TETRA, VTK_VOXEL, VTK_HEXAHEDRON,
   * VTK_WEDGE, VTK_PYRAMID, VTK_PENTAGONAL_PRISM, VTK_HEXAGONAL_PRISM) in the current topology, after ComputeMeshStatistics() or a render;
   * the linear pieces of quadratic cells are counted as what they are.
   */
  vtkIdType GetNumberOfCellsOfType(int type);

  /**
   * Quadratic cells are rendered as linear cells of their own nodes, without a flag: the
   * number of such pieces a cell of VTK type `type` is cut into (VTK_QUADRATIC_TETRA 8,
   * VTK_QUADRATIC_HEXAHEDRON 18, VTK_QUADRATIC_WEDGE 13, VTK_QUADRATIC_PYRAMID 11,
   * VTK_TRIQUADRATIC_HEXAHEDRON 8, VTK_QUADRATIC_LINEAR_WEDGE 4,
   * VTK_BIQUADRATIC_QUADRATIC_WEDGE 8), or 0 for a type that is not cut.
   */
  static int GetNumberOfLinearPieces(int type);

  /**
   * Number of input cells of VTK cell type `type` (a quadratic cell) rendered as linear pieces
   * in the current topology, after ComputeMeshStatistics() or a render.
   */
  vtkIdType GetNumberOfSubdividedCellsOfType(int type);

  /// Message of the last error, or an empty string after a successful render.
  const char* GetLastErrorMessage();

  ///@{
  /**
   * Statistics of the last frame: rays cast, entries, cells traversed, rays lost (always 0
   * unless the mesh is broken), rays missing (covered pixels never walked, see
   * CountMissingRays; -1 when not counted), side tests evaluated and how many needed exact
   * arithmetic.
   */
  vtkIdType GetLastRayCount();
  vtkIdType GetLastEntryCount();
  vtkIdType GetLastStepCount();
  vtkIdType GetLastLostRayCount();
  vtkIdType GetLastMissingRayCount();
  vtkIdType GetLastPredicateCount();
  vtkIdType GetLastExactPredicateCount();
  /// Native interpolation: pieces integrated in non-tetrahedral cells, and Newton failures.
  vtkIdType GetLastCellPieceCount();
  vtkIdType GetLastInverseMapFailureCount();
  ///@}

  ///@{
  /**
   * The walk of the last frame: "avx512", "avx2" or "scalar", and why not the vectorised one
   * ("" when it ran). Vectorised: cell steps the lanes decided, steps whose filter was uncertain
   * (taken by the exact scalar step), rays loaded into lanes, and why lane runs handed their rays
   * back to the scalar walk, by `reason`: 1 left the (visible) cells, 2 lost, 3 opaque, 4
   * stuck-walk budget, 5 another entry ahead (overlapping walks), 6 depth limit. The lanes' cell
   * steps by who integrated them, `reason`: 0 the lanes themselves; the scalar code because 1 the
   * step has no length, 2 the scalar entered another transfer-function piece, 3 the step is
   * optically thick, 4 the integrator is not PreIntegrated.
   */
  const char* GetLastWalkPath();
  const char* GetLastScalarWalkReason();
  vtkIdType GetLastVectorStepCount();
  vtkIdType GetLastVectorExactStepCount();
  vtkIdType GetLastVectorLaneCount();
  vtkIdType GetLastVectorHandBackCount(int reason);
  vtkIdType GetLastVectorIntegrationCount(int reason);
  ///@}

  ///@{
  /**
   * What the last frame rebuilt: the topology (the mesh changed), the view-space points (the
   * camera or volume moved) and the transfer-function tables (the property changed).
   */
  bool GetLastFrameRebuiltTopology();
  bool GetLastFrameTransformedPoints();
  bool GetLastFrameRebuiltTransferFunction();
  /// Empty-space skipping: whether the last frame recomputed the visible cells, and how many
  /// cells it walked (-1: skipping off or path lengths asked for, so every cell).
  bool GetLastFrameRebuiltVisibleCells();
  vtkIdType GetLastVisibleCellCount();
  ///@}

  ///@{
  /// Seconds of the last frame: preprocessing (topology, tables), setup, ray casting, total.
  double GetLastPreprocessSeconds();
  double GetLastSetupSeconds();
  double GetLastRaySeconds();
  double GetLastRenderSeconds();
  ///@}

  ///@{
  /**
   * Parts of the last frame's time. Inside the preprocessing: converting the grid's cells, the
   * topology build (use-sets, neighbours, their packing) and the point and scalar checks and
   * copies, each 0 when the frame kept what it had. Then projecting the points into the view
   * (0 when the camera and volume did not move); inside the setup: the visible-cell mask with
   * its entry faces (0 when still valid) and the front faces with their tile bins; after the
   * rays, the missing-ray count (0 when CountMissingRays is off).
   */
  double GetLastCellConversionSeconds();
  double GetLastTopologySeconds();
  double GetLastArraySeconds();
  double GetLastViewSeconds();
  double GetLastVisibilitySeconds();
  double GetLastFrontFaceSeconds();
  double GetLastMissingRaySeconds();
  ///@}

  ///@{
  /**
   * Bytes held by each auxiliary structure (beyond the input grid): face neighbours and the
   * boundary-face list, view-space points, the ME face cache (in a tetrahedral mesh ME's cell
   * and point records instead, 32 B each), per-tile entry lists (peak of
   * the last frame), copies of connectivity or scalars (only when the input's arrays cannot
   * be used in place), the pre-integration table (PREINTEGRATED_INTEGRATOR only), the
   * visible-cell mask and its entry faces (empty-space skipping, when some cells are skipped),
   * and their sum. GetPeakTopologyBytes() is the peak while building
   * topology (use-sets are released afterwards).
   */
  vtkTypeInt64 GetNeighborBytes();
  vtkTypeInt64 GetViewPointBytes();
  vtkTypeInt64 GetFaceCacheBytes();
  vtkTypeInt64 GetEntryListBytes();
  vtkTypeInt64 GetCopiedArrayBytes();
  vtkTypeInt64 GetPreIntegrationTableBytes();
  vtkTypeInt64 GetVisibilityBytes();
  vtkTypeInt64 GetAuxiliaryBytes();
  vtkTypeInt64 GetPeakTopologyBytes();
  /// Faces whose parameters the ME cache currently holds (0 in a tetrahedral mesh: records).
  vtkIdType GetCachedFaceCount();
  /// Bytes of the image buffers Render() keeps between frames (float RGBA, scaled up to the
  /// viewport when rays are more than a pixel apart, the depth limits): per pixel, not per
  /// cell, so not part of GetAuxiliaryBytes().
  vtkTypeInt64 GetImageBytes();
  ///@}

  ///@{
  /**
   * The last frame's statistics as one record of named values: every count, flag, time and
   * byte count of the getters above and the core's other counters, listed by
   * GetNumberOfLastStatistics() (which takes the snapshot the others read). Kinds: 0 count,
   * 1 seconds, 2 flag, 3 text (the value is GetLastStatisticText()), 4 bytes. A dotted name is
   * a member of a group. Python's meray.frame_statistics(mapper) returns it as a dict.
   */
  int GetNumberOfLastStatistics();
  const char* GetLastStatisticName(int i);
  int GetLastStatisticKind(int i);
  double GetLastStatisticValue(int i);
  const char* GetLastStatisticText(int i);
  ///@}

  void ReleaseGraphicsResources(vtkWindow*) override;

protected:
  vtkMERayVolumeMapper();
  ~vtkMERayVolumeMapper() override;

  int Mode = EME;
  vtkTypeInt64 RecordMemoryLimit = -1;
  int Integrator = PREINTEGRATED_INTEGRATOR;
  int PreIntegrationTableSize = 128;
  double MaximumOpacity = 0.99;
  int NumberOfThreads = 0;
  float ImageSampleDistance = 1.0f;
  vtkTypeBool IntermixIntersectingGeometry = 1;
  vtkTypeBool AutoAdjustSampleDistances = 0;
  float MinimumImageSampleDistance = 1.0f;
  float MaximumImageSampleDistance = 10.0f;
  double RayOffset = 0.5;
  vtkTypeBool RayClipping = 0;
  double RayClipBox[6] = { -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX,
    -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  int CellInterpolation = FACE_INTERPOLATION;
  double CellInterpolationTolerance = 1e-3;
  int CellMaximumSubdivisions = 3;
  vtkTypeBool SkipEmptyCells = 1;
  vtkTypeBool CountMissingRays = 1;
  vtkTypeBool PackNeighbors = 1;
  int CellOrder = CELL_ORDER_AUTO;
  vtkTypeBool Vectorized = 1;
  vtkTypeBool WideVectors = 1;

private:
  vtkMERayVolumeMapper(const vtkMERayVolumeMapper&) = delete;
  void operator=(const vtkMERayVolumeMapper&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;

  // Brings topology, points, scalars (and, with a volume, the transfer-function tables) up to
  // date with the input; false (error reported) on bad input.
  bool PrepareInput(vtkVolume* vol);
  // Records and reports an error; returns 0.
  int Fail(const std::string& message);
  // Runs a public call's body; an exception escaping it (std::bad_alloc above all: a render
  // that cannot allocate) becomes the call's error, with the image's size in it.
  int Guard(const char* call, int width, int height, const std::function<int()>& body);
  // Entry i of the last GetNumberOfLastStatistics() snapshot, or nullptr (with an error).
  const meray::NamedStatistic* LastStatistic(int i);
  // The bodies of Render(), RenderToImage() and ComputeMeshStatistics().
  void RenderWindow(vtkRenderer* ren, vtkVolume* vol);
  int RayView(vtkVolume* vol, vtkCamera* camera, int width, int height, double view[25]);
  int RenderImage(vtkVolume* vol, vtkCamera* camera, int width, int height, vtkFloatArray* rgba,
    vtkFloatArray* pathLength);
  int MeshStatistics(vtkIdType counts[5]);
  // Fail(), or when an observer set AbortExecute, records that the call was aborted; returns 0.
  int FailOrAbort(const std::string& message);
  // After a frame, both window and image paths: what a user must know about it.
  void WarnAboutLastFrame();
  // A frame that lost or missed rays looks plausible and is wrong at those pixels: say so.
  void WarnIfRaysDropped();
  void WarnIfRecordsDeclined();
  // Whether `camera` on `vol` makes a view (false: error reported); `blank` is set when its
  // image is blank by construction (a degenerate view-up or volume matrix, MaximumOpacity 0),
  // warned once per cause.
  bool CheckView(vtkCamera* camera, vtkVolume* vol, bool& blank);
  // Starts the progress of a call (AbortExecute cleared); a topology build in it reports in
  // [0, topologyShare]. Observers only: without ProgressEvent observers nothing is reported.
  void BeginProgress(double topologyShare);
  // The distance between rays of a window render: fixed, or adjusted to the time allocated.
  float ComputeWindowSampleDistance(vtkVolume* vol);
#ifndef __VTK_WRAP__
  // The core's options from this mapper's settings (both render paths).
  void FillRenderOptions(meray::RenderOptions& options);
  // With RayClipping, the depth range of each ray of `view` inside RayClipBox into the options
  // (limits combined with `depthLimit`'s, when it holds the z-buffer's); false on a singular
  // view transform (error reported).
  bool ClipRays(const vtkMERayCameraView& view, std::vector<double>& depthLimit,
    meray::RenderOptions& options);
  // The rays' progress callback, after the topology's share when this call built it.
  void SetRayProgress(meray::RenderOptions& options);
#endif
};

#endif
