"""One record of the last frame: meray.frame_statistics(mapper) holds every per-frame getter's
value under one name, so the CLI, the benchmarks and the scripts read one table.

Each test renders a scene and compares the record with the mapper's own getters, value for
value (tolerance 0: both read the same C++ fields).
"""

import pytest

from conftest import camera

# Every public getter of the last frame or of the bytes held, and where the record keeps it.
# A getter missing here fails test01: a new one must get its record name.
GETTERS = {
    "GetLastRayCount": "rays",
    "GetLastEntryCount": "entries",
    "GetLastStepCount": "steps",
    "GetLastLostRayCount": "lost_rays",
    "GetLastMissingRayCount": "missing_rays",
    "GetLastDeclinedRecordBytes": "declined_record_bytes",
    "GetLastPredicateCount": "predicates",
    "GetLastExactPredicateCount": "exact_predicates",
    "GetLastCellPieceCount": "cell_pieces",
    "GetLastInverseMapFailureCount": "inverse_map_failures",
    "GetLastWalkPath": "walk",
    "GetLastScalarWalkReason": "scalar_walk_reason",
    "GetLastVectorStepCount": "vector_steps",
    "GetLastVectorExactStepCount": "vector_exact_steps",
    "GetLastVectorLaneCount": "vector_lanes",
    "GetLastFrameRebuiltTopology": "rebuilt_topology",
    "GetCellsReordered": "cells_reordered",
    "GetCellSpread": "cell_spread",
    "GetLastFrameTransformedPoints": "transformed_points",
    "GetLastFrameRebuiltTransferFunction": "rebuilt_transfer_function",
    "GetLastFrameRebuiltVisibleCells": "rebuilt_visible_cells",
    "GetLastVisibleCellCount": "visible_cells",
    "GetLastPreprocessSeconds": "seconds.preprocess",
    "GetLastSetupSeconds": "seconds.setup",
    "GetLastRaySeconds": "seconds.rays",
    "GetLastRenderSeconds": "seconds.total",
    "GetLastCellConversionSeconds": "seconds.cells",
    "GetLastTopologySeconds": "seconds.topology",
    "GetLastArraySeconds": "seconds.arrays",
    "GetLastViewSeconds": "seconds.view",
    "GetLastVisibilitySeconds": "seconds.visibility",
    "GetLastFrontFaceSeconds": "seconds.front_faces",
    "GetLastMissingRaySeconds": "seconds.missing_rays",
    "GetNeighborBytes": "bytes.neighbors",
    "GetViewPointBytes": "bytes.view_points",
    "GetFaceCacheBytes": "bytes.face_cache",
    "GetEntryListBytes": "bytes.entry_lists",
    "GetCopiedArrayBytes": "bytes.copied_arrays",
    "GetPreIntegrationTableBytes": "bytes.preintegration_table",
    "GetVisibilityBytes": "bytes.visibility",
    "GetAuxiliaryBytes": "bytes.auxiliary",
    "GetPeakTopologyBytes": "bytes.peak_topology",
    "GetImageBytes": "bytes.image",
    "GetCachedFaceCount": "cached_faces",
}
HAND_BACKS = ("left_cells", "lost", "opaque", "budget", "entry_ahead", "depth_limit")
INTEGRATIONS = ("lanes", "zero_length", "new_piece", "thick", "other_integrator")
# Not statistics of a frame: the error text, the window's sample distance, the record itself.
NOT_IN_RECORD = {"GetLastErrorMessage", "GetLastImageSampleDistance", "GetLastStatisticKind",
                 "GetLastStatisticName", "GetLastStatisticText", "GetLastStatisticValue",
                 "GetLastVectorHandBackCount", "GetLastVectorIntegrationCount"}

# Core counters that have no getter of their own: the record is where they are read.
NO_GETTER = {"reentries", "overlaps", "front_faces", "symbolic_ties", "refined_values",
             "updated_face_cache", "eye_cell", "vector_iterations", "vector_refined_values"}


def lookup(record, name):
    group, _, member = name.rpartition(".")
    return (record[group] if group else record)[member]


def render(grid, mode, parallel, skip, azimuth=30.0, integrator=None):
    import meray

    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    mapper.SetMode(mode)
    mapper.SetSkipEmptyCells(skip)
    mapper.CountMissingRaysOn()
    if integrator is not None:
        mapper.SetIntegrator(integrator)
    scalars = grid.GetPointData().GetScalars() or grid.GetCellData().GetScalars()
    lo, hi = scalars.GetRange()
    # The lower third transparent: empty-space skipping has cells to skip.
    prop = meray.transfer_property([(lo, (0.1, 0.2, 0.9)), (hi, (0.9, 0.4, 0.1))],
                                   [(lo, 0.0), (lo + (hi - lo) / 3, 0.0), (hi, 1.0)], 0.5)
    volume = meray.make_volume(mapper, prop)
    meray.render_array(mapper, volume, camera(grid.GetBounds(), azimuth, 20.0, parallel), 48, 40)
    return mapper


def check(mapper):
    import meray

    record = meray.frame_statistics(mapper)
    for getter, name in GETTERS.items():
        got, want = lookup(record, name), getattr(mapper, getter)()
        assert got == want and type(got) is type(want), (
            f"{name} = {got!r} ({type(got).__name__}), {getter}() = {want!r} "
            f"({type(want).__name__}) (tolerance 0)")
    for k, name in enumerate(HAND_BACKS):
        assert record["vector_hand_backs"][name] == mapper.GetLastVectorHandBackCount(k + 1), name
    for k, name in enumerate(INTEGRATIONS):
        assert record["vector_integrations"][name] == mapper.GetLastVectorIntegrationCount(k), name
    return record


def test01_every_getter_has_its_record_name():
    import meray

    mapper = meray.vtkMERayVolumeMapper()
    getters = {n for n in dir(mapper) if n.startswith("GetLast")
               or (n.startswith("Get") and n.endswith("Bytes")) or n == "GetCachedFaceCount"}
    missing = sorted(getters - set(GETTERS) - NOT_IN_RECORD)
    assert not missing, f"getters the record does not name: {missing}"
    names = [mapper.GetLastStatisticName(i) for i in range(mapper.GetNumberOfLastStatistics())]
    assert len(names) == len(set(names)), f"names listed twice: {names}"
    want = (set(GETTERS.values()) | {f"vector_hand_backs.{n}" for n in HAND_BACKS}
            | {f"vector_integrations.{n}" for n in INTEGRATIONS} | NO_GETTER)
    assert set(names) == want, (f"record only: {sorted(set(names) - want)}, "
                                f"missing: {sorted(want - set(names))}")


@pytest.mark.parametrize("mode", ["EME", "ME"])
@pytest.mark.parametrize("parallel", [True, False])
def test02_tetrahedra_record_equals_getters(rt20, mode, parallel):
    import meray

    mapper = render(rt20, getattr(meray.vtkMERayVolumeMapper, mode), parallel, True)
    record = check(mapper)
    assert record["rays"] > 0 and record["lost_rays"] == 0 and record["missing_rays"] == 0
    assert 0 < record["visible_cells"] < rt20.GetNumberOfCells(), record["visible_cells"]
    assert record["rebuilt_topology"] is True and record["seconds"]["total"] > 0.0


def test03_hexahedra_me_face_records_in_record(hexahedra):
    import meray

    mapper = render(hexahedra, meray.vtkMERayVolumeMapper.ME, True, False)
    record = check(mapper)
    assert record["walk"] == "scalar" and record["scalar_walk_reason"] == "mesh not all tetrahedra"
    assert record["cached_faces"] > 0 and record["bytes"]["face_cache"] > 0, record
    assert record["visible_cells"] == -1, "skipping off: every cell walked"


def test04_integrator_table_bytes(rt20):
    import meray

    M = meray.vtkMERayVolumeMapper
    tables = {}
    for integrator in (M.LINEAR_INTEGRATOR, M.PREINTEGRATED_INTEGRATOR):
        record = check(render(rt20, M.EME, False, False, integrator=integrator))
        tables[integrator] = record["bytes"]["preintegration_table"]
    assert tables[M.LINEAR_INTEGRATOR] == 0 and tables[M.PREINTEGRATED_INTEGRATOR] > 0, tables


def test05_index_out_of_range_is_an_error():
    import meray
    from vtkmodules.vtkCommonCore import vtkCommand

    mapper = meray.vtkMERayVolumeMapper()
    errors = []
    mapper.AddObserver(vtkCommand.ErrorEvent, lambda o, e: errors.append(e))
    n = mapper.GetNumberOfLastStatistics()
    assert mapper.GetLastStatisticName(n) == "" and mapper.GetLastStatisticKind(-1) == -1
    assert len(errors) == 2, f"{len(errors)} errors for two bad indices"
