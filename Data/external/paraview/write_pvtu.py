# How tjunction.pvtu was written (ParaView 5.11, two ranks):
#   bin/meray pvbatch --np 2 Data/external/paraview/write_pvtu.py
# from the repository's root.
from paraview.simple import *

r = OpenFOAMReader(FileName="Data/external/openfoam-tjunction/system/controlDict")
r.MeshRegions = ["internalMesh"]
r.CellArrays = ["p", "U"]
pieces = RedistributeDataSet(Input=MergeBlocks(Input=r))
SaveData("Data/external/paraview/tjunction.pvtu", proxy=pieces, CompressorType="ZLib")
