# The plugin's tests: Python/test_paraview.py and test_launcher.py, run by Debian's /usr/bin/python3
# with the meray VTK module (VTK 9.1) of MERAY_BUILD_DIR, drive bin/meray pvbatch / paraview and
# compare. Each group is its own ctest test, so that ctest -j runs them side by side.
set(MERAY_BUILD_DIR "${CMAKE_BINARY_DIR}/.." CACHE PATH
  "The meray VTK-module build tree (scripts/setup.sh builds the plugin in its paraview/)")
get_filename_component(meray_build "${MERAY_BUILD_DIR}" ABSOLUTE)
get_filename_component(meray_source "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(meray_test_output "${CMAKE_BINARY_DIR}/Testing/Temporary")
file(MAKE_DIRECTORY "${meray_test_output}")
# paraview_<name>: pytest with ARGN, each test in the same environment and its own scratch folder.
function (meray_add_plugin_test name)
  add_test(NAME "paraview_${name}"
    COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider ${ARGN})
  set_tests_properties("paraview_${name}" PROPERTIES
    WORKING_DIRECTORY "${meray_test_output}"
    ENVIRONMENT "MERAY_SOURCE_DIR=${meray_source};MERAY_BUILD=${meray_build};MERAY_TEST_OUTPUT=${meray_test_output}/${name};PYTHONPATH=${meray_build}/lib/python3/dist-packages:${meray_build}/lib;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 900
    LABELS "paraview")
endfunction ()

set(meray_groups
  "serial:test01 or test02 or test03 or test08 or test09 or test13 or test15"
  "mpi:test04 or test12 or test14"
  "bad_input:test05 or test06"
  "gui:test07 or test11"
  "gui_drag:test10")
foreach (meray_group IN LISTS meray_groups)
  string(REGEX REPLACE ":.*" "" meray_name "${meray_group}")
  string(REGEX REPLACE "^[^:]*:" "" meray_select "${meray_group}")
  meray_add_plugin_test("${meray_name}" -k "${meray_select}"
    "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_paraview.py")
endforeach ()
# bin/meray pvbatch with a VTK-module user's LD_LIBRARY_PATH and PYTHONPATH.
meray_add_plugin_test(launcher "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_launcher.py")
