#!/usr/bin/python3
"""Writes Data/mixed_cells.vtu: meray.data.mixed_box(3, 0.3, 5), a conforming mesh of
hexahedra (curved faces), pyramids, wedges and tetrahedra over [0, 5] x [0, 3] x [0, 3].

    PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 Data/make_mixed_cells.py
"""
import os

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

import meray.data

grid = meray.data.mixed_box(3, 0.3, 5)
writer = vtkXMLUnstructuredGridWriter()
writer.SetFileName(os.path.join(os.path.dirname(os.path.abspath(__file__)), "mixed_cells.vtu"))
writer.SetInputData(grid)
writer.SetDataModeToBinary()
writer.Write()
print(f"wrote {writer.GetFileName()}: {grid.GetNumberOfPoints()} points, "
      f"{grid.GetNumberOfCells()} cells")
