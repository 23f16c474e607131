"""The stress scenes of test_render_oracle (the literal cases of issue 14 and the seeded random
scenes), with the mapper settings and the homogeneous medium they are judged in, and each scene's
exact path lengths from the oracle.

Why here and not in the test: scripts/robustness_table.py renders these same scenes with VTK's
mappers too, for the table in docs/robustness_table.md. A script that imports a test module
drags pytest and the test's fixtures along and breaks when a test is renamed; a test that imports
a script depends on a benchmark. Both import this module instead, so the scenes exist once and a
change to one is a change to the table and to the test together.
"""

import tempfile

import numpy as np

import meray
import oracle_scenes
from meray.options import set_walk
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkCellArray, vtkUnstructuredGrid
from vtkmodules.vtkRenderingCore import vtkCamera, vtkRenderer

# Of the scene's bounding-box diagonal: why 1e-9, test_render_oracle's docstring.
TOLERANCE = 1e-9
# VTK truncates its image to bytes (up to 1/255 below the exact value), then its image goes
# through the display helper's filter (modelled: <= 1.02/255 measured), and VTK works in
# float32 and un-projects pixels a little differently (a few tenths of a byte): 3/255. Beyond
# it a VTK pixel is wrong (its ray lost its way). The counts barely depend on the threshold
# there (measured at 2, 3, 4/255: parallel 113, 108, 104; perspective 128, 123, 120).
VTK_TOLERANCE = 3.0 / 255.0


# ---------------------------------------------------------------------------------------------
# Meshes
# ---------------------------------------------------------------------------------------------


def tet_grid(points, tets):
    """A vtkUnstructuredGrid of tetrahedra with double points and point scalar x + 2y + 3z."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    tets = np.ascontiguousarray(tets, dtype=np.int64)
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(points, deep=True))
    grid.SetPoints(pts)
    conn = np.hstack([np.full((len(tets), 1), 4, dtype=np.int64), tets]).ravel()
    cells = vtkCellArray()
    cells.SetCells(len(tets), numpy_to_vtkIdTypeArray(conn, deep=True))
    grid.SetCells(VTK_TETRA, cells)
    s = numpy_to_vtk(points @ np.array([1.0, 2.0, 3.0]), deep=True)
    s.SetName("s")
    grid.GetPointData().SetScalars(s)
    return grid


def points_and_tets(grid):
    pts = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64).reshape(-1, 3)
    tets = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).astype(np.int64).reshape(-1, 4)
    return pts, tets


def lattice(n, five):
    """n^3 unit cubes, 5 (alternating, as MakeGrid in TestHelpers.h) or 6 tets each."""
    r = np.arange(n + 1, dtype=np.float64)
    z, y, x = np.meshgrid(r, r, r, indexing="ij")
    points = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    tets = []
    even = [(1, 2, 4, 7), (0, 1, 2, 4), (3, 1, 2, 7), (5, 1, 4, 7), (6, 2, 4, 7)]
    odd = [(0, 3, 5, 6), (1, 0, 3, 5), (2, 0, 3, 6), (4, 0, 5, 6), (7, 3, 5, 6)]
    paths = [(0, 1, 3, 7), (0, 1, 5, 7), (0, 2, 3, 7), (0, 2, 6, 7), (0, 4, 5, 7), (0, 4, 6, 7)]
    for k in range(n):
        for j in range(n):
            for i in range(n):
                v = [((k + (c >> 2 & 1)) * (n + 1) + j + (c >> 1 & 1)) * (n + 1) + i + (c & 1)
                     for c in range(8)]
                split = (even if (i + j + k) % 2 == 0 else odd) if five else paths
                tets.extend([v[a] for a in t] for t in split)
    return points, np.array(tets, dtype=np.int64)


def copies(count):
    """One cube (rt_analytic(1): 5 tets) appended ``count`` times: unconnected copies in the
    same place (each copy has its own points)."""
    pts, tets = points_and_tets(meray.data.rt_analytic(1))
    return tet_grid(np.vstack([pts] * count),
                    np.vstack([tets + c * len(pts) for c in range(count)]))


def random_mesh(rng, kind):
    """A seeded stress mesh of the fuzzer's families (TestRobustness.cxx, Fuzz)."""
    n = 3
    if kind == "grid5":
        return tet_grid(*lattice(n, True))
    if kind == "grid6":
        return tet_grid(*lattice(n, False))
    if kind == "jittered":
        pts, tets = lattice(n, True)
        inner = np.all((pts > 0) & (pts < n), axis=1)
        pts[inner] += rng.uniform(-0.25, 0.25, size=(int(inner.sum()), 3))
        return tet_grid(pts, tets)
    if kind == "misoriented":
        pts, tets = lattice(n, bool(rng.integers(2)))
        flip = rng.integers(2, size=len(tets)).astype(bool)
        tets[flip, 1], tets[flip, 2] = tets[flip, 2].copy(), tets[flip, 1].copy()
        return tet_grid(pts, tets)
    if kind == "squashed":
        # A zero-thickness layer inside (between z planes 1 and 2 moved together), and a
        # needle column 1e-8 wide between x planes 0 and 1 (MakeSquashedGrid).
        pts, tets = lattice(n, True)
        z, x = pts[:, 2].copy(), pts[:, 0].copy()
        pts[:, 2] = np.where(z >= 2, z - 1.0, z)
        pts[:, 0] = np.where(x >= 1, x - 1.0 + 1e-8, x)
        return tet_grid(pts, tets)
    if kind == "two-parts":
        # Cut at x = 1: the cells right of it use their own copies of the points on the plane.
        pts, tets = lattice(n, False)
        right = np.all(pts[tets][:, :, 0] >= 1.0, axis=1)
        on_cut = np.nonzero(pts[:, 0] == 1.0)[0]
        copy = {int(p): len(pts) + k for k, p in enumerate(on_cut)}
        pts = np.vstack([pts, pts[on_cut]])
        for c in np.nonzero(right)[0]:
            tets[c] = [copy.get(int(v), int(v)) for v in tets[c]]
        return tet_grid(pts, tets)
    if kind == "tetgen-holes":
        return meray.data.tetgen_holes(5e-5, cache_dir=tempfile.mkdtemp(prefix="meray-oracle-"))
    if kind == "voxels":
        return meray.data.rt_analytic(3, tetrahedra=False)
    if kind == "mixed-cells":
        # Hexahedra with curved faces, pyramids, wedges and tetrahedra (the oracle splits the
        # boundary quads as meray does).
        return meray.data.mixed_box(3)
    raise ValueError(kind)


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def random_camera(rng, grid, view):
    """A random rotation of the view direction; parallel or perspective from outside, fitted,
    or a perspective eye inside the mesh's bounds (off every grid plane); or "axis": parallel
    along a random data axis, an exact camera (centre on the half-integers, parallel scale 4)
    that puts the rays of RayOffset 0 at 64^2 on the vertex lattice of the grids here
    (TestRobustness's axis views)."""
    bounds = grid.GetBounds()
    centre = np.array([0.5 * (bounds[2 * a] + bounds[2 * a + 1]) for a in range(3)])
    cam = vtkCamera()
    if view == "axis":
        axis = int(rng.integers(3))
        sign = 1.0 if rng.integers(2) else -1.0
        eye = np.array(centre)
        eye[axis] += sign * 8.0
        up = np.zeros(3)
        up[(axis + 1) % 3] = 1.0
        return look(eye, centre, up, True, 4.0)
    r = random_rotation(rng)
    if view == "inside":
        eye = centre + rng.uniform(-0.3, 0.3, size=3) + np.array([0.037, 0.021, 0.013])
        cam.SetViewAngle(70.0)
        cam.SetPosition(*eye)
        cam.SetFocalPoint(*(eye + r[:, 2]))
        cam.SetViewUp(*r[:, 1])
        cam.OrthogonalizeViewUp()
        return cam
    cam.SetParallelProjection(view == "parallel")
    cam.SetFocalPoint(*centre)
    cam.SetPosition(*(centre + 10.0 * oracle_scenes.diagonal(bounds) * r[:, 2]))
    cam.SetViewUp(*r[:, 1])
    cam.OrthogonalizeViewUp()
    cam.SetViewAngle(30.0)
    ren = vtkRenderer()  # only for ResetCamera's framing, never rendered
    ren.SetActiveCamera(cam)
    ren.ResetCamera(bounds)
    return cam


# ---------------------------------------------------------------------------------------------
# Cameras of the literal cases
# ---------------------------------------------------------------------------------------------

RT2 = []


def rt2():
    if not RT2:
        RT2.append(meray.data.rt_analytic(2))
    return RT2[0]


# The centroid of a boundary triangle of the face z = +1 of rt_analytic(2) (the triangle
# (-1, -1), (0, -1), (0, 0) of the 5-tet split): "zoomed into a face".
FACE_CENTROID = (-1.0 / 3.0, -2.0 / 3.0, 1.0)


def zoom_camera(parallel, zoom):
    cam = meray.fit_camera(rt2().GetBounds(), parallel=parallel)
    x, y, _ = FACE_CENTROID
    p, f = cam.GetPosition(), cam.GetFocalPoint()
    cam.SetFocalPoint(x, y, f[2])
    cam.SetPosition(x, y, p[2])
    cam.Zoom(zoom)
    return cam


# Points of the boundary face z = -1 of rt_analytic(2): inside a triangle, a vertex, the
# middle of an edge of the cube grid.
FACE_POINTS = {"face": (0.3, 0.2), "vertex": (0.0, 0.0), "edge": (0.5, 0.0)}


def eye_camera(where, distance, view_angle=30.0):
    """Perspective eye `distance` in front of the face z = -1 (outside), looking at it."""
    x, y = FACE_POINTS[where]
    cam = vtkCamera()
    cam.SetViewAngle(view_angle)
    cam.SetPosition(x, y, -1.0 - distance)
    cam.SetFocalPoint(x, y, 0.0)
    cam.SetViewUp(0.0, 1.0, 0.0)
    return cam


def look(eye, focal, up, parallel=False, scale=1.0, view_angle=30.0):
    cam = vtkCamera()
    cam.SetParallelProjection(parallel)
    cam.SetParallelScale(scale)
    cam.SetViewAngle(view_angle)
    cam.SetPosition(*eye)
    cam.SetFocalPoint(*focal)
    cam.SetViewUp(*up)
    return cam


# name -> (mesh factory, camera factory, width, height, RayOffset)
SCENES = {}
for _z in (1.0, 5e8, 7e8, 1e10, 1e12):
    SCENES[f"parallel-zoom-{_z:g}"] = (rt2, lambda z=_z: zoom_camera(True, z), 16, 16, 0.5)
for _z in (1.0, 1e9, 1e12):
    SCENES[f"perspective-zoom-{_z:g}"] = (rt2, lambda z=_z: zoom_camera(False, z), 16, 16, 0.5)
for _d in (1e-3, 1e-6, 1e-7, 1e-9, 1e-12):
    # 1e-7 at 128^2: the faces' pixel boxes leave the int range at 128^2, not yet at 64^2
    # (test02 holds the 1024^2).
    _s = 128 if _d == 1e-7 else 64
    for _w in FACE_POINTS:
        SCENES[f"eye-{_d:g}-before-{_w}"] = (rt2, lambda w=_w, d=_d: eye_camera(w, d), _s, _s,
                                             0.5)
SCENES.update({
    # Eyes inside: in a cell (off every grid and split plane), and 1e-9 behind the face z = -1.
    "eye-inside-cell": (rt2, lambda: look((0.31, 0.17, -0.63), (1.0, 1.0, 1.0), (0, 1, 0),
                                          view_angle=60.0), 64, 64, 0.5),
    "eye-inside-1e-9-behind-face": (rt2, lambda: look((0.3, 0.2, -1.0 + 1e-9), (0.3, 0.2, 0.0),
                                                      (0, 1, 0)), 64, 64, 0.5),
    # Eyes inside, 1e-12 off the interior vertex (0, 0, 0) and off the interior edge x = 0.5,
    # y = z = 0 (between the cells around it), looking obliquely.
    "eye-inside-1e-12-off-vertex": (rt2, lambda: look((1e-12, 2e-12, 3e-12), (1.0, 0.7, 0.4),
                                                      (0, 1, 0), view_angle=60.0), 64, 64, 0.5),
    "eye-inside-1e-12-off-edge": (rt2, lambda: look((0.5, 1e-12, -2e-12), (-0.3, 1.0, 0.6),
                                                    (0, 1, 0), view_angle=60.0), 64, 64, 0.5),
    # Rays exactly within boundary face planes. Along z, rays at pixel corners on the vertex
    # lattice (exact camera, parallel scale a power of two): in the faces x = +-1, y = +-1,
    # along edges and interior faces.
    "along-faces-axis": (rt2, lambda: look((0, 0, 8), (0, 0, 0), (0, 1, 0), True, 2.0), 64, 64,
                         0.0),
    # Along x: ray row 32 (from the bottom) lies exactly in the face z = -1 (view y = z + 1),
    # columns 16 and 48 in the faces y = +-1; the mesh fills rows 32-63.
    "along-face-parallel-x": (rt2, lambda: look((-8, 0, -1), (0, 0, -1), (0, 0, 1), True, 2.0),
                              64, 64, 0.0),
    # Perspective, eye in the plane of the face y = 1: the middle row of rays lies in it.
    "along-face-perspective": (rt2, lambda: look((0, 1, -5), (0, 1, 0), (0, 1, 0)), 64, 64, 0.0),
})
for _n in (8, 9, 20):
    for _p in ("parallel", "perspective"):
        SCENES[f"copies-{_n}-{_p}"] = (
            lambda n=_n: copies(n),
            lambda p=_p, n=_n: meray.fit_camera((0, 1, 0, 1, 0, 1), azimuth=30, elevation=20,
                                                parallel=p == "parallel"), 32, 32, 0.5)

RANDOM_KINDS = ["grid5", "grid6", "jittered", "misoriented", "squashed", "two-parts",
                "tetgen-holes", "voxels", "mixed-cells"]
RANDOM_VIEWS = ["parallel", "perspective", "inside", "axis"]
RANDOM_SEED = 2026
# Two rounds: every mesh family with two of the four kinds of view (9 and 4 are coprime).
RANDOM_SCENES = 2 * len(RANDOM_KINDS)


def _random_scene(index):
    rng = np.random.default_rng(RANDOM_SEED + index)
    kind = RANDOM_KINDS[index % len(RANDOM_KINDS)]
    view = RANDOM_VIEWS[index % len(RANDOM_VIEWS)]
    grid = random_mesh(rng, kind)
    return grid, random_camera(rng, grid, view), f"{kind}-{view}"


for _i in range(RANDOM_SCENES):
    # Axis views: 64^2 rays at pixel corners 1/8 apart, on the lattice's vertices and edges.
    _axis = RANDOM_VIEWS[_i % len(RANDOM_VIEWS)] == "axis"
    SCENES[f"random-{_i}"] = (lambda i=_i: _random_scene(i), None, 64 if _axis else 48,
                              64 if _axis else 48, 0.0 if _axis else 0.5)


def homogeneous_property(grid, sigma):
    lo, hi = grid.GetScalarRange()
    if not hi > lo:
        hi = lo + 1.0
    white = (1.0, 1.0, 1.0)
    return meray.transfer_property([(lo, white), (hi, white)], [(lo, sigma), (hi, sigma)], 1.0)


# Every walk is judged: the vectorised ones, eight lanes (AVX-512) and four (AVX2), where the
# CPU has them and the mesh is all tetrahedra (elsewhere they run a narrower walk or the scalar
# one), and the scalar one.
WALKS = ["avx512", "avx2", "scalar"]


def make_mapper(grid, mode, offset, walk="avx512"):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    set_walk(m, walk)
    getattr(m, f"SetModeTo{mode}")()
    m.SetRayOffset(offset)
    m.SetMaximumOpacity(1.0)  # no early termination: the path length is the whole chord
    m.SetIntegratorToLinear()  # exact for a constant attenuation (the default table is not)
    return m


_SCENE_CACHE = {}


def scene(name):
    """(grid, camera, width, height, offset, sigma, exact lengths, unbalanced, what), cached."""
    if name in _SCENE_CACHE:
        return _SCENE_CACHE[name]
    mesh, cam, w, h, offset = SCENES[name]
    what = name
    if cam is None:
        grid, camera, what = mesh()
    else:
        grid, camera = mesh(), cam()
    with tempfile.TemporaryDirectory(prefix="meray-oracle-") as work:
        exact, unbalanced = oracle_scenes.exact_lengths(grid, camera, w, h, offset, work)
    # Optical depth at most 1 (alpha <= 0.63): colour stays a sensitive function of L.
    sigma = 1.0 / max(oracle_scenes.diagonal(grid.GetBounds()), float(np.nanmax(exact[..., 2])))
    _SCENE_CACHE[name] = (grid, camera, w, h, offset, sigma, exact, unbalanced, what)
    return _SCENE_CACHE[name]
