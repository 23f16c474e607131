# Sourced by the pip scripts: the folder holding the wheel SDK archive of a VTK version.
#   vtk_sdk_dir VERSION   prints the folder of vtk-sdk-VERSION-cp311-linux_x86_64.tar.xz, looked
#                         for in $MERAY_VTK_SDK_DIR, then third_party/vtk-sdk (9.7.0 ships there,
#                         so CI needs nothing outside the repository), then ../shared/vtk-sdk next
#                         to the repository; fails with a message when it is in none.
vtk_sdk_dir() {
  local archive="vtk-sdk-$1-cp311-linux_x86_64.tar.xz" dir
  for dir in "${MERAY_VTK_SDK_DIR:-}" "$root/third_party/vtk-sdk" "$root/../shared/vtk-sdk"; do
    if [ -n "$dir" ] && [ -f "$dir/$archive" ]; then
      (cd "$dir" && pwd)
      return 0
    fi
  done
  echo "$(basename "$0"): $archive not found (set MERAY_VTK_SDK_DIR to its folder)" >&2
  return 1
}
