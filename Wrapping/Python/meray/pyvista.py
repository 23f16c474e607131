"""meray's mapper in a pyvista Plotter.

``pyvista.Plotter.add_volume(grid, mapper=...)`` replaces any mapper by VTK's own ray caster
for unstructured grids, so meray's volume is added as an actor instead, with pyvista's colour
maps and opacity presets turned into its transfer function, and pyvista's scalar bar:

    import pyvista as pv
    import meray.pyvista

    plotter = pv.Plotter()
    actor, mapper = meray.pyvista.add_volume(plotter, grid, scalars="pressure", cmap="viridis",
                                             opacity="sigmoid")
    plotter.show()

Needs pyvista (with pip's vtk, which meray's wheel is built for).
"""


def add_volume(plotter, grid, scalars=None, clim=None, cmap="viridis", opacity="linear",
               n_colors=256, opacity_unit_distance=None, preference="point",
               show_scalar_bar=True, scalar_bar_args=None, **mapper_settings):
    """Adds ``grid`` (any pyvista or VTK data set: cast to an unstructured grid) to ``plotter``
    as a meray volume; returns (vtkVolume, vtkMERayVolumeMapper).

    ``scalars``: the array's name (default the active scalars), on the points or the cells
    (``preference`` where both have it). ``clim``: the scalar range (default the array's).
    ``cmap``, ``opacity``, ``n_colors``: as in ``Plotter.add_volume`` (a colour map name or
    pyvista LookupTable; an opacity preset such as "linear", "sigmoid", "geom", or a sequence).
    ``opacity_unit_distance``: ScalarOpacityUnitDistance (default 1/100 of the bounding-box
    diagonal). Other keywords set the mapper (``Mode="EME"`` -> ``SetMode``, ...).
    """
    import pyvista as pv
    from vtkmodules.vtkRenderingCore import vtkVolume, vtkVolumeProperty

    from . import merayFilters
    from .options import MODES

    mesh = pv.wrap(grid)
    if not isinstance(mesh, pv.UnstructuredGrid):
        mesh = mesh.cast_to_unstructured_grid()
    name = scalars if scalars is not None else mesh.active_scalars_name
    if name is None:
        raise ValueError("add_volume: the grid has no active scalars; name an array (scalars=)")
    on_points = name in mesh.point_data and (preference == "point" or name not in mesh.cell_data)
    if not on_points and name not in mesh.cell_data:
        raise ValueError(f"add_volume: no point or cell array '{name}'")
    values = (mesh.point_data if on_points else mesh.cell_data)[name]
    lo, hi = (float(values.min()), float(values.max())) if clim is None else map(float, clim)
    lut = cmap if isinstance(cmap, pv.LookupTable) else pv.LookupTable(cmap, n_values=n_colors)
    lut.scalar_range = (lo, hi)
    lut.apply_opacity(opacity)
    prop = vtkVolumeProperty()
    prop.SetColor(lut.to_color_tf())
    prop.SetScalarOpacity(lut.to_opacity_tf())
    prop.SetScalarOpacityUnitDistance(opacity_unit_distance or mesh.length / 100.0 or 1.0)
    prop.SetInterpolationTypeToLinear()

    mapper = merayFilters.vtkMERayVolumeMapper()
    mapper.SetInputData(mesh)
    if on_points:
        mapper.SetScalarModeToUsePointFieldData()
    else:
        mapper.SetScalarModeToUseCellFieldData()
    mapper.SelectScalarArray(name)
    for key, value in mapper_settings.items():
        if key == "Mode" and isinstance(value, str):
            value = MODES[value]
        getattr(mapper, f"Set{key}")(value)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    plotter.add_actor(volume, reset_camera=False)
    if show_scalar_bar:
        bar_mapper = pv.DataSetMapper()
        bar_mapper.lookup_table = lut
        bar_mapper.scalar_range = (lo, hi)
        plotter.add_scalar_bar(**{"title": name, **(scalar_bar_args or {})}, mapper=bar_mapper)
    return volume, mapper
