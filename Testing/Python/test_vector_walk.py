"""The vectorised walk (four rays per AVX2 lane block) against the scalar walk: the same image
bit for bit, RGBA and path lengths, over tetrahedral and mixed scenes, parallel and
perspective, ME and EME, several integrators, 1 and 2 threads, the eye inside the mesh,
overlapping unconnected parts, early ray termination and empty-space skipping; and the
statistics say which walk ran and why the lanes handed rays back.

Where the CPU lacks AVX2 or FMA both renders run the scalar walk: the images still agree and
the statistics must say so.
"""

import platform

import numpy as np
import pytest

import meray
from vtkmodules.vtkFiltersCore import vtkAppendFilter
from vtkmodules.vtkFiltersGeneral import vtkTransformFilter
from vtkmodules.vtkCommonTransforms import vtkTransform


def cpu_has_avx2():
    if platform.machine() not in ("x86_64", "AMD64"):
        return False
    try:
        with open("/proc/cpuinfo") as f:
            flags = f.read().split()
    except OSError:
        return False
    return "avx2" in flags and "fma" in flags


AVX2 = cpu_has_avx2()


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


def render(grid, walk, mode, integrator, threads, parallel, eye_inside=False, opacity=1.0,
           path_length=True, size=48):
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    getattr(mapper, f"SetModeTo{mode}")()
    getattr(mapper, f"SetIntegratorTo{integrator}")()
    mapper.SetNumberOfThreads(threads)
    mapper.SetMaximumOpacity(opacity)
    mapper.SetVectorized(walk == "avx2")
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    b = grid.GetBounds()
    diagonal = float(np.linalg.norm([b[1] - b[0], b[3] - b[2], b[5] - b[4]]))
    prop = meray.default_property((lo, hi), opacity=1.0, unit_distance=0.3 * diagonal)
    volume = meray.make_volume(mapper, prop)
    camera = meray.fit_camera(volume.GetBounds(), azimuth=30, elevation=20, parallel=parallel)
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
    rgba_v, len_v, mv = render(grid, "avx2", **kwargs)
    rgba_s, len_s, ms = render(grid, "scalar", **kwargs)
    assert ms.GetLastWalkPath() == "scalar"
    assert ms.GetLastScalarWalkReason() == "vectorised walk off"
    expected = "avx2" if AVX2 and all_tetrahedra(grid) else "scalar"
    assert mv.GetLastWalkPath() == expected, mv.GetLastScalarWalkReason()
    if expected == "avx2":
        assert mv.GetLastVectorStepCount() > 0
        assert mv.GetLastVectorLaneCount() > 0
    else:
        assert mv.GetLastVectorStepCount() == 0
    # Bit for bit: the float32 images compared as bytes.
    assert rgba_v.tobytes() == rgba_s.tobytes(), (
        f"RGBA differs in {int((rgba_v != rgba_s).any(axis=-1).sum())} pixels, max "
        f"{float(np.abs(rgba_v - rgba_s).max()):.3g}")
    if len_v is not None:
        assert len_v.tobytes() == len_s.tobytes()
    assert mv.GetLastStepCount() == ms.GetLastStepCount()
    assert mv.GetLastRayCount() == ms.GetLastRayCount()
    assert mv.GetLastPredicateCount() == ms.GetLastPredicateCount()
    assert mv.GetLastExactPredicateCount() == ms.GetLastExactPredicateCount()
    return mv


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
    mv = check_same(grid, mode=mode, integrator="Linear", threads=2, parallel=False,
                    eye_inside=True)
    if AVX2:
        assert mv.GetLastVectorHandBackCount(1) > 0  # rays leaving the mesh


@pytest.mark.parametrize("mode", ["EME", "ME"])
def test03_hand_backs_by_reason(mode):
    """Each reason a lane hands its ray back is exercised: rays leaving the mesh (1), reaching
    the maximum opacity (3), meeting another part's entry ahead (5); no ray is lost (2)."""
    mv = check_same(grid_of("overlap"), mode=mode, integrator="Linear", threads=1,
                    parallel=True, opacity=0.6, path_length=False)
    if not AVX2:
        pytest.skip("no AVX2/FMA: the scalar walk ran (checked above)")
    assert mv.GetLastVectorHandBackCount(1) > 0
    assert mv.GetLastVectorHandBackCount(2) == 0
    assert mv.GetLastVectorHandBackCount(3) > 0
    assert mv.GetLastVectorHandBackCount(5) > 0
    assert mv.GetLastVectorStepCount() + mv.GetLastVectorExactStepCount() <= mv.GetLastStepCount()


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
    for walk in ("avx2", "scalar"):
        for integrator in ("PreIntegrated", "Linear"):
            mapper = meray.vtkMERayVolumeMapper()
            mapper.SetInputData(grid)
            getattr(mapper, f"SetIntegratorTo{integrator}")()
            mapper.SetMaximumOpacity(1.0)
            mapper.SetVectorized(walk == "avx2")
            volume = meray.make_volume(mapper, striped_property(lo, hi, diagonal, 15))
            camera = meray.fit_camera(volume.GetBounds(), azimuth=30, elevation=20,
                                      parallel=parallel)
            rgba, length = meray.render_array(mapper, volume, camera, 64, 64, path_length=True)
            assert mapper.GetLastLostRayCount() == 0
            assert mapper.GetLastMissingRayCount() == 0
            images[walk, integrator] = (rgba.tobytes(), length.tobytes(),
                                        integration_counts(mapper), mapper.GetLastStepCount())
    for integrator in ("PreIntegrated", "Linear"):
        assert images["avx2", integrator][:2] == images["scalar", integrator][:2]
        assert images["scalar", integrator][2] == [0, 0, 0, 0, 0]
    if not AVX2:
        pytest.skip("no AVX2/FMA: the scalar walk ran (checked above)")
    counts, steps = images["avx2", "PreIntegrated"][2:]
    total = sum(counts)
    # Every lane step is integrated once, by the lanes or by the scalar code; the rays start
    # and end in the scalar walk, so the lanes' steps are most but not all of the frame's.
    assert 0.9 * steps < total <= steps
    # Crossings stay in the lanes: the scalar code integrates the thick steps (3 % here) and
    # those crossing several breakpoints at once or leaving the outer pieces (1 %); a scalar
    # crossing would cost two (the crossing, the piece opened after it).
    assert counts[0] > 0.95 * total, counts
    assert counts[2] < 0.015 * total, counts
    assert counts[4] == 0
    linear, steps = images["avx2", "Linear"][2:]
    assert linear[4] == sum(linear) > 0.9 * steps and linear[0] == 0


@pytest.mark.parametrize("walk", ["avx2", "scalar"])
@pytest.mark.parametrize("parallel", [True, False], ids=["parallel", "perspective"])
@pytest.mark.parametrize("scene", ["rt8", "chamber-tets", "overlap"])
def test07_me_reads_its_records_to_the_same_image(scene, parallel, walk):
    """ME's walks read a point's view point and scalar from its point records (4 doubles a
    point) and a cell's points from its cell records, in the lanes and in every scalar step;
    EME reads the plain arrays. The same numbers: the same image, path lengths and predicate
    counts, byte for byte. The exact steps the lanes hand to the scalar code (rays near
    vertices and edges) are among them."""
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
    if walk == "avx2" and AVX2:
        assert mm.GetLastVectorExactStepCount() == me.GetLastVectorExactStepCount()
        if not parallel:  # these parallel views decide every lane step in the filter
            assert mm.GetLastVectorExactStepCount() > 0
