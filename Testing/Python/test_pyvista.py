"""meray's volume in a pyvista Plotter (issue 26 item 3): meray.pyvista.add_volume, with
pyvista's colour maps, opacity presets and scalar bar. Registered only where pyvista imports
(pip's vtk: scripts/test_pip_vtk.sh installs it); Debian's VTK 9.1 has no pyvista."""

import numpy as np
import pytest

import meray
import meray.pyvista
import pyvista as pv

SIZE = (200, 160)


def screenshot_and_reference(grid, **kwargs):
    """The plotter's window (bytes, as read back from it) and RenderToImage of the same
    volume and camera composited over the same black background (bytes)."""
    plotter = pv.Plotter(off_screen=True, window_size=list(SIZE))
    plotter.set_background("black")
    plotter.disable_anti_aliasing()
    volume, mapper = meray.pyvista.add_volume(plotter, grid, show_scalar_bar=False, **kwargs)
    camera = meray.fit_camera(grid.GetBounds(), 30.0, 20.0)
    plotter.renderer.SetActiveCamera(camera)
    shot = plotter.screenshot(return_img=True).astype(float)
    plotter.close()
    rgba = meray.render_array(mapper, volume, camera, *SIZE)
    reference = np.floor(np.clip(meray.composite_over(rgba), 0.0, 1.0) * 255.0 + 0.5)
    return shot[..., :3], reference


@pytest.mark.parametrize("cmap, opacity", [("viridis", "linear"), ("coolwarm", "sigmoid"),
                                           ("inferno", [0.0, 0.2, 0.9])])
def test01_screenshot_equals_render_to_image(cmap, opacity):
    """pyvista's screenshot of meray's volume equals RenderToImage composited over the same
    background, within a byte (the window rounds the float image once)."""
    grid = pv.wrap(meray.data.rt_analytic(12))
    shot, reference = screenshot_and_reference(grid, cmap=cmap, opacity=opacity)
    assert (reference.max(axis=-1) > 10).sum() > 3000, "the view must show the volume"
    assert np.abs(shot - reference).max() <= 1.0, float(np.abs(shot - reference).max())


def test02_cell_scalars_and_the_scalar_bar():
    """A cell array, and the scalar bar pyvista draws from the same lookup table."""
    grid = pv.wrap(meray.data.mixed_box(3, warp=0.0))
    shot, reference = screenshot_and_reference(grid, scalars="region", cmap="viridis")
    assert np.abs(shot - reference).max() <= 1.0
    plotter = pv.Plotter(off_screen=True, window_size=list(SIZE))
    meray.pyvista.add_volume(plotter, grid, scalars="region")
    assert "region" in plotter.scalar_bars, list(plotter.scalar_bars)
    plotter.close()
    with pytest.raises(ValueError, match="no point or cell array 'nothing'"):
        meray.pyvista.add_volume(pv.Plotter(off_screen=True), grid, scalars="nothing")
