# meray: an external VTK module (C++17, Python-wrapped) providing vtkMERayVolumeMapper.
#
# Layout of the build tree (all paths relative to CMAKE_BINARY_DIR):
#   lib/libmerayFilters.so                     the VTK module library (meray::Filters)
#   lib/python3/dist-packages/meray/           the Python package (merayFilters.so + __init__.py)
#   lib/cmake/meray/merayConfig.cmake          lets other CMake projects find_package(meray)
#   lib/vtk/hierarchy/meray/                   wrapping hierarchy files

# VTK 9.1's module API needs >= 3.12; 3.13 allows target_link_libraries() on targets made in other directories.
cmake_minimum_required(VERSION 3.13)
# C as well as C++: VTK's config runs find_package(MPI) for VTK::mpi, which needs the C compiler.
project(meray VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------
# Build-wide settings
# ---------------------------------------------------------------------------

# The module and its core are written in C++17.
set(CMAKE_CXX_STANDARD 17)
# Fail instead of silently falling back to an older standard.
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# Use -std=c++17 rather than -std=gnu++17 so the code stays portable.
set(CMAKE_CXX_EXTENSIONS OFF)

# Single-config generators (Ninja, Makefiles) get an optimised build unless the user asks otherwise.
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Cached so that it shows up in ccmake/cmake-gui and survives re-configures.
  set(CMAKE_BUILD_TYPE "Release" CACHE STRING "Build type (Release, Debug, RelWithDebInfo, MinSizeRel)" FORCE)
  # Offer the usual values in the GUI drop-down.
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS "Release" "Debug" "RelWithDebInfo" "MinSizeRel")
endif ()

# Python modules built by VTK's wrapping must be shared (static wrapping needs a custom interpreter);
# a normal variable so that a stale -DBUILD_SHARED_LIBS=OFF in the cache cannot switch it off.
set(BUILD_SHARED_LIBS ON)

# Opt-in -march=native for the core (off: CI and users' binaries must run on any x86-64).
option(MERAY_ENABLE_NATIVE "Compile the core with -march=native" OFF)

# Let editors/clangd see the exact compile flags.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Install layout: keep everything under <prefix>/lib (not lib/<multiarch>) so paths are predictable.
set(MERAY_INSTALL_LIBDIR "lib")
# Headers go to their own sub-directory so they do not mix with other projects' in <prefix>/include.
set(MERAY_INSTALL_INCLUDEDIR "include/meray")
# Where CMake package files (merayConfig.cmake, targets, module properties) live, in build and install trees.
set(MERAY_INSTALL_CMAKEDIR "${MERAY_INSTALL_LIBDIR}/cmake/meray")
# Where the Python package lives (same relative path in build and install trees; matches VTK_PYTHONPATH on Debian).
set(MERAY_PYTHON_SITEDIR "${MERAY_INSTALL_LIBDIR}/python3/dist-packages")
# Absolute build-tree location of the Python package directory (used by tests and reported to users).
set(MERAY_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/${MERAY_PYTHON_SITEDIR}/meray")

# RPATH: build-tree binaries locate build-tree libraries through $ORIGIN-relative paths.
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
# Installed libraries look for other meray libraries in their own directory (<prefix>/lib).
set(CMAKE_INSTALL_RPATH "$ORIGIN")
# Keep RPATH entries for non-system dependencies found outside the default linker paths (e.g. a custom VTK).
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

# ---------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------

# Tests are on by default; -DBUILD_TESTING=OFF builds only the library and Python package.
# Declared before find_package(CGAL): CGAL's config would otherwise create it with default OFF.
option(BUILD_TESTING "Build and register the meray tests" ON)

# VTK's Python is the system one; the python3 first on PATH (pyenv) has no vtk, so pin the interpreter
# before VTK's config calls find_package(Python3). Cached so users can still override it.
set(Python3_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH "Python interpreter that has VTK's vtkmodules")

# The VTK modules the library, its wrapping and the tests use.
#   IOParallel provides vtkMultiBlockPLOT3DReader in VTK 9.1 (PLOT3D test data).
#   Python + WrappingPythonCore are needed by vtk_module_wrap_python.
set(MERAY_VTK_COMPONENTS
  CommonCore
  CommonDataModel
  CommonExecutionModel
  CommonMath
  CommonSystem
  CommonTransforms
  RenderingCore
  RenderingVolume
  RenderingOpenGL2
  RenderingVolumeOpenGL2
  IOLegacy
  IOXML
  IOParallel
  IOImage
  FiltersCore
  FiltersGeneral
  ImagingCore
  ImagingSources
  WrappingPythonCore
  Python)
# Find VTK 9 with exactly those components (fails early with a clear message if one is missing).
find_package(VTK 9 REQUIRED COMPONENTS ${MERAY_VTK_COMPONENTS}
  # InteractionStyle is only nice-to-have (default interactor style in C++ render tests).
  OPTIONAL_COMPONENTS InteractionStyle)
# Tell the user which VTK was picked up (useful when several are installed).
message(STATUS "meray: VTK ${VTK_VERSION} from ${VTK_DIR}")

# The core uses std::thread.
find_package(Threads REQUIRED)

# Optional CGAL (header-only in CGAL >= 5) for exact-geometry tests.
option(MERAY_ENABLE_CGAL "Use CGAL (+GMP) in tests when it is available" ON)
# Default: not available.
set(MERAY_HAVE_CGAL OFF)
if (MERAY_ENABLE_CGAL)
  # CGAL would otherwise warn about / override the build type.
  set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE ON)
  # QUIET: CGAL is optional; absence only disables the CGAL-dependent test code.
  find_package(CGAL QUIET)
  # CGAL's exact kernels need GMP; link it explicitly (CGAL::CGAL does not always carry it).
  find_library(MERAY_GMP_LIBRARY NAMES gmp)
  # Both are needed for MERAY_HAVE_CGAL.
  if (TARGET CGAL::CGAL AND MERAY_GMP_LIBRARY)
    set(MERAY_HAVE_CGAL ON)
  endif ()
endif ()
# Report the result so CI logs show which optional code paths are tested.
message(STATUS "meray: CGAL support: ${MERAY_HAVE_CGAL}")

# Optional TetGen (Debian: libtet1.5-dev). It ships no CMake config, so find header and library by hand.
option(MERAY_ENABLE_TETGEN "Use TetGen in tests when it is available" ON)
# Default: not available.
set(MERAY_HAVE_TETGEN OFF)
if (MERAY_ENABLE_TETGEN)
  # tetgen.h is installed directly in /usr/include on Debian.
  find_path(MERAY_TETGEN_INCLUDE_DIR NAMES tetgen.h)
  # libtet.so is the library build of TetGen (built with TETLIBRARY).
  find_library(MERAY_TETGEN_LIBRARY NAMES tet tetgen)
  # Wrap both in an imported target so consumers just link meray::tetgen.
  if (MERAY_TETGEN_INCLUDE_DIR AND MERAY_TETGEN_LIBRARY)
    # GLOBAL: visible from every sub-directory (Testing/).
    add_library(meray::tetgen UNKNOWN IMPORTED GLOBAL)
    # TETLIBRARY must be defined before including tetgen.h to get the library API (tetgenio, tetrahedralize).
    set_target_properties(meray::tetgen PROPERTIES
      IMPORTED_LOCATION "${MERAY_TETGEN_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${MERAY_TETGEN_INCLUDE_DIR}"
      INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
    # Mark as available.
    set(MERAY_HAVE_TETGEN ON)
  endif ()
endif ()
# Report the result so CI logs show which optional code paths are tested.
message(STATUS "meray: TetGen support: ${MERAY_HAVE_TETGEN}")

# ---------------------------------------------------------------------------
# The VTK module(s)
# ---------------------------------------------------------------------------

# Find every vtk.module file in the tree (currently only Filters/vtk.module).
vtk_module_find_modules(meray_module_files "${CMAKE_CURRENT_SOURCE_DIR}")
# Resolve the modules and their dependencies against the VTK found above.
vtk_module_scan(
  # The module description files found above.
  MODULE_FILES      ${meray_module_files}
  # Receives the list of modules to build (meray::Filters).
  PROVIDES_MODULES  meray_modules
  # Build all our modules by default (they are the point of the project).
  WANT_BY_DEFAULT   ON
  # Our tests do not use VTK's vtk_module test machinery (see Testing/).
  ENABLE_TESTS      OFF)

# Build the module libraries and generate the build-tree/install-tree CMake package files.
vtk_module_build(
  # The modules from vtk_module_scan.
  MODULES             ${meray_modules}
  # Package name: files are named meray-targets.cmake, meray-vtk-module-properties.cmake.
  PACKAGE             meray
  # Export set: targets are exported as meray::<Module> for find_package(meray).
  INSTALL_EXPORT      merayTargets
  # Library versioning: libmerayFilters.so.0.1.0 with SONAME libmerayFilters.so.0.1 (0.x: each minor
  # release may break the ABI). Note VTK ignores a SOVERSION of plain "0" (it tests it with if()).
  VERSION             "${PROJECT_VERSION}"
  SOVERSION           "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}"
  # Install/build-tree locations (the build tree mirrors the install tree).
  ARCHIVE_DESTINATION "${MERAY_INSTALL_LIBDIR}"
  LIBRARY_DESTINATION "${MERAY_INSTALL_LIBDIR}"
  RUNTIME_DESTINATION "bin"
  HEADERS_DESTINATION "${MERAY_INSTALL_INCLUDEDIR}"
  CMAKE_DESTINATION   "${MERAY_INSTALL_CMAKEDIR}"
  HIERARCHY_DESTINATION "${MERAY_INSTALL_LIBDIR}/vtk/hierarchy/meray"
  # Given explicitly: VTK's default is derived from GNUInstallDirs variables, which we do not use.
  LICENSE_DESTINATION "share/licenses/meray"
  # No VTK-style <module>/Testing directories: our tests live in the top-level Testing/.
  TEST_DIRECTORY_NAME NONE)

# ---------------------------------------------------------------------------
# Python wrapping
# ---------------------------------------------------------------------------

# Wrap the modules into the Python package "meray" (extension module merayFilters).
vtk_module_wrap_python(
  # The modules to wrap.
  MODULES             ${meray_modules}
  # Receives the list of modules that were actually wrapped.
  WRAPPED_MODULES     meray_wrapped_modules
  # Python package name: import meray / from meray import merayFilters.
  PYTHON_PACKAGE      meray
  # Package location relative to the build/install prefix: <prefix>/lib/python3/dist-packages/meray.
  MODULE_DESTINATION  "${MERAY_PYTHON_SITEDIR}"
  # Where the Python-related module property file is written/installed (next to merayConfig.cmake).
  CMAKE_DESTINATION   "${MERAY_INSTALL_CMAKEDIR}"
  # Adds an install RPATH from the extension module to <prefix>/lib (where libmerayFilters lives).
  LIBRARY_DESTINATION "${MERAY_INSTALL_LIBDIR}"
  # Shared extension modules, loaded by the normal interpreter.
  BUILD_STATIC        OFF
  # Unused for shared builds, but VTK's default comes from GNUInstallDirs (which we do not use).
  STATIC_MODULE_DESTINATION "${MERAY_INSTALL_LIBDIR}")

# Our pure-Python files (__init__.py, ...) that go next to the compiled extension.
file(GLOB meray_python_files CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/Wrapping/Python/meray/*.py")
# Collects the build-tree copies for the custom target below.
set(meray_python_outputs)
# Copy each file into the build-tree package at build time (re-copied when it changes).
foreach (meray_python_file IN LISTS meray_python_files)
  # File name inside the package (e.g. __init__.py).
  get_filename_component(meray_python_name "${meray_python_file}" NAME)
  # Copy when the source is newer; the build-tree package is then importable without installing.
  add_custom_command(
    OUTPUT  "${MERAY_PYTHON_PACKAGE_DIR}/${meray_python_name}"
    DEPENDS "${meray_python_file}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${meray_python_file}" "${MERAY_PYTHON_PACKAGE_DIR}/${meray_python_name}"
    COMMENT "Copying ${meray_python_name} into the meray Python package")
  # Remember the output so the target below depends on it.
  list(APPEND meray_python_outputs "${MERAY_PYTHON_PACKAGE_DIR}/${meray_python_name}")
endforeach ()
# Part of "all" so that a plain build yields an importable package.
add_custom_target(meray_python_package ALL DEPENDS ${meray_python_outputs})
# Install the same files next to the installed extension module.
install(FILES ${meray_python_files}
  DESTINATION "${MERAY_PYTHON_SITEDIR}/meray"
  COMPONENT   python)

# ---------------------------------------------------------------------------
# CMake package config: find_package(meray) from the build tree and the install tree
# ---------------------------------------------------------------------------

# write_basic_package_version_file().
include(CMakePackageConfigHelpers)
# The same config file works in both trees: it only uses paths relative to its own location.
configure_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/merayConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfig.cmake"
  @ONLY)
# find_package(meray 0.1) accepts any 0.1.x: same policy as the SONAME (major.minor).
write_basic_package_version_file(
  "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfigVersion.cmake"
  VERSION       "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion)
# Install both next to meray-targets.cmake (installed by vtk_module_build).
install(
  FILES
    "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfig.cmake"
    "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfigVersion.cmake"
  DESTINATION "${MERAY_INSTALL_CMAKEDIR}"
  COMPONENT   development)

# ---------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------

# BUILD_TESTING is the option declared above (default ON).
if (BUILD_TESTING)
  # Makes add_test() effective and "ctest --test-dir <build>" work.
  enable_testing()
  # C++ core tests, Python tests, and the find_package(meray) consumer tests.
  add_subdirectory(Testing)
endif ()

# Summary line with the path users need for PYTHONPATH.
message(STATUS "meray: Python package dir: ${MERAY_PYTHON_PACKAGE_DIR}")
