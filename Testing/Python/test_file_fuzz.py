"""Damaged grid files never crash meray: seeded random damage to legacy .vtk (ASCII and binary)
and .vtu files (ASCII, appended raw, inline base64), read by `meray info` and rendered by
`meray render` (issue 25). Every run either succeeds or ends with one line on stderr and exit 1:
never a signal, an abort or a traceback. The damage: bytes overwritten at random, the file cut
short, a stretch of it repeated, or a number replaced by one a reader may trust too far (huge,
negative, NaN, infinite).

Found by it: a repeated stretch of a .vtu's appended data gave VTK's XML reader a block size
taken from garbage, and its std::bad_alloc aborted the process (vtkMERayGuardedUpdate).
"""
import os
import random
import re
import subprocess

import pytest

import meshes
from cli_runs import LAUNCHER, DATA

SEED = 2026
FILES = 40  # damaged files; each is read by `meray info`, every fourth also rendered
NUMBERS = ["999999999999", "-1", "nan", "inf", "0", "1e308", "4294967296"]


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridWriter
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    folder = tmp_path_factory.mktemp("fuzz-sources")
    grid = meshes.delaunay_grid(points=60, seed=3)
    paths = []
    for name, binary in (("ascii.vtk", False), ("binary.vtk", True)):
        writer = vtkUnstructuredGridWriter()
        writer.SetFileName(str(folder / name))
        writer.SetInputData(grid)
        if binary:
            writer.SetFileTypeToBinary()
        writer.Write()
        paths.append(folder / name)
    for name, mode in (("ascii.vtu", "Ascii"), ("appended.vtu", "Appended"),
                       ("base64.vtu", "Binary")):
        writer = vtkXMLUnstructuredGridWriter()
        writer.SetFileName(str(folder / name))
        writer.SetInputData(grid)
        getattr(writer, f"SetDataModeTo{mode}")()
        writer.EncodeAppendedDataOff()
        writer.Write()
        paths.append(folder / name)
    return paths


def damage(data, rng):
    """One kind of damage, chosen by `rng`: (damaged bytes, the kind's name)."""
    kind = rng.choice(["bytes", "truncate", "repeat", "number"])
    data = bytearray(data)
    if kind == "bytes":
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(len(data))] = rng.randrange(256)
    elif kind == "truncate":
        data = data[: rng.randrange(len(data))]
    elif kind == "repeat":
        start = rng.randrange(len(data))
        data[start:start] = data[start: start + rng.randint(1, 200)]
    else:
        text = data.decode("latin-1")
        spans = [m.span() for m in re.finditer(r"-?\d+(\.\d+)?(e[-+]?\d+)?", text)]
        start, end = rng.choice(spans)
        data = bytearray((text[:start] + rng.choice(NUMBERS) + text[end:]).encode("latin-1"))
    return bytes(data), kind


def run(*args):
    env = dict(os.environ, MERAY_DATA=DATA)
    build = os.environ.get("MERAY_BUILD")
    if build:
        env["MERAY_BUILD_DIR"] = build
    return subprocess.run(["env", "-u", "DISPLAY", LAUNCHER, *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=300)


def test_damaged_files_never_crash(sources, tmp_path, figures):
    rng = random.Random(SEED)
    outcomes = {"read": 0, "refused": 0}
    crashes = []
    for k in range(FILES):
        source = sources[k % len(sources)]
        data, kind = damage(source.read_bytes(), rng)
        path = tmp_path / f"damaged{k:02d}{source.suffix}"
        path.write_bytes(data)
        commands = [["info", path]]
        if k % 4 == 0:
            commands.append(["render", path, "--size", "24x24", "-o", tmp_path / f"{k}.png"])
        for command in commands:
            result = run(*command)
            lines = [line for line in result.stderr.splitlines() if line.strip()]
            clean = result.returncode == 0 or (
                result.returncode == 1 and len(lines) == 1 and "error" in lines[0])
            if not clean or "Traceback" in result.stderr:
                crashes.append(f"{path.name} ({source.name}, {kind}), meray {command[0]}: exit "
                               f"{result.returncode}: {result.stderr.strip()[-300:]}")
            elif command[0] == "info":
                outcomes["read" if result.returncode == 0 else "refused"] += 1
    figures("F file fuzz", f"seed {SEED}, {FILES} damaged files ({len(sources)} formats): "
            f"{outcomes['read']} read, {outcomes['refused']} refused with one line, "
            f"{len(crashes)} crashes")
    assert not crashes, "\n".join(crashes)
    assert outcomes["refused"] >= FILES // 4, f"the damage must hurt: {outcomes}"
