"""bin/meray pvbatch in the environment of a user of the meray VTK module: LD_LIBRARY_PATH holding
the VTK-module build's lib/ (its VTK 9.1 libmerayFilters.so, as after building the README's C++
consumer) and PYTHONPATH holding Debian's dist-packages (VTK 9.1's vtkmodules). Neither may
reach ParaView (VTK 9.2): either one loaded into pvbatch crashes it. The plugin must render with
ME-Ray exactly as in a clean environment, and the user's other paths must stay. A folder with
another ParaView build of meray's libraries is dropped from LD_LIBRARY_PATH.

Run by ctest from the plugin build (Plugin/Testing/CMakeLists.txt) with /usr/bin/python3:
  MERAY_SOURCE_DIR  the repository
  MERAY_BUILD       the VTK-module build tree (its paraview/ holds the plugin)
  MERAY_TEST_OUTPUT scratch directory for images and records
"""
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from meray.render import read_png
from plugin_support import BUILD, OUT, SOURCE, run_meray

SCENE = Path(__file__).resolve().parent / "paraview_scene.py"
PLUGIN_DIR = BUILD / "paraview" / "lib" / "paraview-5.11" / "plugins" / "MERay"
PARAVIEW_SITE = BUILD / "paraview-python" / "usr" / "lib" / "python3" / "dist-packages"
DEBIAN_SITE = Path("/usr/lib/python3/dist-packages")
# Directories of the user's own that hold nothing of VTK or meray: the launcher must pass them on.
USER_LIB = OUT / "user-lib"
USER_PYTHON = OUT / "user-python"

# Runs paraview_scene.py inside pvbatch, then records what the launcher handed ParaView and which
# meray libraries the process mapped: an image alone would not tell whose libmerayFilters drew it.
PROBE = '''\
import json, os, runpy, sys
record_path, scene = sys.argv[1], sys.argv[2]
sys.argv = sys.argv[2:]
runpy.run_path(scene, run_name="__main__")
import vtkmodules
with open("/proc/self/maps") as maps:
    mapped = sorted({line.split()[-1] for line in maps if "/" in line and (
        os.path.basename(line.split()[-1]).startswith("libmeray")
        or line.rstrip().endswith("/MERay.so"))})
with open(record_path, "w") as f:
    json.dump({
        "LD_LIBRARY_PATH": os.environ.get("LD_LIBRARY_PATH"),
        "PYTHONPATH": os.environ.get("PYTHONPATH"),
        "sys_path": sys.path,
        "vtkmodules": vtkmodules.__file__,
        "mapped": mapped,
    }, f, indent=1)
'''

VTK_MODULE_LIB = str(BUILD / "lib")
# Another ParaView build of meray (a second checkout, an install): its -pv5.11 libraries have the
# plugin's names, so on LD_LIBRARY_PATH they would be loaded instead of the plugin's own.
OTHER_PLUGIN_LIB = OUT / "other-plugin-lib"
CASES = {
    "ld_library_path": {"LD_LIBRARY_PATH": f"{VTK_MODULE_LIB}:{USER_LIB}"},
    "other_plugin": {"LD_LIBRARY_PATH": f"{OTHER_PLUGIN_LIB}:{USER_LIB}"},
    "pythonpath": {"PYTHONPATH": f"{DEBIAN_SITE}:{USER_PYTHON}"},
    # What a user of the VTK module's Python and C++ API has set (README): both at once.
    "both": {
        "LD_LIBRARY_PATH": f"{USER_LIB}:{VTK_MODULE_LIB}",
        "PYTHONPATH": f"{BUILD / 'lib' / 'python3' / 'dist-packages'}:{VTK_MODULE_LIB}:"
                      f"{DEBIAN_SITE}:{USER_PYTHON}",
    },
}


def run(args, env_vars, timeout=600):
    """bin/meray with exactly env_vars of the variables under test (not this interpreter's)."""
    return run_meray(args, env_vars, drop=("PYTHONPATH", "PYTHONHOME", "LD_LIBRARY_PATH"),
                     timeout=timeout)


def scene(name, env_vars):
    """Renders a small paraview_scene.py inside the probe: (image, its record, the probe's)."""
    OUT.mkdir(parents=True, exist_ok=True)
    USER_LIB.mkdir(exist_ok=True)
    USER_PYTHON.mkdir(exist_ok=True)
    OTHER_PLUGIN_LIB.mkdir(exist_ok=True)
    for library in PLUGIN_DIR.glob("libmeray*-pv*.so*"):
        target = OTHER_PLUGIN_LIB / library.name
        if not target.exists():
            shutil.copy2(library, target)
    probe = OUT / "launcher_probe.py"
    probe.write_text(PROBE)
    prefix = OUT / name
    result = run(["pvbatch", probe, prefix.with_suffix(".env.json"), SCENE, "--out", prefix,
                  "--size", "128", "128"], env_vars)
    assert result.returncode == 0, (
        f"pvbatch failed ({result.returncode}) with {env_vars}:\n{result.stderr[-3000:]}")
    return (read_png(prefix.with_suffix(".png")),
            json.loads(prefix.with_suffix(".json").read_text()),
            json.loads(prefix.with_suffix(".env.json").read_text()))


@pytest.fixture(scope="module")
def clean():
    return scene("clean", {})


def assert_rendered_by_plugin(record, probe):
    assert record["mapper"] == "ME-Ray" and "ME-Ray" in record["available"], record["available"]
    assert any(path.endswith("/MERay.so") for path in probe["mapped"]), probe["mapped"]
    foreign = [p for p in probe["mapped"] if Path(p).parent.resolve() != PLUGIN_DIR.resolve()]
    assert not foreign, f"meray libraries from outside the plugin: {foreign}"


def test01_clean_environment(clean):
    """Without the variables: the plugin renders the scene with ME-Ray, and it is not blank."""
    image, record, probe = clean
    assert_rendered_by_plugin(record, probe)
    assert image[..., :3].max() > 100 and (image[..., :3] > 20).any(axis=-1).mean() > 0.1, (
        "the scene must be visible")


@pytest.mark.parametrize("case", sorted(CASES))
def test02_user_environment(clean, case):
    """With the VTK-module user's LD_LIBRARY_PATH and/or PYTHONPATH: pvbatch exits 0, only the
    plugin's own meray libraries are loaded, ParaView's vtkmodules is imported, the image equals
    the clean environment's byte for byte, and the user's other paths reach ParaView."""
    env_vars = CASES[case]
    image, record, probe = scene(case, env_vars)
    assert_rendered_by_plugin(record, probe)
    assert probe["vtkmodules"].startswith(str(PARAVIEW_SITE) + "/"), probe["vtkmodules"]
    reference, _, _ = clean
    assert image.shape == reference.shape and np.array_equal(image, reference), (
        f"{case}: image differs from the clean environment's in "
        f"{int((image != reference).any(axis=-1).sum())} pixels")
    if case == "other_plugin":
        # The other build's folder is dropped; the rest stays, in order.
        assert probe["LD_LIBRARY_PATH"] == str(USER_LIB), probe["LD_LIBRARY_PATH"]
    elif "LD_LIBRARY_PATH" in env_vars:
        # The VTK module's libmerayFilters.so has another name than the plugin's: it stays.
        assert probe["LD_LIBRARY_PATH"] == env_vars["LD_LIBRARY_PATH"], probe["LD_LIBRARY_PATH"]
    else:
        assert probe["LD_LIBRARY_PATH"] is None, probe["LD_LIBRARY_PATH"]
    user_python = env_vars.get("PYTHONPATH")
    expected = f"{PARAVIEW_SITE}:{user_python}" if user_python else str(PARAVIEW_SITE)
    assert probe["PYTHONPATH"] == expected, probe["PYTHONPATH"]
