# The tests, each named after its file: Cxx/TestFoo.cxx -> TestFoo, Python/test_foo.py -> test_foo,
# plus ConsumerBuildTree and ConsumerInstallTree (Consumer/: a project doing find_package(meray)).

set(MERAY_TEST_TIMEOUT 600 CACHE STRING "Timeout (s) for each meray test")
# Tests run here, so that their scratch files stay out of the source tree.
set(MERAY_TEST_OUTPUT_DIR "${CMAKE_BINARY_DIR}/Testing/Temporary")
file(MAKE_DIRECTORY "${MERAY_TEST_OUTPUT_DIR}")
set(meray_test_env
  "MERAY_DATA=${CMAKE_SOURCE_DIR}/Data"
  "MERAY_BUILD=${CMAKE_BINARY_DIR}")

# Debian's VTK renders only through X, even off screen. -a: a free display number, so that
# parallel tests (ctest -j) do not collide.
find_program(MERAY_XVFB_RUN NAMES xvfb-run)
if (MERAY_XVFB_RUN)
  set(meray_xvfb_prefix "${MERAY_XVFB_RUN}" -a)
else ()
  message(WARNING "xvfb-run not found: the Python tests will need a DISPLAY")
  set(meray_xvfb_prefix)
endif ()

function (meray_add_cxx_test name)
  add_executable(${name} "Cxx/${name}.cxx")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  target_link_libraries(${name} PRIVATE meray::Core ${ARGN})
  target_compile_definitions(${name} PRIVATE "MERAY_TEST_OUTPUT_DIR=\"${MERAY_TEST_OUTPUT_DIR}\"")
  add_test(NAME ${name} COMMAND "$<TARGET_FILE:${name}>")
  set_tests_properties(${name} PROPERTIES
    WORKING_DIRECTORY "${MERAY_TEST_OUTPUT_DIR}"
    ENVIRONMENT       "${meray_test_env}"
    TIMEOUT           "${MERAY_TEST_TIMEOUT}"
    LABELS            "cxx")
endfunction ()

# Core-only: no VTK, no X server.
set(meray_cxx_tests
  TestCellImages
  TestCellOrder
  TestCells
  TestCellShapes
  TestHugePages
  TestDefectOracle
  TestIntegrator
  TestMissingRays
  TestOverlap
  TestParallel
  TestProgress
  TestPredicates
  TestRenderer
  TestRobustness
  TestRobustnessCells
  TestRobustnessRegressions
  TestSkipping
  TestThinCells
  TestTopology
  TestTraversal
  TestVolumeFile)
foreach (meray_test IN LISTS meray_cxx_tests)
  meray_add_cxx_test(${meray_test})
  if (MERAY_HAVE_CGAL)
    target_link_libraries(${meray_test} PRIVATE CGAL::CGAL "${MERAY_GMP_LIBRARY}")
    target_compile_definitions(${meray_test} PRIVATE MERAY_HAVE_CGAL=1)
  endif ()
  if (MERAY_HAVE_TETGEN)
    target_link_libraries(${meray_test} PRIVATE meray::tetgen)
    target_compile_definitions(${meray_test} PRIVATE MERAY_HAVE_TETGEN=1)
  endif ()
endforeach ()

# Linked with the module: they test the VTK classes from C++ (RenderToImage only, so no X).
set(meray_vtk_cxx_tests
  TestOFFReader)
foreach (meray_test IN LISTS meray_vtk_cxx_tests)
  meray_add_cxx_test(${meray_test} meray::Filters)
  vtk_module_autoinit(TARGETS ${meray_test} MODULES meray::Filters)
endforeach ()

set(meray_python_tests
  test_bench
  test_blank_by_construction
  test_cells
  test_changes
  test_cli
  test_cli_tools
  test_collapsed_cells
  test_polyhedra
  test_prisms
  test_data
  test_external_meshes
  test_file_fuzz
  test_formats
  test_in_place_edits
  test_image_agreement
  test_integrators
  test_lagrange_cells
  test_mapper
  test_mapper_frames
  test_mapper_input
  test_mapper_zbuffer
  test_mode_benchmark
  test_sample_profile
  test_scale
  test_off_io
  test_progress
  test_python_threads
  test_quadratic_cells
  test_ray_clipping
  test_render_oracle
  test_skipping
  test_statistics
  test_time_series
  test_cell_order
  test_vector_walk
  test_window_display)
# pyvista needs a newer VTK than Debian's 9.1: its test runs where it imports (pip's vtk).
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pyvista"
  RESULT_VARIABLE meray_no_pyvista OUTPUT_QUIET ERROR_QUIET)
if (meray_no_pyvista EQUAL 0)
  list(APPEND meray_python_tests test_pyvista)
endif ()
set(meray_pythonpath "${CMAKE_BINARY_DIR}/${MERAY_PYTHON_SITEDIR}:${CMAKE_BINARY_DIR}/${MERAY_INSTALL_LIBDIR}")
foreach (meray_test IN LISTS meray_python_tests)
  # -p no:cacheprovider and PYTHONDONTWRITEBYTECODE keep .pytest_cache and __pycache__ out of
  # the source tree.
  add_test(NAME ${meray_test}
    COMMAND ${meray_xvfb_prefix} "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
      "${CMAKE_CURRENT_SOURCE_DIR}/Python/${meray_test}.py")
  set_tests_properties(${meray_test} PROPERTIES
    WORKING_DIRECTORY "${MERAY_TEST_OUTPUT_DIR}"
    ENVIRONMENT       "${meray_test_env};PYTHONPATH=${meray_pythonpath};PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT           "${MERAY_TEST_TIMEOUT}"
    LABELS            "python")
endforeach ()

# The consumer is built with the outer build's generator, compilers and Python.
set(meray_consumer_args
  "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/Consumer"
  "-DCONSUMER_GENERATOR=${CMAKE_GENERATOR}"
  "-DCONSUMER_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
  "-DCONSUMER_C_COMPILER=${CMAKE_C_COMPILER}"
  "-DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
  "-DCONSUMER_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
  "-DPYTHON_EXECUTABLE=${Python3_EXECUTABLE}")
add_test(NAME ConsumerBuildTree
  COMMAND "${CMAKE_COMMAND}"
    ${meray_consumer_args}
    "-DCONSUMER_BINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/ConsumerBuildTree"
    "-Dmeray_DIR=${CMAKE_BINARY_DIR}/${MERAY_INSTALL_CMAKEDIR}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/Consumer/RunConsumer.cmake")
# Installs this build into a scratch prefix first, and imports the installed Python package
# too (which checks the install RPATHs).
add_test(NAME ConsumerInstallTree
  COMMAND "${CMAKE_COMMAND}"
    ${meray_consumer_args}
    "-DCONSUMER_BINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/ConsumerInstallTree"
    "-DINSTALL_FROM_BUILD_DIR=${CMAKE_BINARY_DIR}"
    "-DINSTALL_PREFIX=${CMAKE_CURRENT_BINARY_DIR}/ConsumerInstallTree/prefix"
    "-Dmeray_DIR=${CMAKE_CURRENT_BINARY_DIR}/ConsumerInstallTree/prefix/${MERAY_INSTALL_CMAKEDIR}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/Consumer/RunConsumer.cmake")
set_tests_properties(ConsumerBuildTree ConsumerInstallTree PROPERTIES
  TIMEOUT "${MERAY_TEST_TIMEOUT}"
  LABELS  "consumer")

# The ParaView plugin's tests (Plugin/Testing), when scripts/setup.sh has built the plugin in
# <build>/paraview: ctest looks for them at test time, so the order of the two builds does not matter.
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/meray_paraview_tests.cmake"
  "if (EXISTS \"${CMAKE_BINARY_DIR}/paraview/Testing/CTestTestfile.cmake\")\n"
  "  include(\"${CMAKE_BINARY_DIR}/paraview/Testing/CTestTestfile.cmake\")\n"
  "endif ()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_BINARY_DIR}/meray_paraview_tests.cmake")
