"""What vtkMERayVolumeMapper keeps between frames and what that costs: the topology, the
transformed points and the transfer function are rebuilt only when their input changed
(window-less and in a window), and the auxiliary bytes per tetrahedron stay within target.
"""

import time

import pytest

import meray
from mapper_scenes import (
    PROJECTIONS,
    SIZE,
    VIEWS,
    copy_grid,
    mapper_for,
    render,
    scene_property,
)


# ---------------------------------------------------------------------------------------------
# F. State reuse between frames, memory per tetrahedron
# ---------------------------------------------------------------------------------------------


def frame_flags(m):
    return (m.GetLastFrameRebuiltTopology(), m.GetLastFrameTransformedPoints(),
            m.GetLastFrameRebuiltTransferFunction())


def phase_seconds(m):
    """The last frame's timed parts that are 0 when the frame kept what they build."""
    return {"cells": m.GetLastCellConversionSeconds(), "topology": m.GetLastTopologySeconds(),
            "arrays": m.GetLastArraySeconds(), "view": m.GetLastViewSeconds(),
            "visibility": m.GetLastVisibilitySeconds()}


@pytest.mark.parametrize("path", ["window_less", "window"])
@pytest.mark.parametrize("mode", ["ME", "EME"])
def test08_state_reuse_between_frames(combustion, tools, figures, mode, path):
    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), 35.0, 25.0, False)
    m = mapper_for(combustion, mode)
    if path == "window":
        win = tools.Window(SIZE)
        win.add_volume(m, prop)
        win.renderer.SetActiveCamera(cam)

        def frame():
            win.window.Render()
            assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    else:
        vol = meray.make_volume(m, prop)

        def frame():
            meray.render_array(m, vol, cam, SIZE, SIZE)

    frame()
    first = (frame_flags(m), m.GetCachedFaceCount(), m.GetLastRenderSeconds())
    assert first[0] == (True, True, True), (
        f"first frame builds topology, points and tables: (topology, points, TF) = {first[0]}")
    phases = phase_seconds(m)
    assert all(t > 0.0 for t in phases.values()), f"the first frame times each part it builds: {phases}"
    assert phases["cells"] + phases["topology"] + phases["arrays"] <= m.GetLastPreprocessSeconds(), (
        f"cell conversion, topology and arrays are parts of the preprocessing: {phases}, "
        f"preprocess {m.GetLastPreprocessSeconds()}")
    assert phases["visibility"] + m.GetLastFrontFaceSeconds() <= m.GetLastSetupSeconds(), (
        f"visibility and front faces are parts of the setup: {phases}, front faces "
        f"{m.GetLastFrontFaceSeconds()}, setup {m.GetLastSetupSeconds()}")

    cam.Azimuth(10.0)  # camera-only change
    frame()
    moved = (frame_flags(m), m.GetCachedFaceCount(), m.GetLastRenderSeconds())
    assert moved[0] == (False, True, False), (
        f"camera-only change: (topology, points, TF) = {moved[0]}, expected (False, True, False)")

    opacity = prop.GetScalarOpacity()
    opacity.AddPoint(opacity.GetRange()[1], 0.5)  # transfer-function-only change
    frame()
    tf = (frame_flags(m), m.GetCachedFaceCount(), m.GetLastRenderSeconds())
    assert tf[0] == (False, False, True), (
        f"TF-only change: (topology, points, TF) = {tf[0]}, expected (False, False, True)")

    frame()
    assert frame_flags(m) == (False, False, False), f"nothing changed: flags {frame_flags(m)}"
    phases = phase_seconds(m)
    assert all(t == 0.0 for t in phases.values()), f"nothing changed, nothing rebuilt: {phases}"
    if path == "window":
        win.close()

    figures(f"F state reuse {mode} {path}",
            f"cached faces first/after camera move/after TF change {first[1]}/{moved[1]}/{tf[1]}; "
            f"frame seconds {first[2]:.3f}/{moved[2]:.3f}/{tf[2]:.3f}; face cache bytes "
            f"{m.GetFaceCacheBytes()}")
    if mode == "ME":
        # Tetrahedra: ME's cell and point records (32 B a cell, 32 B a point), no face
        # records; those of other cells and their update by a new view: TestCellImages test16.
        n = combustion.GetNumberOfCells() + combustion.GetNumberOfPoints()
        assert first[1] == moved[1] == tf[1] == 0, f"ME keeps no face records for tetrahedra: {first[1]}"
        assert m.GetFaceCacheBytes() == 32 * n, (
            f"ME's records {m.GetFaceCacheBytes()} B; expected 32 a cell and 32 a point")
    else:
        assert m.GetFaceCacheBytes() == 0, f"EME stores no faces: {m.GetFaceCacheBytes()} bytes (tolerance 0)"
        assert m.GetCachedFaceCount() == 0, f"EME caches no faces: {m.GetCachedFaceCount()}"


def test09_state_reuse_after_input_change(small_grid, tools):
    """Moving the points transforms them again without rebuilding the topology or the tables;
    a new grid rebuilds the topology."""
    g = copy_grid(small_grid)
    prop = tools.make_property(g.GetScalarRange(), 1.0, 5.0)
    cam = tools.camera(g.GetBounds(), 35.0, 25.0, False)
    m = mapper_for(g)
    vol = meray.make_volume(m, prop)  # one volume: vtkVolume::SetProperty touches the property
    meray.render_array(m, vol, cam, 64, 64)
    x, y, z = g.GetPoints().GetPoint(0)
    g.GetPoints().SetPoint(0, x + 0.01, y, z)
    g.GetPoints().Modified()
    meray.render_array(m, vol, cam, 64, 64)
    assert frame_flags(m) == (False, True, False), f"moved points: (topology, points, TF) = {frame_flags(m)}"
    m.SetInputData(meray.data.rt_analytic(3))
    meray.render_array(m, vol, cam, 64, 64)
    assert frame_flags(m)[0], f"a new grid rebuilds the topology: flags {frame_flags(m)}"


@pytest.mark.parametrize("projection", PROJECTIONS)
def test10_auxiliary_bytes_per_tet(combustion, tools, figures, projection):
    """Auxiliary memory (everything beyond the input grid) of a 512 x 512 frame of the whole
    combustion chamber (fit_camera framing, oblique view): EME <= 24 B/tet, ME <= 64 B/tet, per
    cell, i.e. without the default integrator's pre-integration table (a fixed 128 KiB)."""
    n = combustion.GetNumberOfCells()
    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), *VIEWS[projection], projection == "parallel")
    per_tet = {}
    for mode in ("EME", "ME"):
        m = mapper_for(combustion, mode)
        t0 = time.perf_counter()
        render(m, prop, cam, 512)
        first = time.perf_counter() - t0
        t0 = time.perf_counter()
        render(m, prop, cam, 512)
        again = time.perf_counter() - t0
        assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
        assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
        table = m.GetPreIntegrationTableBytes()
        assert table == 8 * 128 * 128, f"pre-integration table {table} B; expected 128^2 doubles"
        per_tet[mode] = (m.GetAuxiliaryBytes() - table) / n
        figures(f"F bytes/tet {mode} combustion 512^2 {projection}",
                f"{per_tet[mode]:.2f} B/tet = neighbours {m.GetNeighborBytes() / n:.2f} + view points "
                f"{m.GetViewPointBytes() / n:.2f} + face cache {m.GetFaceCacheBytes() / n:.2f} "
                f"({m.GetCachedFaceCount()} faces) + entry lists {m.GetEntryListBytes() / n:.2f} + "
                f"copies {m.GetCopiedArrayBytes() / n:.2f}; peak topology build "
                f"{m.GetPeakTopologyBytes() / n:.2f} B/tet; rays {m.GetLastRayCount()}; first frame "
                f"{first:.2f} s, second {again:.2f} s (ray casting {m.GetLastRaySeconds():.2f} s)")
    assert per_tet["EME"] <= 24.0, f"EME auxiliary bytes/tet {per_tet['EME']:.2f}; target <= 24"
    assert per_tet["ME"] <= 64.0, f"ME auxiliary bytes/tet {per_tet['ME']:.2f}; target <= 64"
