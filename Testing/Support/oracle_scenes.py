"""The exact oracle for whole images: scene files for the TestDefectOracle tool, the tool run,
and the per-pixel judgement of meray's path lengths against the exact ones.

The tool (``$MERAY_BUILD/bin/TestDefectOracle --scene SCENE --out OUT``, built from
``Testing/Cxx/TestDefectOracle.cxx`` when CGAL is found) computes, for every pixel's ray, the
exact inside length from the mesh's boundary-face crossings (``Testing/Cxx/ExactOracle.h``),
for the view-frame coordinates the renderer itself computes. This module takes the view from
the mapper itself (``vtkMERayVolumeMapper::ComputeRayView``, through ``meray.ray_view``), so
the rays and the geometry are exactly the renderer's.

The format is the tool's (see its header comment): scene "MRSC" version 1 (tetrahedra) or 2
(any linear cells), result "MROR" with three doubles per pixel: the length for the oracle's
perturbation 0, and the smallest and largest over all its perturbations (they differ only
for rays within boundary face planes, where several answers are correct); NaN where the
boundary crossings do not balance (no exact length). Self-contained on purpose: it depends
on the tool and on VTK, not on the benchmark scripts.

Why in Testing/Support: the tests judge meray by it, and scripts/robustness_table.py and
scripts/defects.py judge meray and VTK by it for docs/; one copy of the scene format and of the
judgement means a report and a test can never disagree about what a defective pixel is.
"""

import math
import os
import struct
import subprocess

import numpy as np

from meray.vtkcompat import cell_types_array

_HERE = os.path.dirname(os.path.abspath(__file__))
_SOURCE_ROOT = os.path.normpath(os.path.join(_HERE, os.pardir, os.pardir))

# float32 rounding of the mapper's path-length output (RenderToImage stores floats).
FLOAT32_RELATIVE = 2.0 ** -24


def tool_path():
    """The oracle tool of the build tree ($MERAY_BUILD, else build/ next to the sources), or
    None when it was not built (no CGAL)."""
    for build in (os.environ.get("MERAY_BUILD"), os.path.join(_SOURCE_ROOT, "build")):
        if build:
            path = os.path.join(build, "bin", "TestDefectOracle")
            if os.access(path, os.X_OK):
                return path
    return None


def view_of(grid, camera, width, height, ray_offset, volume=None):
    """The rays vtkMERayVolumeMapper.RenderToImage casts for ``grid`` seen by ``camera`` at
    width x height with RayOffset ``ray_offset`` (``volume``: its matrix, identity if None):
    the mapper's own view, so that the oracle's rays are the renderer's."""
    import meray

    return meray.grid_ray_view(grid, camera, width, height, ray_offset, volume)


def is_tetrahedral(grid):
    """Whether every cell of ``grid`` is a tetrahedron (the scene format's version 1)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import VTK_TETRA

    return bool(np.all(vtk_to_numpy(cell_types_array(grid)) == VTK_TETRA))


def write_scene(path, grid, view):
    """Writes ``grid`` (a vtkUnstructuredGrid of linear 3D cells) seen in ``view``."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    # The view maps points relative to its origin (0 but for meshes far from it), as the
    # renderer's own copy holds them: each difference exact there (vtkMERayInputTracker).
    pts = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64).reshape(-1, 3) - \
        np.asarray(view.origin, dtype=np.float64)
    cells = grid.GetCells()
    conn = vtk_to_numpy(cells.GetConnectivityArray()).astype(np.int64)
    tets = is_tetrahedral(grid)
    with open(path, "wb") as f:
        f.write(b"MRSC")
        f.write(struct.pack("<iiii", 1 if tets else 2, 1 if view.perspective else 0,
                            view.width, view.height))
        f.write(struct.pack("<5d", view.x0, view.dx, view.y0, view.dy, view.offset))
        f.write(struct.pack("<16d", *view.matrix))
        f.write(struct.pack("<qq", len(pts), grid.GetNumberOfCells()))
        f.write(pts.astype("<f8").tobytes())
        if not tets:
            f.write(struct.pack("<q", len(conn)))
        f.write(conn.astype("<i8").tobytes())
        if not tets:
            offsets = vtk_to_numpy(cells.GetOffsetsArray()).astype(np.int64)
            f.write(offsets.astype("<i8").tobytes())
            f.write(vtk_to_numpy(cell_types_array(grid)).astype(np.uint8).tobytes())


def read_result(path):
    """(exact, unbalanced): exact is (height, width, 3) float64, rows bottom first."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"MROR":
        raise ValueError(f"{path}: not an oracle result")
    version, w, h, unbalanced = struct.unpack("<iiiq", data[4:24])
    if version != 1:
        raise ValueError(f"{path}: oracle result version {version}")
    exact = np.frombuffer(data[24:], dtype="<f8").reshape(h, w, 3).copy()
    return exact, int(unbalanced)


def exact_lengths(grid, camera, width, height, ray_offset, workdir, name="scene", volume=None,
                  threads=2, timeout=600):
    """Runs the oracle on ``grid`` seen by ``camera``: returns (exact, unbalanced) with exact
    (height, width, 3) = (L for perturbation 0, smallest L, largest L), rows TOP first like
    meray.render_array."""
    tool = tool_path()
    if tool is None:
        raise FileNotFoundError("TestDefectOracle is not built (CGAL missing?)")
    view = view_of(grid, camera, width, height, ray_offset, volume)
    scene = os.path.join(workdir, name + ".scene")
    out = os.path.join(workdir, name + ".oracle")
    write_scene(scene, grid, view)
    proc = subprocess.run([tool, "--scene", scene, "--out", out, "--threads", str(threads)],
                          capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"oracle failed ({proc.returncode}): {proc.stderr.strip()}")
    exact, unbalanced = read_result(out)
    return exact[::-1].copy(), unbalanced


def judge_lengths(grid, camera, length, ray_offset, workdir, tolerance=None):
    """meray's path lengths ``length`` (rows top first, as meray.render_array gives them) for
    ``camera`` judged against the oracle on ``grid``, within ``tolerance`` (default 1e-9 of the
    diagonal): (Judgement, unbalanced)."""
    height, width = length.shape
    exact, unbalanced = exact_lengths(grid, camera, width, height, ray_offset, workdir)
    if tolerance is None:
        tolerance = 1e-9 * diagonal(grid.GetBounds())
    return judge(exact, length, tolerance), unbalanced


def diagonal(bounds):
    return math.sqrt(sum((bounds[2 * a + 1] - bounds[2 * a]) ** 2 for a in range(3)))


class Judgement:
    """Per-pixel verdicts of one path-length image against the exact lengths."""

    def __init__(self, **counts):
        self.__dict__.update(counts)

    def summary(self):
        return (f"{self.pixels} px, covered {self.covered}, MISSING {self.missing}, "
                f"wrong {self.wrong}, spurious {self.spurious}, ambiguous {self.ambiguous}, "
                f"no exact length {self.unbalanced}, max error {self.max_error:.3g}")


def judge(exact, length, absolute_tolerance):
    """Judges meray's path lengths ``length`` (h x w) against ``exact`` (h x w x 3).

    A pixel's answer is right when it is within ``tol`` of one of the oracle's answers
    (perturbation 0, the smallest, the largest), tol = float32 rounding of the length +
    ``absolute_tolerance``. Pixels whose every answer is positive (> tol) are *covered*; a
    covered pixel where meray gave exactly 0 is MISSING (the ray produced no segment), one
    with another wrong value is *wrong*; a pixel whose every answer is 0 and where meray gave
    more than tol is *spurious*. NaN (no exact length: the mesh overlaps itself) is left out.
    """
    L = np.asarray(length, dtype=np.float64)
    l0, lo, hi = exact[..., 0], exact[..., 1], exact[..., 2]
    known = np.isfinite(lo) & np.isfinite(hi) & np.isfinite(l0)
    with np.errstate(invalid="ignore"):
        tol = FLOAT32_RELATIVE * np.nan_to_num(np.maximum(hi, L)) + absolute_tolerance
        near = (np.abs(L - lo) <= tol) | (np.abs(L - hi) <= tol) | (np.abs(L - l0) <= tol)
        covered = known & (lo > tol)
        blank = known & (hi <= tol)
        missing = covered & (L == 0.0)
        wrong = covered & ~near & ~missing
        spurious = blank & (L > tol)
        # Grazing rays with several answers: any one of them is right.
        ambiguous = known & ~covered & ~blank
        wrong |= ambiguous & ~near
        # A NaN or infinite path length is wrong wherever the oracle has an answer.
        wrong |= known & ~np.isfinite(L) & ~spurious
        err = np.where(known, np.minimum(np.minimum(np.abs(L - lo), np.abs(L - hi)),
                                         np.abs(L - l0)), 0.0)
    return Judgement(pixels=int(L.size), covered=int(covered.sum()), missing=int(missing.sum()),
                     wrong=int(wrong.sum()), spurious=int(spurious.sum()),
                     ambiguous=int(ambiguous.sum()), unbalanced=int((~known).sum()),
                     max_error=float(err.max()) if err.size else 0.0,
                     missing_mask=missing, wrong_mask=wrong, spurious_mask=spurious,
                     covered_mask=covered, known_mask=known)


def homogeneous_alpha(length, sigma):
    """Opacity of a homogeneous medium of attenuation ``sigma`` after path length ``length``
    (emission-absorption: alpha = 1 - exp(-sigma L))."""
    return 1.0 - np.exp(-sigma * np.asarray(length, dtype=np.float64))
