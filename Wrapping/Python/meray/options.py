"""The names of vtkMERayVolumeMapper's settings, as ``meray render``, ``meray bench``, the scripts
and the tests spell them, and the command-line parser they share.

Each table maps a name to the mapper's own constant, so a renumbering in C++ cannot leave a
stale copy here.
"""

import argparse

from .merayFilters import vtkMERayVolumeMapper as _Mapper

# The one table of the integrators' spellings: the command-line name (meray render, meray
# bench, the scripts, the tests), the mapper's constant, and the name C++, VTK
# (GetIntegratorAsString, SetIntegratorTo...) and ParaView (MERayIntegrator) share.
INTEGRATOR_TABLE = (
    ("linear", _Mapper.LINEAR_INTEGRATOR, "Linear"),
    ("thesis", _Mapper.THESIS_INTEGRATOR, "Thesis"),
    ("preint", _Mapper.PREINTEGRATED_INTEGRATOR, "PreIntegrated"),
    ("homogeneous", _Mapper.HOMOGENEOUS_INTEGRATOR, "Homogeneous"),
    ("reference", _Mapper.REFERENCE_INTEGRATOR, "Reference"),
)
INTEGRATORS = {cli: constant for cli, constant, _ in INTEGRATOR_TABLE}
INTEGRATOR_NAMES = {cli: name for cli, _, name in INTEGRATOR_TABLE}
MODES = {"ME": _Mapper.ME, "EME": _Mapper.EME}
INTERPOLATIONS = {"faces": _Mapper.FACE_INTERPOLATION, "native": _Mapper.NATIVE_INTERPOLATION}
CELL_ORDERS = {"auto": _Mapper.CELL_ORDER_AUTO, "input": _Mapper.CELL_ORDER_INPUT,
               "space-filling": _Mapper.CELL_ORDER_SPACE_FILLING}
# The walks a frame reports (GetLastWalkPath), the vectorised ones with their rays a lane block.
VECTOR_LANES = {"avx512": 8, "avx2": 4}
WALKS = ("auto", *VECTOR_LANES, "scalar")


def set_walk(mapper, walk):
    """A --walk choice on the mapper: auto and avx512 the widest the CPU runs, avx2 four
    lanes at most, scalar none."""
    mapper.SetVectorized(walk != "scalar")
    mapper.SetWideVectors(walk in ("auto", "avx512"))


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (no usage dump), exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
