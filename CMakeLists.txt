# meray: an external VTK module (C++17, Python-wrapped) providing vtkMERayVolumeMapper.
# The build tree mirrors the install tree: lib/libmerayFilters.so, the Python package in
# lib/python3/dist-packages/meray/, the CMake package (find_package(meray)) in lib/cmake/meray/.

# 3.13: target_link_libraries() on targets made in other directories.
cmake_minimum_required(VERSION 3.13)
# C too: VTK's config runs find_package(MPI) for VTK::mpi, which needs the C compiler.
project(meray VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE "Release" CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS "Release" "Debug" "RelWithDebInfo" "MinSizeRel")
endif ()

# VTK's Python wrapping builds shared modules only. A normal variable, so that a stale
# -DBUILD_SHARED_LIBS=OFF in the cache cannot switch it off.
set(BUILD_SHARED_LIBS ON)

# Declared before find_package(CGAL), whose config would otherwise create it OFF.
option(BUILD_TESTING "Build and register the meray tests" ON)
# Off by default: CI's and users' binaries must run on any x86-64.
option(MERAY_ENABLE_NATIVE "Compile the core with -march=native" OFF)
# CGAL (exact reference geometry) and TetGen (generated meshes) are used by tests only: without
# them parts of the C++ tests (TestRobustness, TestCells and others) are compiled out. The
# REQUIRE options (scripts/setup.sh turns them on) make a missing one a configure error instead.
option(MERAY_ENABLE_CGAL "Use CGAL (+GMP) in tests when it is found" ON)
option(MERAY_REQUIRE_CGAL "Fail the configure when CGAL or GMP is not found" OFF)
option(MERAY_ENABLE_TETGEN "Use TetGen in tests when it is found" ON)
option(MERAY_REQUIRE_TETGEN "Fail the configure when TetGen is not found" OFF)

# lib, not GNUInstallDirs' lib/<multiarch>: merayConfig.cmake finds the Python package at
# ../../python3/dist-packages from its own directory, in the build and the install tree alike.
# A wheel (scikit-build-core sets SKBUILD) is the package alone: the library beside the
# extension, once, and both find VTK's libraries in the vtk wheel's vtkmodules folder.
if (SKBUILD)
  set(MERAY_INSTALL_LIBDIR "meray")
  set(MERAY_PYTHON_SITEDIR ".")
  set(BUILD_TESTING OFF CACHE BOOL "" FORCE)
  if (NOT VTK_DIR AND DEFINED ENV{VTK_DIR})
    set(VTK_DIR "$ENV{VTK_DIR}")
  endif ()
else ()
  set(MERAY_INSTALL_LIBDIR "lib")
endif ()
set(MERAY_INSTALL_INCLUDEDIR "include/meray")
set(MERAY_INSTALL_CMAKEDIR "${MERAY_INSTALL_LIBDIR}/cmake/meray")
# Where Debian's VTK has its own Python package (VTK_PYTHONPATH).
if (NOT SKBUILD)
  set(MERAY_PYTHON_SITEDIR "${MERAY_INSTALL_LIBDIR}/python3/dist-packages")
endif ()
set(MERAY_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/${MERAY_PYTHON_SITEDIR}/meray")

# Binaries find meray's libraries relative to themselves (build and install tree; the
# ConsumerInstallTree test checks the installed ones); RPATHs to libraries outside the system
# paths, such as a custom VTK, are kept.
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
if (SKBUILD)
  # No path of the build machine in a wheel: the vtk wheel is installed beside it.
  set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/../vtkmodules")
  set(CMAKE_INSTALL_RPATH_USE_LINK_PATH OFF)
else ()
  set(CMAKE_INSTALL_RPATH "$ORIGIN")
  set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
endif ()

# ---------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------

# VTK's config looks for Python3 itself, and the python3 first on PATH may be an interpreter
# without VTK's modules (pyenv on the development machine). Unless -DPython3_EXECUTABLE is
# given, take the first python3 that imports vtkmodules (find_program's VALIDATOR: CMake 3.25).
function (meray_python_has_vtk result candidate)
  set(${result} FALSE PARENT_SCOPE)
  if (candidate)
    execute_process(COMMAND "${candidate}" -c "import vtkmodules.vtkCommonCore"
      RESULT_VARIABLE status OUTPUT_QUIET ERROR_QUIET)
    if (status EQUAL 0)
      set(${result} TRUE PARENT_SCOPE)
    endif ()
  endif ()
endfunction ()
if (NOT Python3_EXECUTABLE AND NOT CMAKE_VERSION VERSION_LESS 3.25)
  find_program(Python3_EXECUTABLE NAMES python3 VALIDATOR meray_python_has_vtk
    DOC "Python interpreter that imports VTK's vtkmodules")
endif ()
meray_python_has_vtk(meray_python_has_vtk "${Python3_EXECUTABLE}")
if (NOT meray_python_has_vtk)
  message(FATAL_ERROR "meray: no Python interpreter that imports vtkmodules (Python3_EXECUTABLE: "
    "'${Python3_EXECUTABLE}'). Configure with -DPython3_EXECUTABLE=<VTK's Python>, on Debian "
    "-DPython3_EXECUTABLE=/usr/bin/python3 (package python3-vtk9).")
endif ()

# Besides the module's own dependencies and the wrapping's (Python, WrappingPythonCore): the
# modules the Python package and the tests import, so that a VTK without them fails here.
# IOParallel has vtkMultiBlockPLOT3DReader in VTK 9.1 (the bundled combustion chamber).
find_package(VTK 9 REQUIRED COMPONENTS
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
  IOCore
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
find_package(Threads REQUIRED)
# A wheel pins the vtk wheel it is built against (wrapped modules must match it exactly).
if (SKBUILD AND MERAY_WHEEL_VTK_VERSION AND NOT VTK_VERSION VERSION_EQUAL MERAY_WHEEL_VTK_VERSION)
  message(FATAL_ERROR "meray: the wheel pins vtk==${MERAY_WHEEL_VTK_VERSION} but VTK "
    "${VTK_VERSION} was found (${VTK_DIR}): build against that version's SDK (VTK_DIR)")
endif ()

# pip's VTK wheels are built with libstdc++'s old string ABI (manylinux2014): code built with
# the new one links but fails at import (undefined ..._ZNK9vtkObject20GetObjectDescriptionB5cxx11Ev).
# Take the ABI that links against the VTK in use, and pass it on to consumers of meray::Filters.
include(CheckCXXSourceCompiles)
set(meray_abi_probe "#include <string>\n#include <vtkLogger.h>\nint main() { std::string n = vtkLogger::GetThreadName(); return n.empty() ? 0 : 1; }")
set(CMAKE_REQUIRED_LIBRARIES VTK::CommonCore)
set(CMAKE_REQUIRED_QUIET ON)
check_cxx_source_compiles("${meray_abi_probe}" MERAY_VTK_LINKS_WITH_DEFAULT_ABI)
set(MERAY_OLD_CXX_ABI OFF)
if (NOT MERAY_VTK_LINKS_WITH_DEFAULT_ABI)
  set(CMAKE_REQUIRED_DEFINITIONS -D_GLIBCXX_USE_CXX11_ABI=0)
  check_cxx_source_compiles("${meray_abi_probe}" MERAY_VTK_LINKS_WITH_OLD_ABI)
  unset(CMAKE_REQUIRED_DEFINITIONS)
  if (NOT MERAY_VTK_LINKS_WITH_OLD_ABI)
    message(FATAL_ERROR "meray: a program calling VTK (${VTK_DIR}) links with neither C++ string "
      "ABI: see CMakeFiles/CMakeError.log")
  endif ()
  set(MERAY_OLD_CXX_ABI ON)
  add_compile_definitions(_GLIBCXX_USE_CXX11_ABI=0)
endif ()
unset(CMAKE_REQUIRED_LIBRARIES)
# VTK >= 9.4 derives its SPDX file destination from it (an absolute path without it).
if (NOT DEFINED CMAKE_INSTALL_DATAROOTDIR)
  set(CMAKE_INSTALL_DATAROOTDIR "share")
endif ()

set(MERAY_HAVE_CGAL OFF)
if (MERAY_ENABLE_CGAL OR MERAY_REQUIRE_CGAL)
  set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE ON)
  find_package(CGAL QUIET)
  # CGAL's exact kernels need GMP, which CGAL::CGAL does not always carry.
  find_library(MERAY_GMP_LIBRARY NAMES gmp)
  if (TARGET CGAL::CGAL AND EXISTS "${MERAY_GMP_LIBRARY}")
    set(MERAY_HAVE_CGAL ON)
  elseif (MERAY_REQUIRE_CGAL)
    message(FATAL_ERROR "meray: MERAY_REQUIRE_CGAL is ON but CGAL or GMP was not found "
      "(CGAL_DIR: '${CGAL_DIR}', MERAY_GMP_LIBRARY: '${MERAY_GMP_LIBRARY}'). "
      "On Debian: apt-get install libcgal-dev libgmp-dev libmpfr-dev.")
  endif ()
endif ()

set(MERAY_HAVE_TETGEN OFF)
if (MERAY_ENABLE_TETGEN OR MERAY_REQUIRE_TETGEN)
  # TetGen ships no CMake config (Debian: libtet1.5-dev, tetgen.h in /usr/include).
  find_path(MERAY_TETGEN_INCLUDE_DIR NAMES tetgen.h)
  find_library(MERAY_TETGEN_LIBRARY NAMES tet tetgen)
  if (EXISTS "${MERAY_TETGEN_INCLUDE_DIR}/tetgen.h" AND EXISTS "${MERAY_TETGEN_LIBRARY}")
    add_library(meray::tetgen UNKNOWN IMPORTED GLOBAL)
    # tetgen.h declares the library API (tetgenio, tetrahedralize) only with TETLIBRARY.
    set_target_properties(meray::tetgen PROPERTIES
      IMPORTED_LOCATION "${MERAY_TETGEN_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${MERAY_TETGEN_INCLUDE_DIR}"
      INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
    set(MERAY_HAVE_TETGEN ON)
  elseif (MERAY_REQUIRE_TETGEN)
    message(FATAL_ERROR "meray: MERAY_REQUIRE_TETGEN is ON but TetGen was not found "
      "(MERAY_TETGEN_INCLUDE_DIR: '${MERAY_TETGEN_INCLUDE_DIR}', MERAY_TETGEN_LIBRARY: "
      "'${MERAY_TETGEN_LIBRARY}'). On Debian: apt-get install libtet1.5-dev.")
  endif ()
endif ()

message(STATUS "meray: VTK ${VTK_VERSION} from ${VTK_DIR}, Python ${Python3_EXECUTABLE}, "
  "old C++ string ABI: ${MERAY_OLD_CXX_ABI}")
# bin/meray runs the CLI with the interpreter this build is for (Debian's, or a venv's with
# pip's vtk).
file(WRITE "${CMAKE_BINARY_DIR}/python-interpreter" "${Python3_EXECUTABLE}\n")
message(STATUS "meray: CGAL in tests: ${MERAY_HAVE_CGAL}, TetGen in tests: ${MERAY_HAVE_TETGEN}")

# ---------------------------------------------------------------------------
# The VTK module
# ---------------------------------------------------------------------------

vtk_module_scan(
  MODULE_FILES     "${CMAKE_CURRENT_SOURCE_DIR}/Filters/vtk.module"
  PROVIDES_MODULES meray_modules
  WANT_BY_DEFAULT  ON
  # The tests are in Testing/, outside VTK's per-module test machinery.
  ENABLE_TESTS     OFF)

# SONAME major.minor: each 0.x minor release may break the ABI. (VTK ignores a SOVERSION of
# plain "0": it tests it with if().) A wheel has no symbolic links, so a versioned library would
# be in it twice: there the library is unversioned, and no source path is compiled in.
set(meray_library_version VERSION "${PROJECT_VERSION}"
  SOVERSION "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
if (SKBUILD)
  set(meray_library_version)
  add_compile_options("-ffile-prefix-map=${CMAKE_CURRENT_SOURCE_DIR}/=")
endif ()
vtk_module_build(
  MODULES             ${meray_modules}
  PACKAGE             meray
  INSTALL_EXPORT      merayTargets
  ${meray_library_version}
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

vtk_module_wrap_python(
  MODULES             ${meray_modules}
  WRAPPED_MODULES     meray_wrapped_modules
  PYTHON_PACKAGE      meray
  MODULE_DESTINATION  "${MERAY_PYTHON_SITEDIR}"
  # Beside merayConfig.cmake, which includes the Python module properties file from there.
  CMAKE_DESTINATION   "${MERAY_INSTALL_CMAKEDIR}"
  # Where libmerayFilters is: the extension's install RPATH points there.
  LIBRARY_DESTINATION "${MERAY_INSTALL_LIBDIR}"
  BUILD_STATIC        OFF
  # Unused for shared builds, but VTK's default comes from GNUInstallDirs (which we do not use).
  STATIC_MODULE_DESTINATION "${MERAY_INSTALL_LIBDIR}")

# The pure-Python files are copied beside the extension in the build tree too, so that the
# build tree's package is importable without installing; part of "all" so that a plain build
# yields it.
file(GLOB meray_python_files CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/Wrapping/Python/meray/*.py")
set(meray_python_outputs)
foreach (meray_python_file IN LISTS meray_python_files)
  get_filename_component(meray_python_name "${meray_python_file}" NAME)
  add_custom_command(
    OUTPUT  "${MERAY_PYTHON_PACKAGE_DIR}/${meray_python_name}"
    DEPENDS "${meray_python_file}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${meray_python_file}" "${MERAY_PYTHON_PACKAGE_DIR}/${meray_python_name}"
    COMMENT "Copying ${meray_python_name} into the meray Python package")
  list(APPEND meray_python_outputs "${MERAY_PYTHON_PACKAGE_DIR}/${meray_python_name}")
endforeach ()
add_custom_target(meray_python_package ALL DEPENDS ${meray_python_outputs})
install(FILES ${meray_python_files}
  DESTINATION "${MERAY_PYTHON_SITEDIR}/meray"
  COMPONENT   python)
# The package finds Data/, docs/ and its build tree through _paths.py instead of guessing from
# its own location; the installed copy has no build tree (MERAY_DATA overrides Data/).
set(meray_paths_py "# Written by meray's CMakeLists.txt.\nDATA_DIR = \"${CMAKE_CURRENT_SOURCE_DIR}/Data\"\nDOCS_DIR = \"${CMAKE_CURRENT_SOURCE_DIR}/docs\"\n")
file(GENERATE OUTPUT "${MERAY_PYTHON_PACKAGE_DIR}/_paths.py"
  CONTENT "${meray_paths_py}BUILD_DIR = \"${CMAKE_BINARY_DIR}\"\n")
if (SKBUILD)
  file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py"
    CONTENT "# Written by meray's CMakeLists.txt (a wheel).\nimport os\nDATA_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), \"data\")\nDOCS_DIR = None\nBUILD_DIR = None\n")
  install(FILES Data/combxyz.bin Data/combq.bin Data/limb_ugrid.vtk Data/ugrid.vtk
    Data/mixed_cells.vtu
    DESTINATION "meray/data"
    COMPONENT   python)
else ()
  file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py"
    CONTENT "${meray_paths_py}BUILD_DIR = None\n")
endif ()
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py"
  DESTINATION "${MERAY_PYTHON_SITEDIR}/meray"
  COMPONENT   python)

# ---------------------------------------------------------------------------
# CMake package config: find_package(meray) from the build tree and the install tree
# ---------------------------------------------------------------------------

include(CMakePackageConfigHelpers)
# One config file for both trees: it uses only paths relative to its own directory.
configure_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/merayConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfig.cmake"
  @ONLY)
# SameMinorVersion: the SONAME's policy (major.minor).
write_basic_package_version_file(
  "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfigVersion.cmake"
  VERSION       "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion)
install(
  FILES
    "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfig.cmake"
    "${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}/merayConfigVersion.cmake"
  DESTINATION "${MERAY_INSTALL_CMAKEDIR}"
  COMPONENT   development)

if (BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif ()

message(STATUS "meray: Python package dir: ${MERAY_PYTHON_PACKAGE_DIR}")
