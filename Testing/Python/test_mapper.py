"""vtkMERayVolumeMapper draws one picture whatever it is asked to draw it with: ME = EME (and
ME's tetrahedral cell records bit for bit), 1 thread = 2 threads, real meshes without lost
rays, an image sample distance of 2 close to the full image. What it does with input it cannot
draw is test_mapper_input, what it keeps between frames test_mapper_frames, opaque geometry in
the z-buffer test_mapper_zbuffer.

Window-less images come from meray.render_array: (h, w, 4) float32 premultiplied RGBA, rows
top first. Window images are read back with vtkWindowToImageFilter (bytes / 255).
"""

import time

import numpy as np
import pytest

from cpu_walks import expected_walk
from meray.options import set_walk
from mapper_scenes import (
    MESHES,
    PROJECTIONS,
    SIZE,
    VIEWS,
    mapper_for,
    n_covered,
    render,
    scene_property,
)


# ---------------------------------------------------------------------------------------------
# B. ME = EME
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("projection", PROJECTIONS)
@pytest.mark.parametrize("mesh", MESHES)
def test01_me_equals_eme(request, tools, figures, mesh, projection):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid)
    cam = tools.camera(grid.GetBounds(), *VIEWS[projection], projection == "parallel", zoom=1.2)
    images, seconds = {}, {}
    for mode in ("ME", "EME"):
        m = mapper_for(grid, mode)
        t0 = time.perf_counter()
        images[mode] = render(m, prop, cam)
        seconds[mode] = time.perf_counter() - t0
        assert m.GetLastLostRayCount() == 0, f"{mode} lost {m.GetLastLostRayCount()} rays (tolerance 0)"
        assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
    diff = float(np.abs(images["ME"] - images["EME"]).max())
    figures(f"B ME vs EME {mesh} {projection}",
            f"max |ME-EME| {diff:.3g}, covered {n_covered(images['ME'])}, first frame "
            f"ME {seconds['ME']:.2f} s, EME {seconds['EME']:.2f} s at {SIZE}^2")
    assert n_covered(images["ME"]) > 10000, "the view must cover > 10000 pixels"
    assert diff <= 1e-6, f"max |ME - EME| = {diff:.3g}; tolerance 1e-6"


# ---------------------------------------------------------------------------------------------
# C. 1 thread = 2 threads
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["ME", "EME"])
@pytest.mark.parametrize("mesh", MESHES)
def test02_one_thread_equals_two_threads(request, tools, mesh, mode):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid)
    cam = tools.camera(grid.GetBounds(), 35.0, 25.0, False, zoom=1.2)
    one = render(mapper_for(grid, mode, threads=1), prop, cam)
    two = render(mapper_for(grid, mode, threads=2), prop, cam)
    assert n_covered(one) > 10000, "the view must cover > 10000 pixels"
    assert np.array_equal(one, two), (
        f"{mode}: 1 and 2 threads differ (max {np.abs(one - two).max():.3g}); tolerance: bit-identical")


# ---------------------------------------------------------------------------------------------
# D. Real meshes: no lost rays, sensible coverage
# ---------------------------------------------------------------------------------------------

# (mesh, cell array selected by name or None for the default active scalars, projection,
#  lower bound on covered pixels at 256^2 and zoom 1.2: measured minus ~10 %)
REAL_CASES = [
    ("combustion", None, "parallel", 24000),    # measured 27,007
    ("combustion", None, "perspective", 29000),  # measured 32,667
    ("limb", "chem_0", "parallel", 29000),       # measured 32,142
    ("limb", "chem_0", "perspective", 15000),    # measured 16,719
    ("limb", None, "parallel", 29000),
    ("limb", None, "perspective", 15000),
]


@pytest.mark.parametrize("mesh,array,projection,min_covered", REAL_CASES,
                         ids=[f"{c[0]}-{c[1] or 'default'}-{c[2]}" for c in REAL_CASES])
def test03_real_meshes_no_lost_rays(request, tools, figures, mesh, array, projection, min_covered):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid, cell_array=array)
    cam = tools.camera(grid.GetBounds(), *VIEWS[projection], projection == "parallel", zoom=1.2)
    m = mapper_for(grid, "ME", cell_array=array)
    image = render(m, prop, cam)
    cov = n_covered(image)
    figures(f"D {mesh} scalars={array or 'default'} {projection}",
            f"covered {cov}, rays {m.GetLastRayCount()}, entries {m.GetLastEntryCount()}, "
            f"steps {m.GetLastStepCount()}, lost {m.GetLastLostRayCount()}, exact predicates "
            f"{m.GetLastExactPredicateCount()}/{m.GetLastPredicateCount()}, "
            f"{m.GetLastRenderSeconds():.2f} s")
    assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
    assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
    assert cov >= min_covered, f"covered pixels {cov} >= {min_covered} (measured value - 10 %)"
    assert float(image[..., 3].max()) > 0.2, "some pixel must reach alpha > 0.2 (a visible image)"


def test04_limb_cell_array_by_name_equals_default(limb, tools):
    """chem_0 is also the limb's active cell scalars: selecting it by name gives the same image."""
    prop = scene_property(tools, limb, cell_array="chem_0")
    cam = tools.camera(limb.GetBounds(), 35.0, 25.0, True, zoom=1.2)
    by_name = render(mapper_for(limb, cell_array="chem_0"), prop, cam)
    default = render(mapper_for(limb), prop, cam)
    assert np.array_equal(by_name, default), "by-name and default scalars: tolerance bit-identical"


# ---------------------------------------------------------------------------------------------
# H. Image sample distance 2
# ---------------------------------------------------------------------------------------------


# RMSE bound (bytes, over covered pixels) of the ImageSampleDistance 2 image against the full
# one, window-less and in a window. Measured: combustion 1.67 (window 2.04), limb 2.69 (window
# 3.05); bounds = measured window value + ~50 %.
ISD2_RMSE = {"combustion": 3.0, "limb": 4.5}


@pytest.mark.parametrize("mesh", MESHES)
def test13_image_sample_distance_two(request, tools, figures, mesh):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid)
    cam = tools.camera(grid.GetBounds(), 35.0, 25.0, False, zoom=1.2)
    m = mapper_for(grid)
    full = render(m, prop, cam)
    rays_full = m.GetLastRayCount()
    m.SetImageSampleDistance(2.0)
    half = render(m, prop, cam)
    rays_half = m.GetLastRayCount()
    assert half.shape == full.shape, "ImageSampleDistance 2 still returns the requested size"
    err = tools.rmse(half, full, tools.covered(half, full)) * 255
    ratio = rays_half / rays_full
    # Window path too: the mapper scales the coarse image up, as RenderToImage does.
    win_full, w1 = tools.render_in_window(mapper_for(grid), prop, cam, SIZE)
    w1.close()
    coarse = mapper_for(grid)
    coarse.SetImageSampleDistance(2.0)
    win_half, w2 = tools.render_in_window(coarse, prop, cam, SIZE)
    w2.close()
    win_err = tools.rmse(win_half, win_full, tools.covered(win_half, win_full)) * 255
    win_ratio = coarse.GetLastRayCount() / rays_full
    figures(f"H ImageSampleDistance 2 {mesh}",
            f"RMSE vs full resolution {err:.2f}/255 (window {win_err:.2f}/255), rays "
            f"{rays_half}/{rays_full} = {ratio:.3f} (window {win_ratio:.3f})")
    assert 0.2 <= ratio <= 0.3, f"ray ratio {ratio:.3f} must be about 1/4 (tolerance 0.2..0.3)"
    assert 0.2 <= win_ratio <= 0.3, f"window ray ratio {win_ratio:.3f}: tolerance 0.2..0.3"
    assert err <= ISD2_RMSE[mesh], f"RMSE {err:.2f}/255; tolerance {ISD2_RMSE[mesh]}/255"
    assert win_err <= ISD2_RMSE[mesh], f"window RMSE {win_err:.2f}/255; tolerance {ISD2_RMSE[mesh]}/255"


@pytest.mark.parametrize("projection", PROJECTIONS)
@pytest.mark.parametrize("walk", ["scalar", "avx2", "avx512"])
def test17_me_tetrahedra_equal_eme_bit_for_bit(combustion, tools, figures, walk, projection):
    """ME walks a tetrahedral mesh through its cell records with EME's arithmetic: the same
    image bit for bit, on either walk, within 64 auxiliary bytes a tetrahedron."""
    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), *VIEWS[projection], projection == "parallel", zoom=1.2)
    n = combustion.GetNumberOfCells()
    images, per_tet = {}, {}
    for mode in ("EME", "ME"):
        m = mapper_for(combustion, mode)
        set_walk(m, walk)
        images[mode] = render(m, prop, cam, 128)
        assert m.GetLastWalkPath() == expected_walk(walk), (walk, m.GetLastScalarWalkReason())
        assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
        per_tet[mode] = (m.GetAuxiliaryBytes() - m.GetPreIntegrationTableBytes()) / n
    figures(f"B ME cell records {walk} {projection}",
            f"auxiliary B/tet EME {per_tet['EME']:.2f}, ME {per_tet['ME']:.2f} (128^2)")
    assert n_covered(images["ME"]) > 2000, "the view must cover > 2000 pixels"
    assert np.array_equal(images["ME"], images["EME"]), (
        f"max |ME - EME| = {float(np.abs(images['ME'] - images['EME']).max()):.3g}; tolerance 0")
    assert per_tet["ME"] <= 64.0, f"ME auxiliary bytes/tet {per_tet['ME']:.2f}; target <= 64"


def test18_me_records_declined_beyond_the_memory_limit(combustion, tools):
    """Where ME's records would not fit (RecordMemoryLimit, by default three quarters of the
    memory available), ME walks the mesh's own arrays: the records' image bit for bit, one
    warning that says so, and the bytes it declined in the statistics."""
    import meray
    from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand
    from vtkmodules.util.misc import calldata_type

    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), *VIEWS["perspective"], False, zoom=1.2)
    records = 32 * (combustion.GetNumberOfCells() + combustion.GetNumberOfPoints())
    m = mapper_for(combustion, "ME")
    warnings = []

    @calldata_type(VTK_STRING)
    def on_warning(obj, event, text):
        warnings.append(text)

    m.AddObserver(vtkCommand.WarningEvent, on_warning)
    assert m.GetRecordMemoryLimit() == -1
    built = render(m, prop, cam, 128)
    assert m.GetLastDeclinedRecordBytes() == 0, "224,000 records must fit in any machine here"
    assert m.GetFaceCacheBytes() == records
    assert warnings == []

    m.SetRecordMemoryLimit(records - 1)
    declined = render(m, prop, cam, 128)
    assert m.GetLastDeclinedRecordBytes() == records
    assert meray.frame_statistics(m)["declined_record_bytes"] == records
    assert m.GetFaceCacheBytes() == 0
    assert len(warnings) == 1 and "ME mode" in warnings[0] and "RecordMemoryLimit" in warnings[0], warnings
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    assert n_covered(declined) > 2000
    assert np.array_equal(declined, built), (
        f"max |declined - built| = {float(np.abs(declined - built).max()):.3g}; tolerance 0")

    cam.Azimuth(3)
    render(m, prop, cam, 128)
    assert m.GetLastDeclinedRecordBytes() == records and len(warnings) == 1, "warned once"
    m.SetModeToEME()
    render(m, prop, cam, 128)
    assert m.GetLastDeclinedRecordBytes() == 0
    m.SetModeToME()
    render(m, prop, cam, 128)
    assert m.GetLastDeclinedRecordBytes() == records and len(warnings) == 1, "once for the mesh"

    m.SetRecordMemoryLimit(records)
    assert np.array_equal(render(m, prop, cam, 128), render(mapper_for(combustion, "EME"), prop, cam, 128))
    assert m.GetLastDeclinedRecordBytes() == 0 and m.GetFaceCacheBytes() == records
    m.SetRecordMemoryLimit(-5)
    assert m.GetRecordMemoryLimit() == -1, "below -1 clamps to the automatic limit"
