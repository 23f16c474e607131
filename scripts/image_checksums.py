"""Checksums of meray's images over the benchmark and test scenes, to prove that a change which
should not alter behaviour (a restructuring) leaves every image bit for bit as it was.

Renders each scene in ME and EME mode with every integrator, face and native interpolation,
parallel and perspective projection, 1 and 2 threads, through RenderToImage, and prints one
line per render: the SHA-256 of the premultiplied RGBA floats and of the path-length image,
the ray, step and lost-ray counts. Run it on the code before and after and diff the outputs:

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/image_checksums.py > a.txt

--walk avx2 renders with four lanes at most and --walk scalar with the vectorised walk off: their
outputs must equal the default's (the walk each render took goes to standard error).
"""

import argparse
import hashlib
import math
import sys

import meray
from meray.options import INTEGRATORS as INTEGRATOR_CONSTANTS, WALKS, set_walk

INTEGRATORS = tuple(INTEGRATOR_CONSTANTS)


def scenes(quick):
    data = meray.data
    out = [
        ("rt8", lambda: data.rt_analytic(8)),
        ("limb", data.limb),
        ("chamber-tets", lambda: data.combustion_chamber(tetrahedra=True)),
        ("chamber-hex", lambda: data.combustion_chamber(tetrahedra=False)),
        ("mixed-cells", data.mixed_cells),
        ("mixed-box", lambda: data.mixed_box(4)),
        ("ugrid", lambda: data.read_grid(data.data_dir() + "/ugrid.vtk")),
    ]
    if not quick:
        out.append(("rt30", lambda: data.rt_analytic(30)))
    out.append(("rt60", lambda: data.rt_analytic(60)))  # the benchmark mesh: only with --scenes
    return out


def active_range(grid):
    array = grid.GetPointData().GetScalars() or grid.GetCellData().GetScalars()
    return array.GetRange()


def properties(grid):
    b = grid.GetBounds()
    diag = math.sqrt(sum((b[2 * i + 1] - b[2 * i]) ** 2 for i in range(3)))
    lo, hi = active_range(grid)
    span = hi - lo
    dense = meray.default_property((lo, hi), opacity=1.0, unit_distance=0.25 * diag)
    colors = [(lo, (0.1, 0.2, 0.9)), (lo + 0.5 * span, (0.9, 0.9, 0.9)), (hi, (0.9, 0.4, 0.1))]
    tents = [(lo, 0.0)]
    for centre, half, peak in ((0.3, 0.03, 1.0), (0.55, 0.02, 0.8), (0.8, 0.03, 1.0)):
        tents += [(lo + (centre - half) * span, 0.0), (lo + centre * span, peak),
                  (lo + (centre + half) * span, 0.0)]
    tents.append((hi, 0.0))
    sparse = meray.transfer_property(colors, tents, 0.02 * diag)
    return [("dense", dense), ("sparse", sparse)]


def digest(array):
    return hashlib.sha256(array.tobytes()).hexdigest()[:16]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=96, help="image width and height (96)")
    parser.add_argument("--quick", action="store_true", help="leave out the larger rt scene")
    parser.add_argument("--scenes", nargs="+", help="only these scenes (rt60, 1.08 M tets, only so)")
    parser.add_argument("--integrators", nargs="+", choices=INTEGRATORS, default=INTEGRATORS)
    parser.add_argument("--walk", choices=WALKS, default="auto",
                        help="auto: the widest vectorised walk where it applies (default), avx2: "
                        "four lanes at most, scalar: off")
    args = parser.parse_args(argv)
    size = args.size
    chosen = [(n, f) for n, f in scenes(args.quick)
              if (n in args.scenes if args.scenes else n != "rt60")]
    for scene, load in chosen:
        grid = load()
        for function, prop in properties(grid):
            for parallel in (False, True):
                for mode in ("EME", "ME"):
                    for interpolation in ("faces", "native"):
                        for integrator in args.integrators:
                            for threads in (1, 2):
                                if threads == 2 and integrator != "preint":
                                    continue
                                mapper = meray.vtkMERayVolumeMapper()
                                mapper.SetInputData(grid)
                                getattr(mapper, f"SetModeTo{mode}")()
                                mapper.SetIntegrator(INTEGRATOR_CONSTANTS[integrator])
                                if interpolation == "native":
                                    mapper.SetCellInterpolationToNative()
                                mapper.SetNumberOfThreads(threads)
                                set_walk(mapper, args.walk)
                                volume = meray.make_volume(mapper, prop)
                                camera = meray.fit_camera(volume.GetBounds(), azimuth=30,
                                                          elevation=20, parallel=parallel)
                                rgba, lengths = meray.render_array(mapper, volume, camera, size,
                                                                   size, path_length=True)
                                name = (f"{scene} {function} {'par' if parallel else 'per'} "
                                        f"{mode} {interpolation} {integrator} t{threads}")
                                print(f"{name:58s} rgba {digest(rgba)} len {digest(lengths)} "
                                      f"rays {mapper.GetLastRayCount()} "
                                      f"steps {mapper.GetLastStepCount()} "
                                      f"lost {mapper.GetLastLostRayCount()}")
                                sys.stdout.flush()
                                print(f"{name:58s} walk {mapper.GetLastWalkPath()}",
                                      file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
