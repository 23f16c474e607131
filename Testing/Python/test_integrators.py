"""vtkMERayVolumeMapper's integrators on real meshes, against its Reference integrator:
settings and PrintSelf, image errors with stated tolerances, Homogeneous exact for cell scalars,
the pre-integration table's bytes and its image error as the table grows.

Images come from meray.render_array (float32 premultiplied RGBA): float32 rounding alone is up
to ~6e-8 per channel, so "exact" integrators are checked at 1e-6.
"""

import numpy as np
import pytest

import meray
from meray.options import INTEGRATORS

SIZE = 96
EXACT = 1e-6  # Linear/Homogeneous-on-cell-scalars vs Reference: float32 output + ~1e-7 integral


def mapper_for(grid, integrator, table=None, cell_array=None):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetNumberOfThreads(2)
    m.SetMaximumOpacity(1.0)  # no early termination: the Reference is then the exact integral
    m.SetIntegrator(INTEGRATORS[integrator])
    if table:
        m.SetPreIntegrationTableSize(table)
    if cell_array:
        m.SetScalarModeToUseCellFieldData()
        m.SelectScalarArray(cell_array)
    return m


def render(m, prop, cam):
    return meray.render_array(m, meray.make_volume(m, prop), cam, SIZE, SIZE)


def scene(tools, grid, array=None, fraction=0.1):
    values = grid.GetCellData().GetArray(array) if array else grid.GetPointData().GetScalars()
    prop = tools.make_property(values.GetRange(), 1.0, fraction * tools.diagonal(grid.GetBounds()))
    cam = tools.camera(grid.GetBounds(), 30.0, 20.0, parallel=False)
    return prop, cam


def test01_settings_and_print_self():
    m = meray.vtkMERayVolumeMapper()
    # The default: the fastest integrator within 1/255 of the Reference on every benchmark scene.
    assert m.GetIntegrator() == m.PREINTEGRATED_INTEGRATOR
    assert m.GetIntegratorAsString() == "PreIntegrated"
    expected = {"Linear": m.LINEAR_INTEGRATOR, "Thesis": m.THESIS_INTEGRATOR,
                "PreIntegrated": m.PREINTEGRATED_INTEGRATOR,
                "Homogeneous": m.HOMOGENEOUS_INTEGRATOR, "Reference": m.REFERENCE_INTEGRATOR}
    for name, value in expected.items():
        getattr(m, f"SetIntegratorTo{name}")()
        assert m.GetIntegrator() == value and m.GetIntegratorAsString() == name
    m.SetIntegrator(99)
    assert m.GetIntegrator() == m.REFERENCE_INTEGRATOR  # clamped
    assert m.GetPreIntegrationTableSize() == 128
    m.SetPreIntegrationTableSize(1)
    assert m.GetPreIntegrationTableSize() == 2
    m.SetPreIntegrationTableSize(100000)
    assert m.GetPreIntegrationTableSize() == 8192
    text = str(m)
    for line in ("Integrator: Reference", "PreIntegrationTableSize: 8192", "PreIntegrationTableBytes: 0"):
        assert line in text
    # PrintSelf prints every setting of the mapper (each Set/Get pair of its header).
    for line in ("Mode: EME", "CellInterpolation: Faces", "CellInterpolationTolerance: 0.001",
                 "CellMaximumSubdivisions: 3", "MaximumOpacity: 0.99", "SkipEmptyCells: On",
                 "PackNeighbors: On", "NumberOfThreads: 0", "ImageSampleDistance: 1",
                 "AutoAdjustSampleDistances: Off", "MinimumImageSampleDistance: 1",
                 "MaximumImageSampleDistance: 10", "IntermixIntersectingGeometry: On",
                 "RayOffset: 0.5"):
        assert line + "\n" in text


def test02_point_scalars_against_reference(rt20, tools, figures):
    prop, cam = scene(tools, rt20)
    reference = render(mapper_for(rt20, "reference"), prop, cam)
    assert reference[..., 3].max() > 0.3  # a real, partly opaque picture
    errors = {}
    for name, integrator, table in (("Linear", "linear", None),
                                    ("PreIntegrated 128", "preint", 128),
                                    ("Homogeneous", "homogeneous", None),
                                    ("Thesis", "thesis", None)):
        image = render(mapper_for(rt20, integrator, table), prop, cam)
        errors[name] = float(np.abs(image - reference).max())
    figures("integrators vs Reference, rt20 96^2 (max abs error)",
            ", ".join(f"{k} {v:.2e}" for k, v in errors.items()))
    assert errors["Linear"] <= EXACT
    # Bound: per piece |c1 - c0| x the 128^2 table's F error (7.5e-5, TestIntegrator), and most
    # pieces are optically thin, where it is far smaller.
    assert errors["PreIntegrated 128"] <= 1e-4
    # Homogeneous and Thesis are approximations for point scalars: their errors are recorded
    # (orders checked on single segments in TestIntegrator), and must at least be non-zero.
    assert errors["Homogeneous"] > EXACT and errors["Thesis"] > EXACT


def test03_homogeneous_exact_for_cell_scalars(limb, tools):
    prop, cam = scene(tools, limb, "chem_0")
    reference = render(mapper_for(limb, "reference", cell_array="chem_0"), prop, cam)
    assert (reference[..., 3] > 0).sum() > 0.05 * SIZE * SIZE
    for integrator in ("homogeneous", "linear"):
        image = render(mapper_for(limb, integrator, cell_array="chem_0"), prop, cam)
        assert float(np.abs(image - reference).max()) <= EXACT


def test04_preintegration_table_bytes(rt20, tools):
    prop, cam = scene(tools, rt20)
    m = mapper_for(rt20, "preint", table=64)
    render(m, prop, cam)
    assert m.GetPreIntegrationTableBytes() == 8 * 64 * 64
    total = (m.GetNeighborBytes() + m.GetViewPointBytes() + m.GetFaceCacheBytes()
             + m.GetEntryListBytes() + m.GetCopiedArrayBytes() + m.GetPreIntegrationTableBytes())
    assert m.GetAuxiliaryBytes() == total
    m.SetIntegratorToLinear()
    render(m, prop, cam)
    assert m.GetPreIntegrationTableBytes() == 0  # released with another integrator


def test05_preintegration_error_falls_with_table_size(rt20, tools, figures):
    """Image error against the Reference for tables of 8^2, 16^2, 32^2: second order in 1/N,
    so each doubling divides it by ~4; asserted > 2.5 per doubling."""
    prop, cam = scene(tools, rt20, fraction=0.02)  # optically thicker pieces: larger F errors
    reference = render(mapper_for(rt20, "reference"), prop, cam)
    errors = []
    for size in (8, 16, 32):
        image = render(mapper_for(rt20, "preint", table=size), prop, cam)
        errors.append(float(np.abs(image - reference).max()))
    figures("PreIntegrated image error for tables 8^2, 16^2, 32^2",
            ", ".join(f"{e:.2e}" for e in errors))
    for coarse, fine in zip(errors, errors[1:]):
        assert coarse / fine > 2.5


def test06_one_spelling_per_layer():
    """meray.options.INTEGRATOR_TABLE is the one map between the command line's names, the
    mapper's constants and the name C++, VTK and ParaView share: the mapper's string and
    setters and the plugin's list (Plugin/MERay/MERay.xml) must say what it says."""
    import os
    import xml.etree.ElementTree as ET

    from meray.options import INTEGRATOR_TABLE

    m = meray.vtkMERayVolumeMapper()
    for cli, constant, name in INTEGRATOR_TABLE:
        m.SetIntegrator(constant)
        assert m.GetIntegratorAsString() == name, (cli, m.GetIntegratorAsString(), name)
        m.SetIntegrator(-1 if constant else 1)
        getattr(m, f"SetIntegratorTo{name}")()
        assert m.GetIntegrator() == constant, (name, m.GetIntegrator(), constant)
    xml = os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, "Plugin", "MERay",
                       "MERay.xml")
    prop = ET.parse(xml).getroot().find(".//IntVectorProperty[@name='MERayIntegrator']")
    gui = {e.get("text"): int(e.get("value")) for e in prop.iter("Entry")}
    assert gui == {name: constant for _, constant, name in INTEGRATOR_TABLE}, gui
