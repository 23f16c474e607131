"""The vectorised walks (four rays per AVX2 lane block, eight per AVX-512 one) against the
scalar walk: the same image bit for bit, RGBA and path lengths, over tetrahedral and mixed
scenes, parallel and perspective, ME and EME, several integrators, 1 and 2 threads, the eye
inside the mesh, overlapping unconnected parts, early ray termination and empty-space skipping;
and the statistics say which walk ran and why the lanes handed rays back.

Where the CPU lacks AVX-512 (F and DQ) the wide walk runs the four lanes, and where it lacks
AVX2 or FMA every render runs the scalar walk: the images still agree and the statistics must
say which ran (the CPU's flags read from /proc/cpuinfo, not from meray).
"""

import numpy as np
import pytest

import meray
from cpu_walks import AVX2, VECTOR_WALKS, expected_walk
from meray.options import set_walk
from vtkmodules.vtkFiltersCore import vtkAppendFilter
from vtkmodules.vtkFiltersGeneral import vtkTransformFilter
from vtkmodules.vtkCommonTransforms import vtkTransform


def overlapping_parts():
    """Two unconnected copies of a small grid, the second shifted by half its size: rays meet
    an entry of one part while walking the other (overlapping walks)."""
    grid = meray.data.rt_analytic(6)
    shift = vtkTransform()
    b = grid.GetBounds()
    shift.Translate(0.5 * (b[1] - b[0]), 0.3 * (b[3] - b[2]), 0.4 * (b[5] - b[4]))
    moved = vtkTransformFilter()
    moved.SetInputData(grid)
    moved.SetTransform(shift)
    moved.Update()
    both = vtkAppendFilter()
    both.AddInputData(grid)
    both.AddInputData(moved.GetOutput())
    both.Update()
    return both.GetOutput()


SCENES = {
    "rt8": lambda: meray.data.rt_analytic(8),
    "chamber-tets": lambda: meray.data.combustion_chamber(tetrahedra=True),
    "overlap": overlapping_parts,
    "mixed-box": lambda: meray.data.mixed_box(3),
}
_GRIDS = {}


def grid_of(name):
    if name not in _GRIDS:
        _GRIDS[name] = SCENES[name]()
    return _GRIDS[name]


def all_tetrahedra(grid):
    return all(grid.GetCellType(k) == 10 for k in range(grid.GetNumberOfCells()))


def refined(mapper, by="refined_values"):
    return meray.frame_statistics(mapper)[by]


def render(grid, walk, mode, integrator, threads, parallel, eye_inside=False, opacity=1.0,
           path_length=True, size=48, azimuth=30, elevation=20):
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    getattr(mapper, f"SetModeTo{mode}")()
    getattr(mapper, f"SetIntegratorTo{integrator}")()
    mapper.SetNumberOfThreads(threads)
    mapper.SetMaximumOpacity(opacity)
    set_walk(mapper, walk)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    b = grid.GetBounds()
    diagonal = float(np.linalg.norm([b[1] - b[0], b[3] - b[2], b[5] - b[4]]))
    prop = meray.default_property((lo, hi), opacity=1.0, unit_distance=0.3 * diagonal)
    volume = meray.make_volume(mapper, prop)
    camera = meray.fit_camera(volume.GetBounds(), azimuth=azimuth, elevation=elevation,
                              parallel=parallel)
    if eye_inside:
        centre = [0.5 * (b[2 * i] + b[2 * i + 1]) for i in range(3)]
        camera.SetPosition(centre[0] + 0.013 * diagonal, centre[1] + 0.007 * diagonal,
                           centre[2] + 0.011 * diagonal)
        camera.SetFocalPoint(centre[0] + diagonal, centre[1] + 0.3 * diagonal, centre[2])
    out = meray.render_array(mapper, volume, camera, size, size, path_length=path_length)
    rgba, length = out if path_length else (out, None)
    assert mapper.GetLastLostRayCount() == 0
    return rgba, length, mapper


def check_same(grid, **kwargs):
    """Both vectorised walks against the scalar one; returns their mappers by walk."""
    rgba_s, len_s, ms = render(grid, "scalar", **kwargs)
    assert ms.GetLastWalkPath() == "scalar"
    assert ms.GetLastScalarWalkReason() == "vectorised walk off"
    mappers = {}
    for walk in VECTOR_WALKS:
        rgba_v, len_v, mv = render(grid, walk, **kwargs)
        expected = expected_walk(walk, all_tetrahedra(grid))
        assert mv.GetLastWalkPath() == expected, (walk, mv.GetLastScalarWalkReason())
        if expected != "scalar":
            assert mv.GetLastVectorStepCount() > 0
            assert mv.GetLastVectorLaneCount() > 0
        else:
            assert mv.GetLastVectorStepCount() == 0
        # Bit for bit: the float32 images compared as bytes.
        assert rgba_v.tobytes() == rgba_s.tobytes(), (
            f"{walk}: RGBA differs in {int((rgba_v != rgba_s).any(axis=-1).sum())} pixels, "
            f"max {float(np.abs(rgba_v - rgba_s).max()):.3g}")
        if len_v is not None:
            assert len_v.tobytes() == len_s.tobytes(), walk
        assert mv.GetLastStepCount() == ms.GetLastStepCount()
        assert mv.GetLastRayCount() == ms.GetLastRayCount()
        assert mv.GetLastPredicateCount() == ms.GetLastPredicateCount()
        assert mv.GetLastExactPredicateCount() == ms.GetLastExactPredicateCount()
        # Sides refined in double-double: the lanes refine those of their steps themselves.
        assert refined(mv) == refined(ms), walk
        mappers[walk] = mv
    return mappers


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("integrator", ["Linear", "PreIntegrated", "Thesis", "Homogeneous"])
@pytest.mark.parametrize("mode", ["EME", "ME"])
@pytest.mark.parametrize("parallel", [True, False], ids=["parallel", "perspective"])
@pytest.mark.parametrize("scene", list(SCENES))
def test01_same_image_on_both_walks(scene, parallel, mode, integrator, threads):
    check_same(grid_of(scene), mode=mode, integrator=integrator, threads=threads,
               parallel=parallel)


@pytest.mark.parametrize("mode", ["EME", "ME"])
def test02_eye_inside(mode):
    grid = grid_of("rt8")
    mappers = check_same(grid, mode=mode, integrator="Linear", threads=2, parallel=False,
                         eye_inside=True)
    if AVX2:
        for mv in mappers.values():
            assert mv.GetLastVectorHandBackCount(1) > 0  # rays leaving the mesh


@pytest.mark.parametrize("mode", ["EME", "ME"])
def test03_hand_backs_by_reason(mode):
    """Each reason a lane hands its ray back is exercised: rays leaving the mesh (1), reaching
    the maximum opacity (3), meeting another part's entry ahead (5); no ray is lost (2)."""
    mappers = check_same(grid_of("overlap"), mode=mode, integrator="Linear", threads=1,
                         parallel=True, opacity=0.6, path_length=False)
    if not AVX2:
        pytest.skip("no AVX2/FMA: the scalar walk ran (checked above)")
    for mv in mappers.values():
        assert mv.GetLastVectorHandBackCount(1) > 0
        assert mv.GetLastVectorHandBackCount(2) == 0
        assert mv.GetLastVectorHandBackCount(3) > 0
        assert mv.GetLastVectorHandBackCount(5) > 0
        assert (mv.GetLastVectorStepCount() + mv.GetLastVectorExactStepCount()
                <= mv.GetLastStepCount())


def test04_empty_space_skipping():
    """Without path lengths the mapper skips empty cells: rays re-enter the visible cells."""
    grid = grid_of("chamber-tets")
    for mode in ("EME", "ME"):
        check_same(grid, mode=mode, integrator="PreIntegrated", threads=2, parallel=False,
                   path_length=False)


def test05_switch():
    mapper = meray.vtkMERayVolumeMapper()
    assert mapper.GetVectorized() == 1
    mapper.VectorizedOff()
    assert mapper.GetVectorized() == 0
    mapper.VectorizedOn()
    assert mapper.GetVectorized() == 1
    assert mapper.GetWideVectors() == 1
    mapper.WideVectorsOff()
    assert mapper.GetWideVectors() == 0


def striped_property(lo, hi, diagonal, nodes):
    """Opacity alternating between 0.2 and 1 over `nodes` nodes: a ray crosses a breakpoint
    every few cells."""
    span = hi - lo
    colors = [(lo, (0.1, 0.2, 0.9)), (lo + 0.5 * span, (0.9, 0.9, 0.9)), (hi, (0.9, 0.4, 0.1))]
    opacity = [(lo + span * k / (nodes - 1), 1.0 if k % 2 else 0.2) for k in range(nodes)]
    return meray.transfer_property(colors, opacity, 0.3 * diagonal)


def integration_counts(mapper):
    return [mapper.GetLastVectorIntegrationCount(k) for k in range(5)]


@pytest.mark.parametrize("parallel", [True, False], ids=["parallel", "perspective"])
def test06_lanes_integrate_and_cross_pieces(parallel):
    """PreIntegrated: the lanes integrate the steps themselves, breakpoint crossings included
    (a function with 15 breakpoints), bit for bit as the scalar walk; Linear: the scalar code
    integrates every lane step. A mesh fine enough for most steps to be optically thin."""
    grid = meray.data.rt_analytic(20)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    b = grid.GetBounds()
    diagonal = float(np.linalg.norm([b[1] - b[0], b[3] - b[2], b[5] - b[4]]))
    images = {}
    for walk in (*VECTOR_WALKS, "scalar"):
        for integrator in ("PreIntegrated", "Linear"):
            mapper = meray.vtkMERayVolumeMapper()
            mapper.SetInputData(grid)
            getattr(mapper, f"SetIntegratorTo{integrator}")()
            mapper.SetMaximumOpacity(1.0)
            set_walk(mapper, walk)
            volume = meray.make_volume(mapper, striped_property(lo, hi, diagonal, 15))
            camera = meray.fit_camera(volume.GetBounds(), azimuth=30, elevation=20,
                                      parallel=parallel)
            rgba, length = meray.render_array(mapper, volume, camera, 64, 64, path_length=True)
            assert mapper.GetLastLostRayCount() == 0
            assert mapper.GetLastMissingRayCount() == 0
            assert mapper.GetLastWalkPath() == expected_walk(walk)
            images[walk, integrator] = (rgba.tobytes(), length.tobytes(),
                                        integration_counts(mapper), mapper.GetLastStepCount())
    for integrator in ("PreIntegrated", "Linear"):
        for walk in VECTOR_WALKS:
            assert images[walk, integrator][:2] == images["scalar", integrator][:2], walk
        assert images["scalar", integrator][2] == [0, 0, 0, 0, 0]
    if not AVX2:
        pytest.skip("no AVX2/FMA: the scalar walk ran (checked above)")
    for walk in VECTOR_WALKS:
        counts, steps = images[walk, "PreIntegrated"][2:]
        total = sum(counts)
        # Every lane step is integrated once, by the lanes or by the scalar code; the rays
        # start and end in the scalar walk, so the lanes' steps are most but not all of the
        # frame's.
        assert 0.9 * steps < total <= steps
        # Crossings stay in the lanes: the scalar code integrates the thick steps (3 % here)
        # and those crossing several breakpoints at once or leaving the outer pieces (1 %); a
        # scalar crossing would cost two (the crossing, the piece opened after it).
        assert counts[0] > 0.95 * total, (walk, counts)
        assert counts[2] < 0.015 * total, (walk, counts)
        assert counts[4] == 0
        linear, steps = images[walk, "Linear"][2:]
        assert linear[4] == sum(linear) > 0.9 * steps and linear[0] == 0


@pytest.mark.parametrize("walk", [*VECTOR_WALKS, "scalar"])
@pytest.mark.parametrize("parallel", [True, False], ids=["parallel", "perspective"])
@pytest.mark.parametrize("scene", ["rt8", "chamber-tets", "overlap"])
def test07_me_reads_its_records_to_the_same_image(scene, parallel, walk):
    """ME's walks read a point's view point and scalar from its point records (4 doubles a
    point) and a cell's points from its cell records, in the lanes and in every scalar step;
    EME reads the plain arrays. The same numbers: the same image, path lengths and predicate
    counts, byte for byte. The side values refined in double-double (rays near vertices and
    edges), which the lanes compute from the points' records too, are among them."""
    grid = grid_of(scene)
    kwargs = dict(integrator="PreIntegrated", threads=2, parallel=parallel, size=64)
    rgba_e, len_e, me = render(grid, walk, "EME", **kwargs)
    rgba_m, len_m, mm = render(grid, walk, "ME", **kwargs)
    assert rgba_m.tobytes() == rgba_e.tobytes(), (
        f"RGBA differs in {int((rgba_m != rgba_e).any(axis=-1).sum())} pixels")
    assert len_m.tobytes() == len_e.tobytes()
    assert mm.GetLastStepCount() == me.GetLastStepCount()
    assert mm.GetLastPredicateCount() == me.GetLastPredicateCount()
    assert mm.GetLastExactPredicateCount() == me.GetLastExactPredicateCount()
    assert mm.GetLastWalkPath() == me.GetLastWalkPath() == expected_walk(walk)
    if walk != "scalar" and AVX2:
        assert mm.GetLastVectorExactStepCount() == me.GetLastVectorExactStepCount()
        assert refined(mm) == refined(me)
        assert refined(mm, "vector_refined_values") == refined(me, "vector_refined_values")
        if not parallel:  # these parallel views refine no side
            # The lanes refine sides themselves, not through exact steps.
            assert refined(mm, "vector_refined_values") > 0
            assert mm.GetLastVectorExactStepCount() < refined(mm, "vector_refined_values")


@pytest.mark.parametrize("size", [1, 3, 5])
@pytest.mark.parametrize("mode", ["EME", "ME"])
def test08_fewer_rays_than_lanes(mode, size):
    """Images of 1, 9 and 25 pixels: a tile with fewer rays than eight (or four) lanes leaves
    lanes idle from the start; the image is still the scalar walk's."""
    check_same(grid_of("rt8"), mode=mode, integrator="PreIntegrated", threads=1, parallel=False,
               size=size)


@pytest.mark.parametrize("parallel", [True, False], ids=["parallel", "perspective"])
def test09_exact_steps_from_the_lanes(parallel):
    """A view along the grid's axes: rays run through its vertices and along its faces, so
    lanes meet sides of uncertain sign and hand those steps to the scalar code, in ME with the
    records' values. Every walk and both modes give the same image, byte for byte."""
    grid = grid_of("rt8")
    kwargs = dict(integrator="PreIntegrated", threads=2, parallel=parallel, size=64, azimuth=0,
                  elevation=0)
    images = {}
    for mode in ("EME", "ME"):
        mappers = check_same(grid, mode=mode, **kwargs)
        rgba, length, _ = render(grid, "scalar", mode, **kwargs)
        images[mode] = rgba.tobytes(), length.tobytes()
        if AVX2:
            # About 2,700 in perspective and 20,000 in parallel here: the path runs often.
            for mv in mappers.values():
                assert mv.GetLastVectorExactStepCount() > 100
    assert images["ME"] == images["EME"]
