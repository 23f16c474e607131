"""Tests of `meray render`'s PLOT3D input, PPM output and --orbit, and of `meray info`, run as a
user would (bin/meray in a subprocess with no DISPLAY, as in test_cli.py)."""

import json
import os
import re
import sys

import numpy as np
import pytest

from meray.render import read_png
from cli_runs import DATA, ROOT, assert_clean_failure, run

build = os.environ.get("MERAY_BUILD")
if build:
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))

XYZ = os.path.join(DATA, "combxyz.bin")
Q = os.path.join(DATA, "combq.bin")
SMALL = ("--size", "64x48")
# Pina 2005, Table 3, the combustion chamber: vertices, boundary vertices, faces, boundary
# faces, cells.
TABLE3_ROW = {"vertices": 47025, "boundary_vertices": 7810, "faces": 437888,
              "boundary_faces": 15616, "cells": 215040}


def read_ppm(path):
    """(header fields, (height, width, 3) uint8 array rows top first) of a binary PPM."""
    data = open(path, "rb").read()
    match = re.match(rb"P6\n(\d+) (\d+)\n(\d+)\n", data)
    assert match, data[:20]
    width, height, maxval = (int(v) for v in match.groups())
    pixels = np.frombuffer(data[match.end():], dtype=np.uint8)
    assert pixels.size == width * height * 3, (pixels.size, width, height)
    return (width, height, maxval), pixels.reshape(height, width, 3)


def render(tmp_path, name, *args):
    out = tmp_path / name
    result = run("render", *SMALL, *args, "-o", str(out))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "lost rays: 0, missing rays: 0" in result.stdout
    return result, out


# ---------------------------------------------------------------------------
# PLOT3D input
# ---------------------------------------------------------------------------


def test01_plot3d_by_name_and_number_same_image_as_bundled(tmp_path):
    """The PLOT3D files read with --q give the image of meray.data.combustion_chamber() (the
    bundled default, same camera), by function name or number, tetrahedralised or native."""
    for cells in ((), ("--hexahedra",)):
        _, bundled = render(tmp_path, "bundled.png", *cells)
        reference = read_png(bundled)
        assert np.any(reference[..., :3] != 0)
        for function in ("Density", "100", "density"):
            result, out = render(tmp_path, f"p3d_{function}.png", XYZ, "--q", Q,
                                 "--function", function, *cells)
            assert "PLOT3D, Density 100" in result.stdout
            assert ("43,008 hexahedra" if cells else "215,040 tetrahedra") in result.stdout
            # 0 tolerance: the same grid through the same code path.
            assert np.array_equal(read_png(out), reference), (function, cells)


def test02_plot3d_other_function(tmp_path):
    """Pressure (110) by name, number and spaced lower case: one image, not Density's."""
    images = []
    for function in ("Pressure", "110", "pressure"):
        result, out = render(tmp_path, f"pressure_{function}.png", XYZ, "--q", Q,
                             "--function", function)
        assert "array:    Pressure (point data" in result.stdout
        images.append(read_png(out))
    assert all(np.array_equal(images[0], image) for image in images[1:])
    result, out = render(tmp_path, "velocity.png", XYZ, "--q", Q, "--function",
                         "velocity magnitude")
    assert "VelocityMagnitude (point data" in result.stdout
    _, density = render(tmp_path, "density.png")
    differing = np.any(images[0] != read_png(density), axis=-1).mean()
    assert differing > 0.05, differing
    # The bundled chamber takes --function as well.
    result, out = render(tmp_path, "bundled_pressure.png", "--function", "110")
    assert np.array_equal(read_png(out), images[0])


def test03_bad_plot3d_input(tmp_path):
    short_q = tmp_path / "short_q.bin"
    short_q.write_bytes(open(Q, "rb").read()[:100000])
    text = tmp_path / "text.bin"
    text.write_text("not a PLOT3D file\n")
    out = str(tmp_path / "bad.png")
    cases = [
        ((XYZ,), 1, "--q"),  # the XYZ file without its Q file
        ((XYZ, "--q", str(tmp_path / "missing.bin")), 1, "no such file"),
        ((XYZ, "--q", str(short_q)), 1, "premature end-of-file"),
        ((XYZ, "--q", XYZ), 1, "cannot read PLOT3D"),  # sizes that do not match
        ((str(text), "--q", str(text)), 1, "cannot read PLOT3D"),
        ((XYZ, "--q", Q, "--function", "Vorticity"), 1, "unknown PLOT3D function 'Vorticity'"),
        ((XYZ, "--q", Q, "--function", "999"), 1, "Density 100"),
        ((XYZ, "--q", Q, "--function", "112"), 1, "no finite MachNumber"),
        ((XYZ, "--q", Q, "--function", "140"), 1, "no InternalEnergy"),
        (("--q", Q), 2, "XYZ file as FILE"),
        ((os.path.join(DATA, "limb_ugrid.vtk"), "--function", "100"), 2, "--function"),
        ((os.path.join(DATA, "limb_ugrid.vtk"), "--hexahedra"), 2, "--hexahedra"),
    ]
    for args, status, needle in cases:
        result = run("render", *SMALL, *args, "-o", out)
        assert_clean_failure(result, status, needle)
        assert not os.path.exists(out)


# ---------------------------------------------------------------------------
# PPM output
# ---------------------------------------------------------------------------


def test04_ppm_output_equals_png(tmp_path):
    for background in (("0", "0", "0"), ("1", "0.5", "0.25")):
        _, png = render(tmp_path, "image.png", "--background", *background, "--azimuth", "10")
        result, ppm = render(tmp_path, "image.PPM", "--background", *background,
                             "--azimuth", "10")
        assert f"wrote:    {ppm} (64 x 48)" in result.stdout
        assert open(ppm, "rb").read(3) == b"P6\n"
        header, pixels = read_ppm(ppm)
        assert header == (64, 48, 255)
        reference = read_png(png)
        assert reference.shape == (48, 64, 3)
        # 0 tolerance, row order included: the same 8-bit values.
        assert np.array_equal(pixels, reference)
        assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10


def test05_unknown_output_type(tmp_path):
    for name in ("image.jpg", "image", "image.png.txt"):
        result = run("render", *SMALL, "-o", str(tmp_path / name))
        assert_clean_failure(result, 2, "unknown image type", ".ppm")
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------------------
# --orbit
# ---------------------------------------------------------------------------


def test06_orbit_pattern(tmp_path):
    pattern = tmp_path / "frames" / "%04d.png"
    result = run("render", *SMALL, "--orbit", "4", "--threads", "1", "-o", str(pattern))
    assert result.returncode == 0, result.stdout + result.stderr
    names = sorted(os.listdir(tmp_path / "frames"))
    assert names == [f"{i:04d}.png" for i in range(4)]
    images = [read_png(tmp_path / "frames" / name) for name in names]
    for i in range(4):
        for j in range(i + 1, 4):
            assert not np.array_equal(images[i], images[j]), (i, j)
    lines = [line for line in result.stdout.splitlines() if line.startswith("frame ")]
    assert len(lines) == 4, result.stdout
    azimuths = [float(re.search(r"azimuth\s+(-?[\d.]+)", line).group(1)) for line in lines]
    assert azimuths == [-40.0, 50.0, 140.0, -130.0]
    assert "incl. topology" in lines[0]
    assert all("incl. topology" not in line for line in lines[1:])
    for i, line in enumerate(lines):
        assert re.search(r", \d+\.\d{3} s \(", line), line
        assert line.endswith(str(tmp_path / "frames" / f"{i:04d}.png")), line
    # The first frame is the image a plain render writes.
    _, single = render(tmp_path, "single.png", "--threads", "1")
    assert np.array_equal(images[0], read_png(single))


def test07_orbit_plain_name_and_ppm(tmp_path):
    out = tmp_path / "new" / "sub" / "movie.ppm"
    result = run("render", *SMALL, "--orbit", "3", "-o", str(out))
    assert result.returncode == 0, result.stdout + result.stderr
    names = sorted(os.listdir(tmp_path / "new" / "sub"))
    assert names == ["movie_0000.ppm", "movie_0001.ppm", "movie_0002.ppm"]
    for name in names:
        header, pixels = read_ppm(tmp_path / "new" / "sub" / name)
        assert header == (64, 48, 255) and pixels.any()
    assert "120 deg azimuth steps" in result.stdout


def test08_orbit_usage_errors(tmp_path):
    for args, needle in [
        (("--orbit", "3", "--frames", "2"), "not allowed with"),
        (("--orbit", "0"), "must be >= 1"),
        (("--orbit", "3", "-o", str(tmp_path / "a%d_%d.png")), "integer field"),
        (("--orbit", "3", "-o", str(tmp_path / "fixed%%.png")), "integer field"),
    ]:
        assert_clean_failure(run("render", *SMALL, *args), 2, needle)
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------------------
# meray info
# ---------------------------------------------------------------------------


def info_text_table3(text):
    found = {}
    for key in TABLE3_ROW:
        label = key.replace("_", " ")
        match = re.search(rf"^\s+{label}:\s+([\d,]+)$", text, re.M)
        assert match, (label, text)
        found[key] = int(match.group(1).replace(",", ""))
    return found


def memory_rows(text):
    """{(mode, size): [MiB values]} of the text report's memory table."""
    rows = {}
    for mode, size, values in re.findall(r"^\s+(ME|EME)\s+(\d+)x\d+\s+([\d. ]+)$", text, re.M):
        rows[(mode, int(size))] = [float(v) for v in values.split()]
    return rows


def test09_info_thesis_table3_and_json():
    """The bundled chamber, tetrahedralised: the thesis' Table 3 row, exactly; --json holds the
    same report as the text."""
    result = run("info", "--sizes", "32,64", "--threads", "1")
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stderr == ""
    text = result.stdout
    assert info_text_table3(text) == TABLE3_ROW
    assert "47,025" in text and "7,810" in text and "437,888" in text and "15,616" in text
    assert "cells:    tetra 215,040" in text
    assert re.search(r"Density \(point, active\): \[0\.19781\d*, 0\.71041\d*\]", text), text
    # The README shows this output: all but the measured memory must be current.
    readme = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    shown = readme[readme.index("$ bin/meray info\n") + len("$ bin/meray info\n"):]
    head = text[:text.index("memory:")]
    assert shown.startswith(head), "README's 'meray info' output is stale"

    as_json = run("info", "--sizes", "32,64", "--threads", "1", "--json")
    assert as_json.returncode == 0, as_json.stderr
    report = json.loads(as_json.stdout)
    assert report["table3"] == TABLE3_ROW
    assert report["cell_types"] == {"tetra": 215040}
    assert report["input"] in text
    names = [(a["name"], a["association"]) for a in report["arrays"]]
    assert names == [("Density", "point"), ("Momentum", "point"), ("StagnationEnergy", "point")]
    for a in report["arrays"]:
        assert f"{a['name']} ({a['association']}" in text
        assert f"[{a['range'][0]:.6g}, {a['range'][1]:.6g}]" in text
    rows = memory_rows(text)
    assert sorted(rows) == [("EME", 32), ("EME", 64), ("ME", 32), ("ME", 64)]
    keys = ["auxiliary", "neighbours", "view_points", "face_cache", "entry_lists", "copies",
            "preint_table", "visibility"]
    for row in report["memory"]:
        # One thread: the same frame, the same bytes; the text rounds to 0.01 MiB.
        expected = [round(row[key] / 2**20, 2) for key in keys]
        assert rows[(row["mode"], row["size"])] == pytest.approx(expected, abs=0.0051), row


def test10_info_faces_match_numpy():
    """The core's counts against NumPy's: unique sorted face tuples, boundary faces are the ones
    seen once (tetrahedra: triangles; hexahedra: the thesis counts each quadrilateral once)."""
    import meray
    from vtkmodules.util.numpy_support import vtk_to_numpy

    for hexahedra, corners in ((False, 4), (True, 8)):
        grid = meray.data.combustion_chamber(tetrahedra=not hexahedra)
        conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, corners)
        if hexahedra:
            local = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6),
                     (3, 0, 4, 7)]
        else:
            local = [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
        faces = np.sort(np.concatenate([conn[:, list(f)] for f in local]), axis=1)
        unique, seen = np.unique(faces, axis=0, return_counts=True)
        assert seen.max() == 2
        boundary = unique[seen == 1]
        expected = {"vertices": grid.GetNumberOfPoints(),
                    "boundary_vertices": len(np.unique(boundary)),
                    "faces": len(unique), "boundary_faces": len(boundary),
                    "cells": grid.GetNumberOfCells()}
        args = ["info", "--sizes", "16", "--json"] + (["--hexahedra"] if hexahedra else [])
        result = run(*args)
        assert result.returncode == 0, result.stderr
        report = json.loads(result.stdout)
        assert report["table3"] == expected
        if hexahedra:
            assert expected == {"vertices": 47025, "boundary_vertices": 7810, "faces": 132928,
                                "boundary_faces": 7808, "cells": 43008}
            assert report["cell_types"] == {"hexahedron": 43008}
        else:
            assert expected == TABLE3_ROW


def test11_info_memory_measured_at_thesis_sizes():
    """Tables 4 and 5: ME and EME at 128^2 ... 1024^2, from the mapper's byte counts."""
    # One thread: with two, the tile entry scratch is each thread's peak over the tiles it
    # happened to take, which moves by more than the entry lists grow from 128^2 to 256^2 (the
    # sum of two threads' peaks gave 229,588 B at 128^2 against 226,212 B at 256^2 once).
    result = run("info", "--json", "--threads", "1", timeout=550)
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)["memory"]
    assert [(r["mode"], r["size"]) for r in rows] == [
        (mode, size) for mode in ("ME", "EME") for size in (128, 256, 512, 1024)]
    by = {(r["mode"], r["size"]): r for r in rows}
    for mode in ("ME", "EME"):
        entries = [by[(mode, size)]["entry_lists"] for size in (128, 256, 512, 1024)]
        assert all(a < b for a, b in zip(entries, entries[1:])), (mode, entries)
        totals = [by[(mode, size)]["auxiliary"] for size in (128, 256, 512, 1024)]
        assert all(a < b for a, b in zip(totals, totals[1:])), (mode, totals)
    for size in (128, 256, 512, 1024):
        me, eme = by[("ME", size)], by[("EME", size)]
        assert eme["auxiliary"] < me["auxiliary"], size
        assert eme["face_cache"] == 0 < me["face_cache"]
        assert me["cached_faces"] == 0  # tetrahedra: ME's cell records, no face records
        assert me["neighbours"] == eme["neighbours"] > 0
        parts = sum(me[k] for k in ("neighbours", "view_points", "face_cache", "entry_lists",
                                    "copies", "preint_table", "visibility"))
        assert me["auxiliary"] == parts


def test12_info_other_inputs(tmp_path):
    """.vtk, .off (written by vtkMERayOFFWriter) and PLOT3D with --q; errors as in render."""
    import meray

    limb = run("info", os.path.join(DATA, "limb_ugrid.vtk"), "--sizes", "16", "--json")
    assert limb.returncode == 0, limb.stderr
    report = json.loads(limb.stdout)
    t = report["table3"]
    assert (t["vertices"], t["cells"]) == (10926, 58977)
    assert 4 * t["cells"] == 2 * t["faces"] - t["boundary_faces"]
    assert [a["name"] for a in report["arrays"]] == ["chem_0"]

    off = tmp_path / "chamber.off"
    writer = meray.vtkMERayOFFWriter()
    writer.SetInputData(meray.data.combustion_chamber())
    writer.SetFileName(str(off))
    writer.Write()
    from_off = run("info", str(off), "--sizes", "16")
    assert from_off.returncode == 0, from_off.stderr
    assert info_text_table3(from_off.stdout) == TABLE3_ROW

    plot3d = run("info", XYZ, "--q", Q, "--function", "Pressure", "--hexahedra", "--sizes", "16")
    assert plot3d.returncode == 0, plot3d.stderr
    assert "PLOT3D, Pressure 110, hexahedra" in plot3d.stdout
    assert "Pressure (point, active)" in plot3d.stdout
    assert "cells:    hexahedron 43,008" in plot3d.stdout

    assert_clean_failure(run("info", XYZ), 1, "--q")
    assert_clean_failure(run("info", str(tmp_path / "none.vtu")), 1, "no such file")
    assert_clean_failure(run("info", "--sizes", "0"), 2, "--sizes")
    assert_clean_failure(run("info", "--array", "nothing", "--sizes", "16"), 1, "nothing")
    help_text = run("info", "--help").stdout
    for option in ("--q", "--function", "--hexahedra", "--json", "--sizes"):
        assert option in help_text, option


def test13_help_examples_run(tmp_path):
    """The PLOT3D, --orbit and info examples of --help run as printed (from a directory that has
    Data/), with a smaller image and fewer sizes appended so they stay quick."""
    import shlex

    os.symlink(DATA, tmp_path / "Data")
    lines = [line.strip() for line in run("render", "--help").stdout.splitlines()]
    lines += [line.strip() for line in run("info", "--help").stdout.splitlines()]
    lines += [line.strip() for line in run("--help").stdout.splitlines()]
    examples = [line for line in lines if line.startswith("bin/meray ")
                and ("--q" in line or "--orbit" in line or line.startswith("bin/meray info"))]
    assert len(examples) >= 5, examples
    for example in dict.fromkeys(examples):
        args = shlex.split(example)[1:]
        extra = ["--sizes", "16"] if args[0] == "info" else ["--size", "32x32"]
        result = run(*args, *extra, cwd=tmp_path)
        assert result.returncode == 0, (example, result.stderr)
        if "--orbit" in args:
            pattern = args[args.index("-o") + 1]
            count = int(args[args.index("--orbit") + 1])
            assert len(os.listdir(tmp_path / os.path.dirname(pattern))) == count
        elif args[0] == "render":
            assert (tmp_path / args[args.index("-o") + 1]).is_file()
        else:
            assert "boundary faces:" in result.stdout or '"boundary_faces"' in result.stdout
