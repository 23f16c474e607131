"""The few VTK calls whose name or place changed between the VTK versions meray runs on
(Debian's 9.1, ParaView's 9.2, pip's 9.5 to 9.7), answered the same way on each, so that no
deprecation warning reaches a command's stderr."""

from vtkmodules.vtkCommonCore import vtkVersion

VERSION = (vtkVersion.GetVTKMajorVersion(), vtkVersion.GetVTKMinorVersion())


def cell_types_array(grid):
    """The grid's array of cell types (VTK 9.6 made it any vtkDataArray: GetCellTypes()), or
    None."""
    if VERSION >= (9, 6):
        return grid.GetCellTypes()
    return grid.GetCellTypesArray()


def cell_types(grid):
    """The grid's cell types as a NumPy array of VTK type ids (empty when it has none)."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    types = cell_types_array(grid)
    if types is None:
        return np.zeros(0, dtype=np.uint8)
    if types.HasStandardMemoryLayout():
        return vtk_to_numpy(types)
    return np.array([types.GetComponent(i, 0) for i in range(types.GetNumberOfTuples())],
                    dtype=np.uint8)


def cell_class_name(cell_type):
    """VTK's class name of a cell type id ("vtkTetra"), or None."""
    try:
        from vtkmodules.vtkCommonDataModel import vtkCellTypeUtilities

        return vtkCellTypeUtilities.GetClassNameFromTypeId(int(cell_type))
    except ImportError:
        from vtkmodules.vtkCommonDataModel import vtkCellTypes

        return vtkCellTypes.GetClassNameFromTypeId(int(cell_type))


def extract_cells():
    """A new vtkExtractCells (in vtkFiltersCore from VTK 9.3, vtkFiltersExtraction before)."""
    try:
        from vtkmodules.vtkFiltersCore import vtkExtractCells
    except ImportError:
        from vtkmodules.vtkFiltersExtraction import vtkExtractCells
    return vtkExtractCells()
