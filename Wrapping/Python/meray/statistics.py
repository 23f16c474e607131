"""The mapper's record of its last frame as a dict.

vtkMERayVolumeMapper lists the record (GetNumberOfLastStatistics and the per-entry getters);
the names come from the C++ table (meray::ListFrameStatistics and the mapper's own entries),
so that the CLI, ``meray bench`` and the scripts read one record and a new counter reaches
them all without a line here.
"""

# vtkMERayVolumeMapper::GetLastStatisticKind: count, seconds, flag, (3: text), bytes, ratio.
_CONVERT = {0: int, 1: float, 2: bool, 4: int, 5: float}
TEXT = 3


def frame_statistics(mapper):
    """The last frame's statistics: {"rays": ..., "seconds": {"rays": ...}, ...}.

    A dotted C++ name ("seconds.rays") is a member of a group (a nested dict).
    """
    out = {}
    for i in range(mapper.GetNumberOfLastStatistics()):
        name = mapper.GetLastStatisticName(i)
        kind = mapper.GetLastStatisticKind(i)
        if kind == TEXT:
            value = mapper.GetLastStatisticText(i)
        else:
            value = _CONVERT[kind](mapper.GetLastStatisticValue(i))
        group, _, member = name.rpartition(".")
        (out.setdefault(group, {}) if group else out)[member] = value
    return out
