"""Bundled datasets and their topology: the combustion chamber reproduces the thesis' Table 3
row exactly, the limb mesh loads with its cell scalars."""

import os
import sys

build = os.environ.get("MERAY_BUILD")
if build:
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))

import meray  # noqa: E402
import pytest  # noqa: E402


def test01_combustion_chamber_table3():
    grid = meray.data.combustion_chamber()
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    counts = [0] * 5
    assert mapper.ComputeMeshStatistics(counts) == 1
    # Pina 2005, Table 3: vertices / boundary vertices / faces / boundary faces / cells.
    assert counts == [47025, 7810, 437888, 15616, 215040], counts
    # Use-sets are released after the neighbours are built: the peak is transient.
    assert mapper.GetNeighborBytes() >= 2 * 4 * 215040
    assert mapper.GetPeakTopologyBytes() > mapper.GetNeighborBytes()


def test02_limb_cell_scalars():
    grid = meray.data.limb()
    assert grid.GetNumberOfPoints() == 10926
    assert grid.GetNumberOfCells() == 58977
    scalars = grid.GetCellData().GetArray("chem_0")
    assert scalars is not None and scalars.GetNumberOfTuples() == 58977
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    counts = [0] * 5
    assert mapper.ComputeMeshStatistics(counts) == 1
    points, boundary_points, faces, boundary_faces, cells = counts
    assert cells == 58977 and points == 10926
    # Each interior face is shared by two cells: 4 cells = 2 faces - boundary faces.
    assert 4 * cells == 2 * faces - boundary_faces
    assert 0 < boundary_points < points


def test03_rt_analytic_sizes():
    grid = meray.data.rt_analytic(8)
    assert grid.GetNumberOfCells() == 5 * 8**3
    assert grid.GetNumberOfPoints() == 9**3


def test04_data_found_without_meray_data(tmp_path):
    """Without MERAY_DATA the package finds Data/ where the build recorded it (in any working
    directory)."""
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "MERAY_DATA"}
    found = subprocess.run([sys.executable, "-c", "import meray; print(meray.data.data_dir())"],
                           env=env, cwd=tmp_path, capture_output=True, text=True, check=True)
    assert os.path.samefile(found.stdout.strip(), meray.data.data_dir())
    assert os.path.isfile(os.path.join(found.stdout.strip(), "combxyz.bin"))


def test05_tetgen_holes_with_a_decimal_max_volume(tmp_path):
    # max_volume=2e-3 once named the files holes_0.002.*, and TetGen wrote holes_0.3.* instead.
    grid = meray.data.tetgen_holes(2e-3, cache_dir=str(tmp_path))
    assert 500 <= grid.GetNumberOfCells() <= 20000, grid.GetNumberOfCells()
    assert grid.GetPointData().GetScalars() is not None


def test_read_grid_rejects_declared_sizes_beyond_the_file(tmp_path):
    """meray.data.read_grid: a .vtu that declares more points or cells than its size can hold
    (even compressed) is a ValueError before VTK's reader tries to allocate them (it aborted the
    process); the bundled .vtu still reads."""
    from cli_runs import HUGE_PIECE_VTU

    path = tmp_path / "huge.vtu"
    path.write_text(HUGE_PIECE_VTU)
    with pytest.raises(ValueError, match="declares 999,999,999,999 points"):
        meray.data.read_grid(str(path))
    cells_only = tmp_path / "cells.vtu"
    cells_only.write_text(HUGE_PIECE_VTU.replace('NumberOfPoints="999999999999"',
                                                 'NumberOfPoints="1"'))
    with pytest.raises(ValueError, match="declares 999,999,999,999 cells"):
        meray.data.read_grid(str(cells_only))
    grid = meray.data.read_grid(os.path.join(meray.data.data_dir(), "mixed_cells.vtu"))
    assert grid.GetNumberOfCells() == 189
