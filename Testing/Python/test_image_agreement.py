"""Image agreement of vtkMERayVolumeMapper with VTK's vtkUnstructuredGridVolumeRayCastMapper.

Both mappers render the same scene (same grid, property, camera, 256 x 256 image) in the same
kind of off-screen render window, grabbed with vtkWindowToImageFilter. VTK's image goes through
vtkRayCastImageDisplayHelper's half-pixel resampling (test_window_display) and ours does not, so
VTK's window is compared with our float image put through VTK's modelled display
(``display_resample``: truncated to bytes as VTK's mapper does, resampled, rounded to bytes as
the framebuffer does). The scene is set up so that the two should agree up to 8-bit rounding:

* VTK's mapper uses vtkUnstructuredGridLinearRayIntegrator, set explicitly (its default for
  point data is pre-integration), with AutoAdjustSampleDistances off and ImageSampleDistance 1.
* Two-point opacity ramps whose nodes sit exactly at the ends of the scalar range: VTK's
  linear integrator collects only the first opacity node, so any other node would be ignored
  by VTK (and not by us).
* Opacity low enough that no ray reaches alpha 0.99, VTK's hard-coded early termination; our
  mapper runs with SetMaximumOpacity(1.0).
* Our mapper with SetRayOffset(0.0): VTK's rays pass through pixel corners.
* Oblique views (azimuth and elevation), parallel and perspective.

VTK's Bunyk ray caster loses its way along mesh faces and edges (docs/robustness.md, "Results in
short"); such pixels are excluded from the RMSE and counted (see ``vtk_failures``).
"""

import time

import numpy as np
import pytest

import meray
from vtkmodules.vtkRenderingVolume import (
    vtkUnstructuredGridLinearRayIntegrator,
    vtkUnstructuredGridVolumeRayCastMapper,
)

SIZE = 256

# Literal scenes. Opacity ramp 0 -> 1 over the scalar range, divided by the unit distance.
SCENES = {
    # 215,040 tets, point scalars Density; unit distance ~ 1/10 of the bounds' diagonal.
    "combustion": dict(fixture="combustion", unit_distance=2.0, zoom=1.2,
                       views={"parallel": (35.0, 25.0), "perspective": (-40.0, 20.0)}),
    # 40,000 tets of vtkRTAnalyticSource (20^3 cells), point scalars RTData.
    "rt20": dict(fixture="rt20", unit_distance=10.0, zoom=1.2,
                 views={"parallel": (35.0, 25.0), "perspective": (-40.0, 20.0)}),
}
CASES = [(s, p) for s in SCENES for p in ("parallel", "perspective")]
CASE_IDS = [f"{s}-{p}" for s, p in CASES]

# A pixel is a VTK ray failure when some channel differs from ours by more than this (bytes).
FAILURE_THRESHOLD = 8.0 / 255.0
# Sub-pixel shift used to show that our value at a failure pixel is not a degenerate-ray artefact.
SHIFT = 1e-3


def max_filter3(a):
    """3 x 3 maximum filter (edge pixels use their existing neighbours)."""
    p = np.pad(a, 1, mode="edge")
    h, w = a.shape
    return np.max([p[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)], axis=0)


@pytest.fixture(scope="module")
def rendered(request, tools):
    """Renders (lazily, once per module) VTK's and our images of a (scene, projection) case."""
    cache = {}

    def get(scene_name, projection):
        key = (scene_name, projection)
        if key in cache:
            return cache[key]
        scene = SCENES[scene_name]
        grid = request.getfixturevalue(scene["fixture"])
        prop = tools.make_property(grid.GetScalarRange(), 1.0, scene["unit_distance"])
        az, el = scene["views"][projection]
        cam = tools.camera(grid.GetBounds(), az, el, projection == "parallel", zoom=scene["zoom"])

        vtk_mapper = vtkUnstructuredGridVolumeRayCastMapper()
        vtk_mapper.SetInputData(grid)
        vtk_mapper.SetRayIntegrator(vtkUnstructuredGridLinearRayIntegrator())
        vtk_mapper.AutoAdjustSampleDistancesOff()
        vtk_mapper.SetImageSampleDistance(1.0)
        t0 = time.perf_counter()
        vtk_image, vtk_win = tools.render_in_window(vtk_mapper, prop, cam, SIZE)
        vtk_seconds = time.perf_counter() - t0
        vtk_win.close()

        ours = meray.vtkMERayVolumeMapper()
        ours.SetInputData(grid)
        ours.SetRayOffset(0.0)
        ours.SetMaximumOpacity(1.0)
        t0 = time.perf_counter()
        our_image, our_win = tools.render_in_window(ours, prop, cam, SIZE)
        our_seconds = time.perf_counter() - t0
        our_win.close()
        window_lost = ours.GetLastLostRayCount()

        volume = meray.make_volume(ours, prop)
        our_float = meray.render_array(ours, volume, cam, SIZE, SIZE)
        float_lost = ours.GetLastLostRayCount()
        ours.SetRayOffset(SHIFT)
        our_shifted = meray.render_array(ours, volume, cam, SIZE, SIZE)
        shifted_lost = ours.GetLastLostRayCount()
        vtk_display = tools.display_resample(our_float, truncate=True)
        vtk_display = np.floor(vtk_display * 255.0 + 0.5) / 255.0
        cache[key] = dict(vtk=vtk_image, ours=our_image, float=our_float, shifted=our_shifted,
                          vtk_display=vtk_display,
                          lost=(window_lost, float_lost, shifted_lost),
                          seconds=(vtk_seconds, our_seconds))
        return cache[key]

    return get


def vtk_failures(vtk, ours):
    """Pixels where VTK's ray went wrong: some RGBA channel differs by more than 8/255.

    Legitimate differences are far smaller: both images are truncated to bytes and go through
    the same display filter (ours modelled, the GPU's weights quantised); VTK works in float32 and
    un-projects with a slightly different pixel mapping (a few tenths of a byte). Failures of
    Bunyk's traversal are much larger and come in two kinds, both along lines of pixels whose
    rays graze mesh faces or edges: VTK darker (it dropped cells: a lost ray) or VTK brighter
    (it walked cells twice or out of order after losing its way near a face). The display
    filter spreads each failed ray into its neighbouring window pixels.
    Returns (mask of failures, mask of VTK-darker failures)."""
    d = ours - vtk
    fail = np.abs(d).max(axis=-1) > FAILURE_THRESHOLD
    darker = fail & (np.maximum(d[..., 3], d[..., :3].mean(axis=-1)) > 0)
    return fail, darker


@pytest.mark.parametrize("scene_name,projection", CASES, ids=CASE_IDS)
def test01_agreement_with_vtk_ray_cast_mapper(rendered, tools, figures, scene_name, projection):
    r = rendered(scene_name, projection)
    # Ours as VTK's display helper would show it, to compare like with like.
    vtk, ours, ours_float, shifted = r["vtk"], r["vtk_display"], r["float"], r["shifted"]
    assert r["lost"] == (0, 0, 0), f"our mapper lost rays (window, window-less, shifted): {r['lost']}"
    # No ray reaches VTK's termination at 0.99: our (unterminated) opacity stays well below it.
    assert ours_float[..., 3].max() < 0.95, (
        f"max alpha {ours_float[..., 3].max():.4f} must stay < 0.95 so VTK's early ray "
        "termination at 0.99 never fires")

    cov = tools.covered(vtk, ours)
    fail, darker = vtk_failures(vtk, ours)
    fail &= cov
    darker &= cov
    brighter = fail & ~darker
    good = cov & ~fail
    n_cov, n_fail = int(cov.sum()), int(fail.sum())
    err_all = tools.rmse(ours, vtk, cov) * 255
    err = tools.rmse(ours, vtk, good) * 255
    per_channel = [tools.rmse(ours[..., c], vtk[..., c], good) * 255 for c in range(4)]
    bias = float((ours - vtk)[good].mean() * 255)
    max_err = float(np.abs(ours - vtk)[good].max() * 255)
    # Our value at each failure pixel must be robust: shifting every ray by 1e-3 pixel barely
    # changes it (a degenerate-ray artefact of ours would jump), so the discrepancy is VTK's.
    stability = max_filter3(np.abs(ours_float - shifted).max(axis=-1))
    worst_stability = float(stability[fail].max() * 255) if n_fail else 0.0
    within_one = float(np.mean(np.abs(ours - vtk)[good].max(axis=-1) <= 1.5 / 255))
    figures(f"A vtk agreement {scene_name} {projection}",
            f"covered {n_cov}, VTK failures {n_fail} (VTK darker/lost {int(darker.sum())}, "
            f"VTK brighter {int(brighter.sum())}), RMSE {err:.3f}/255 over the other covered "
            f"pixels (RGBA {', '.join(f'{e:.3f}' for e in per_channel)}; "
            f"{err_all:.3f}/255 over all covered), max {max_err:.0f}/255, mean ours-VTK "
            f"{bias:+.3f}/255, {100 * within_one:.2f} % within 1/255, max alpha "
            f"{ours_float[..., 3].max():.3f}, our shift change at failures {worst_stability:.3f}/255, "
            f"VTK {r['seconds'][0]:.2f} s, ours {r['seconds'][1]:.2f} s (window)")

    assert n_cov > 15000, f"covered pixels {n_cov} > 15000 (scene framing)"
    assert n_fail <= 0.005 * n_cov, (
        f"VTK-failure pixels {n_fail} must be <= 0.5 % of {n_cov} covered pixels "
        "(measured <= 0.2 %); more means a real disagreement")
    assert worst_stability <= 1.0, (
        f"at VTK-failure pixels our image changes by {worst_stability:.3f}/255 under a 1e-3 "
        "pixel ray shift; tolerance 1/255 (else the discrepancy could be ours)")
    assert err <= 1.0, (
        f"RMSE ours vs VTK over covered non-failure pixels {err:.3f}/255; tolerance 1/255 "
        "(both truncated to bytes: measured 0.33-0.36/255)")
    assert all(e <= 1.0 for e in per_channel), (
        f"per-channel RMSE {per_channel} /255; tolerance 1/255 each")
    assert within_one >= 0.995, (
        f"{100 * within_one:.2f} % of covered non-failure pixels agree within 1/255 in every "
        "channel; tolerance >= 99.5 % (measured >= 99.94 %)")


@pytest.mark.parametrize("scene_name,projection", CASES, ids=CASE_IDS)
def test02_window_less_matches_window(rendered, tools, figures, scene_name, projection):
    """RenderToImage (meray.render_array) and Render() in a window cast the same rays, and the
    window shows them: the float image rounded to bytes (``window_bytes``), at most 0.5/255 off
    at every pixel: the display helper's own half-pixel resampling is bypassed
    (test_window_display; this test allowed a raw RMSE of 3/255 for it before)."""
    r = rendered(scene_name, projection)
    ours, ours_float = r["ours"], r["float"]
    model_max = float(np.abs(ours - tools.window_bytes(ours_float)).max() * 255)
    raw_rmse = tools.rmse(ours, ours_float) * 255
    raw_max = float(np.abs(ours - ours_float).max() * 255)
    figures(f"A window vs window-less {scene_name} {projection}",
            f"max {model_max:.3f}/255 against the float image in bytes; raw RMSE "
            f"{raw_rmse:.3f}/255, raw max {raw_max:.3f}/255")
    # Values within float32 rounding of a half byte may round either way (the mapper rounds
    # value * 255 + 0.5 in float32): hence max |window - float| rather than byte equality.
    assert raw_max <= 0.5 + 1e-3, (
        f"window vs window-less max {raw_max:.4f}/255; tolerance 0.5/255 (rounding)")


@pytest.mark.parametrize("scene_name,projection", CASES, ids=CASE_IDS)
def test03_image_stable_under_subpixel_ray_shift(rendered, figures, scene_name, projection):
    """No degenerate rays: moving every ray by 1e-3 pixel changes the image only by the image
    gradient times 1e-3 pixel (gradients are below one full intensity per pixel): at most
    2/255 anywhere."""
    r = rendered(scene_name, projection)
    change = float(np.abs(r["float"] - r["shifted"]).max() * 255)
    figures(f"A shift stability {scene_name} {projection}", f"max change {change:.4f}/255")
    assert change <= 2.0, f"max change under a 1e-3 pixel ray shift {change:.4f}/255; tolerance 2/255"
