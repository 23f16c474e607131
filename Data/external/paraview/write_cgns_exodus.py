# How tjunction.cgns and tjunction.e were written (ParaView 5.11; gzipped afterwards):
#   bin/meray pvbatch Data/external/paraview/write_cgns_exodus.py
# from the repository's root.
from paraview.simple import *

r = OpenFOAMReader(FileName="Data/external/openfoam-tjunction/system/controlDict")
r.MeshRegions = ["internalMesh"]
r.CellArrays = ["p", "U"]
merged = MergeBlocks(Input=r)
for name in ("tjunction.cgns", "tjunction.e"):
    SaveData("Data/external/paraview/" + name, proxy=merged)
