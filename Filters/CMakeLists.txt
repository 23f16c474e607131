# meray::Filters: the VTK module (library merayFilters, Python extension meray.merayFilters).
# Called from vtk_module_build() in the top-level CMakeLists.txt.

# ---------------------------------------------------------------------------
# merayCore: the VTK-free core, linked into the module and into the core-only tests
# ---------------------------------------------------------------------------

set(meray_core_sources
  Core/AvailableMemory.cxx
  Core/BoxDepths.cxx
  Core/CellOrder.cxx
  Core/CollapsedCells.cxx
  Core/Polyhedra.cxx
  Core/EyeLocation.cxx
  Core/ExactPredicates.cxx
  Core/FaceCache.cxx
  Core/Fingerprint.cxx
  Core/FrameSetup.cxx
  Core/FrameStatistics.cxx
  Core/Integrator.cxx
  Core/JoinPoints.cxx
  Core/MEData.cxx
  Core/MissingRays.cxx
  Core/PreIntegrationTable.cxx
  Core/QuadraticCells.cxx
  Core/Renderer.cxx
  Core/TransferFunction.cxx
  Core/Transmittance.cxx
  Core/UnstructuredMesh.cxx
  Core/VectorWalkAVX2.cxx
  Core/VectorWalkAVX512.cxx
  Core/Visibility.cxx
  Core/VolumeFile.cxx)
set(meray_core_headers
  Core/AvailableMemory.h
  Core/BoxDepths.h
  Core/CellExits.h
  Core/CellOrder.h
  Core/CellShapes.h
  Core/CollapsedCells.h
  Core/Polyhedra.h
  Core/CompilerHints.h
  Core/ExactPredicates.h
  Core/EyeLocation.h
  Core/FaceCache.h
  Core/Fingerprint.h
  Core/FrameSetup.h
  Core/FrameStatistics.h
  Core/HugePages.h
  Core/Integrator.h
  Core/JoinPoints.h
  Core/FaceKeyList.h
  Core/MEData.h
  Core/MissingRays.h
  Core/Parallel.h
  Core/PreIntegrationTable.h
  Core/QuadraticCells.h
  Core/RayWalker.h
  Core/Rays.h
  Core/RenderOptions.h
  Core/Renderer.h
  Core/RoundOff.h
  Core/SegmentIntegration.h
  Core/TileRendering.h
  Core/TransferFunction.h
  Core/Transmittance.h
  Core/UnstructuredMesh.h
  Core/VectorKernel.h
  Core/VectorWalk.h
  Core/View.h
  Core/Visibility.h
  Core/VolumeFile.h
  Core/Walk.h
  Core/WalkContext.h)

# Static and position-independent: it ends up inside libmerayFilters.so.
add_library(merayCore STATIC ${meray_core_sources} ${meray_core_headers})
set_target_properties(merayCore PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(merayCore PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/Core>")
target_compile_features(merayCore PUBLIC cxx_std_17)
target_link_libraries(merayCore PUBLIC Threads::Threads)
# -fno-math-errno lets sqrt() inline; -ffp-contract=off keeps the compiler from fusing a*b+c on
# its own, which would invalidate the exact predicates' error bounds (explicit std::fma is
# unaffected). No -ffast-math: the predicates need IEEE semantics.
target_compile_options(merayCore PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-fno-math-errno -ffp-contract=off -Wall -Wextra>)
# GCC stops inlining once a translation unit has grown by its default limit; the ray walk's
# small helpers (transfer-function lookups, edge sides) then become calls at every step of
# every ray (callgrind counted more instructions per step without it: commit 570503c).
target_compile_options(merayCore PRIVATE $<$<CXX_COMPILER_ID:GNU>:--param=inline-unit-growth=400>)
if (MERAY_ENABLE_NATIVE)
  target_compile_options(merayCore PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-march=native>)
endif ()
# Measurement-only build (issue 4): the walk's side tests trust the double sign (no exact fallback),
# to measure what the exact predicates cost and which pixels they save. Never for real use.
option(MERAY_FILTERED_ONLY "Float-only side tests (for measurements; not robust)" OFF)
if (MERAY_FILTERED_ONLY)
  # PUBLIC: the predicates are inline in ExactPredicates.h, so every includer must agree.
  target_compile_definitions(merayCore PUBLIC MERAY_FILTERED_ONLY=1)
endif ()
add_library(meray::Core ALIAS merayCore)

# ---------------------------------------------------------------------------
# The VTK module
# ---------------------------------------------------------------------------

# CLASSES are wrapped in Python and installed; PRIVATE_CLASSES are the mapper's plain C++ helpers.
vtk_module_add_module(meray::Filters
  CLASSES         vtkMERayVolumeMapper vtkMERayOFFReader vtkMERayOFFWriter vtkMERayGuardedUpdate
                  vtkMERayMergeBlocks
  PRIVATE_CLASSES
    vtkMERayCameraView
    vtkMERayGridCells
    vtkMERayImageScaling
    vtkMERayInputTracker
    vtkMERayLagrangeCells
    vtkMERayPythonLock
    vtkMERayTransferFunction
    vtkMERayWindowImage
  PRIVATE_HEADERS ${meray_core_headers})
vtk_module_compile_features(meray::Filters PUBLIC cxx_std_17)
vtk_module_link(meray::Filters PRIVATE merayCore Threads::Threads ${CMAKE_DL_LIBS})

# The OpenGL2 factory overrides registered inside the library: a C++ program that links only
# meray::Filters would otherwise get no vtkRayCastImageDisplayHelper and crash in a window.
get_target_property(meray_filters_target meray::Filters ALIASED_TARGET)
vtk_module_autoinit(
  TARGETS ${meray_filters_target}
  MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
