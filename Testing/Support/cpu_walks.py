"""Which walk a render asking for a --walk choice runs on this CPU, from /proc/cpuinfo's flags
(independent of meray's own check): the tests compare it with GetLastWalkPath()."""

import platform


def cpu_flags():
    if platform.machine() not in ("x86_64", "AMD64"):
        return set()
    try:
        with open("/proc/cpuinfo") as f:
            return set(f.read().split())
    except OSError:
        return set()


FLAGS = cpu_flags()
AVX2 = {"avx2", "fma"} <= FLAGS
AVX512 = AVX2 and {"avx512f", "avx512dq"} <= FLAGS
VECTOR_WALKS = ("avx512", "avx2")


def expected_walk(walk, tetrahedral=True):
    """The walk a render asking for `walk` runs here: the widest the CPU has, at most the one
    asked for; scalar where the mesh is not all tetrahedra."""
    if walk == "scalar" or not AVX2 or not tetrahedral:
        return "scalar"
    return "avx512" if walk in ("auto", "avx512") and AVX512 else "avx2"
