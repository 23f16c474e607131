# cmake -P script of the ConsumerBuildTree and ConsumerInstallTree tests. Inputs (-D):
# CONSUMER_SOURCE_DIR, CONSUMER_BINARY_DIR, meray_DIR, CONSUMER_GENERATOR, CONSUMER_MAKE_PROGRAM,
# CONSUMER_C_COMPILER, CONSUMER_CXX_COMPILER, CONSUMER_BUILD_TYPE, PYTHON_EXECUTABLE, and for the
# install tree INSTALL_FROM_BUILD_DIR and INSTALL_PREFIX.

# Echoes the command, so that --output-on-failure shows what ran, and fails the test if it fails.
# The command is a CMake list: no argument may contain ';'.
function (meray_run what)
  string(REPLACE ";" " " command_line "${ARGN}")
  message(STATUS "[consumer] ${what}: ${command_line}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  if (NOT result EQUAL 0)
    message(FATAL_ERROR "[consumer] ${what} failed: ${result}")
  endif ()
endfunction ()

# From scratch each time, so that a stale cache cannot hide a broken meray_DIR.
file(REMOVE_RECURSE "${CONSUMER_BINARY_DIR}/build")
if (INSTALL_FROM_BUILD_DIR)
  file(REMOVE_RECURSE "${INSTALL_PREFIX}")
  meray_run("install" "${CMAKE_COMMAND}" --install "${INSTALL_FROM_BUILD_DIR}" --prefix "${INSTALL_PREFIX}")
endif ()

meray_run("configure" "${CMAKE_COMMAND}"
  -S "${CONSUMER_SOURCE_DIR}"
  -B "${CONSUMER_BINARY_DIR}/build"
  -G "${CONSUMER_GENERATOR}"
  "-DCMAKE_MAKE_PROGRAM=${CONSUMER_MAKE_PROGRAM}"
  "-DCMAKE_C_COMPILER=${CONSUMER_C_COMPILER}"
  "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}"
  "-DCMAKE_BUILD_TYPE=${CONSUMER_BUILD_TYPE}"
  # The interpreter meray was built for: a wheel's VTK SDK finds its wheel through it.
  "-DPython3_EXECUTABLE=${PYTHON_EXECUTABLE}"
  "-Dmeray_DIR=${meray_DIR}")
meray_run("build" "${CMAKE_COMMAND}" --build "${CONSUMER_BINARY_DIR}/build")
# Exits 0 if the mapper is a vtkUnstructuredGridVolumeMapper.
meray_run("run" "${CONSUMER_BINARY_DIR}/build/consumer")

# The installed Python package must import with PYTHONPATH on the prefix only: the extension
# finds libmerayFilters through its install RPATH.
if (INSTALL_FROM_BUILD_DIR)
  # One statement per line: a ';' would split the CMake argument list.
  set(check_py "import meray\nm = meray.vtkMERayVolumeMapper()\nprint(m.GetClassName(), meray.__file__)\nassert m.IsA('vtkUnstructuredGridVolumeMapper')\nassert meray.__file__.startswith('${INSTALL_PREFIX}')\n")
  meray_run("python import" "${CMAKE_COMMAND}" -E env
    "PYTHONPATH=${INSTALL_PREFIX}/lib/python3/dist-packages"
    "${PYTHON_EXECUTABLE}" -c "${check_py}")
endif ()
