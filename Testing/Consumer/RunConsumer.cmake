# Run with cmake -P by the ConsumerBuildTree / ConsumerInstallTree tests (see Testing/CMakeLists.txt).
# Inputs (-D): CONSUMER_SOURCE_DIR, CONSUMER_BINARY_DIR, meray_DIR, CONSUMER_GENERATOR,
#   CONSUMER_MAKE_PROGRAM, CONSUMER_C_COMPILER, CONSUMER_CXX_COMPILER, CONSUMER_BUILD_TYPE, PYTHON_EXECUTABLE,
#   and for the install-tree variant INSTALL_FROM_BUILD_DIR + INSTALL_PREFIX.

# Helper: run a command, echo it, and fail the test (FATAL_ERROR -> non-zero exit) if it fails.
# Note: arguments are a CMake list, so a single argument must not contain ';'.
function (meray_run what)
  # Space-separated copy of the command line for the log.
  string(REPLACE ";" " " command_line "${ARGN}")
  # Echo so that --output-on-failure shows exactly what ran.
  message(STATUS "[consumer] ${what}: ${command_line}")
  # Output goes straight to ctest's log.
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  # Any non-zero status (or a signal) fails the test.
  if (NOT result EQUAL 0)
    message(FATAL_ERROR "[consumer] ${what} failed: ${result}")
  endif ()
endfunction ()

# Start from scratch each time so a stale cache cannot hide a broken meray_DIR.
file(REMOVE_RECURSE "${CONSUMER_BINARY_DIR}/build")

# Install-tree variant: install the meray build into a scratch prefix first.
if (INSTALL_FROM_BUILD_DIR)
  # Fresh prefix: nothing left over from an earlier run.
  file(REMOVE_RECURSE "${INSTALL_PREFIX}")
  # The same as a user's "cmake --install build --prefix ...".
  meray_run("install" "${CMAKE_COMMAND}" --install "${INSTALL_FROM_BUILD_DIR}" --prefix "${INSTALL_PREFIX}")
endif ()

# Configure the consumer against the given meray_DIR, with the outer build's toolchain.
meray_run("configure" "${CMAKE_COMMAND}"
  -S "${CONSUMER_SOURCE_DIR}"
  -B "${CONSUMER_BINARY_DIR}/build"
  -G "${CONSUMER_GENERATOR}"
  "-DCMAKE_MAKE_PROGRAM=${CONSUMER_MAKE_PROGRAM}"
  "-DCMAKE_C_COMPILER=${CONSUMER_C_COMPILER}"
  "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}"
  "-DCMAKE_BUILD_TYPE=${CONSUMER_BUILD_TYPE}"
  "-Dmeray_DIR=${meray_DIR}")

# Build it.
meray_run("build" "${CMAKE_COMMAND}" --build "${CONSUMER_BINARY_DIR}/build")

# Run it: prints the class name, exits 0 if it is a vtkUnstructuredGridVolumeMapper.
meray_run("run" "${CONSUMER_BINARY_DIR}/build/consumer")

# Install-tree variant: the installed Python package must import (extension -> libmerayFilters via RPATH).
if (INSTALL_FROM_BUILD_DIR)
  # One statement per line: a ';' would split the CMake argument list.
  set(check_py "import meray\nm = meray.vtkMERayVolumeMapper()\nprint(m.GetClassName(), meray.__file__)\nassert m.IsA('vtkUnstructuredGridVolumeMapper')\nassert meray.__file__.startswith('${INSTALL_PREFIX}')\n")
  # PYTHONPATH points only at the install prefix, never at the build tree.
  meray_run("python import" "${CMAKE_COMMAND}" -E env
    "PYTHONPATH=${INSTALL_PREFIX}/lib/python3/dist-packages"
    "${PYTHON_EXECUTABLE}" -c "${check_py}")
endif ()
