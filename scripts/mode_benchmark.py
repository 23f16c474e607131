#!/usr/bin/python3
"""ME against EME in one process, frames interleaved: is ME the faster mode?

`meray bench` runs each renderer in its own worker, one after the other, and this shared machine
drifts by more than the two modes differ between those workers. Here both mappers render the
same mesh in one process, in alternating order (EME, ME, then ME, EME, ...), so that the
drift falls on both alike. Scene, camera and mapper settings are `meray bench`'s (its rt
scene, meray.data.rt_analytic(n), its dense transfer function or another of its functions
(`--function`: sparse10 is the opacity tent 10 % of the cells meet), the bench's camera turned by 2
degrees of azimuth a round, ray offset, maximum opacity, missing-ray count), 1024², the
default integrator. The first round (each mapper's first frame: topology, records) is not
counted; the others are later frames. Prints each mode's median and fastest wall and CPU
seconds, the ME ÷ EME ratios of the medians and of every round, the median of the rounds'
ratios with the number of rounds ME won, and whether the two modes drew
the same picture in every round (they must: ME's records hold EME's values); exits 1 if not.

    PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 \\
        scripts/mode_benchmark.py [--n 60] [--rounds 7] [--threads 2] [--size 1024]
"""

import argparse
import statistics
import sys
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=60, help="rt_analytic cells a side (60: 1.08 M tets)")
    parser.add_argument("--rounds", type=int, default=7, help="later frames of each mode")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--size", type=int, default=1024, help="image width and height")
    parser.add_argument("--function", default="dense",
                        help="meray bench's transfer function (dense, sparse, sparse10)")
    args = parser.parse_args()
    if args.n < 1 or args.rounds < 1 or args.threads < 1 or args.size < 1:
        sys.exit("mode_benchmark.py: --n, --rounds, --threads and --size must be positive")
    try:
        import meray
        from meray import bench
    except ImportError as e:
        sys.exit(f"mode_benchmark.py: cannot import meray ({e}); set PYTHONPATH to the build "
                 "tree's build/lib/python3/dist-packages:build/lib and use /usr/bin/python3")

    if args.function not in bench.FUNCTIONS:
        sys.exit(f"mode_benchmark.py: --function must be one of {', '.join(bench.FUNCTIONS)}")
    grid = bench.load_scene(meray, {"scene": "rt", "n": args.n})
    prop, _ = bench.scene_property(meray, grid, args.function)
    modes = ("EME", "ME")
    mappers = {}
    for mode in modes:
        mapper = meray.vtkMERayVolumeMapper()
        mapper.SetInputData(grid)
        getattr(mapper, f"SetModeTo{mode}")()
        mapper.SetNumberOfThreads(args.threads)
        mapper.SetRayOffset(bench.RAY_OFFSET)
        mapper.SetMaximumOpacity(bench.MAXIMUM_OPACITY)
        mapper.CountMissingRaysOn()
        mappers[mode] = (mapper, meray.make_volume(mapper, prop))
    wall = {mode: [] for mode in modes}
    cpu = {mode: [] for mode in modes}
    differing = 0  # pixels where ME's image is not EME's, over all rounds
    print(f"mode_benchmark.py: rt n = {args.n} ({grid.GetNumberOfCells():,} cells), "
          f"{args.size}², {args.threads} thread(s), {args.rounds} rounds, "
          f"{args.function} transfer function", flush=True)
    for r in range(args.rounds + 1):
        images = {}
        for mode in modes if r % 2 == 0 else modes[::-1]:
            mapper, volume = mappers[mode]
            camera = meray.fit_camera(volume.GetBounds(), azimuth=bench.CAMERA_AZIMUTH + 2 * r,
                                      elevation=bench.CAMERA_ELEVATION, view_angle=bench.VIEW_ANGLE)
            c0, w0 = time.process_time(), time.perf_counter()
            images[mode] = meray.render_array(mapper, volume, camera, args.size, args.size)
            c1, w1 = time.process_time(), time.perf_counter()
            if r > 0:
                wall[mode].append(w1 - w0)
                cpu[mode].append(c1 - c0)
        differing += int((images["ME"] != images["EME"]).any(axis=-1).sum())
        if r > 0:
            print(f"  round {r}/{args.rounds}: EME {wall['EME'][-1]:.3f} s, "
                  f"ME {wall['ME'][-1]:.3f} s", flush=True)
    for mode in modes:
        print(f"{mode}: wall median {statistics.median(wall[mode]):.3f} s "
              f"(fastest {min(wall[mode]):.3f}), CPU median {statistics.median(cpu[mode]):.3f} s "
              f"(fastest {min(cpu[mode]):.3f})")
    rounds = [round(m / e, 3) for m, e in zip(wall["ME"], wall["EME"])]
    print(f"ME / EME: wall {statistics.median(wall['ME']) / statistics.median(wall['EME']):.3f}, "
          f"CPU {statistics.median(cpu['ME']) / statistics.median(cpu['EME']):.3f}; "
          f"each round (wall) {rounds}")
    # A round's two frames are seconds apart, the medians' frames minutes: the rounds' own
    # ratios leave out more of the host's drift.
    exact = [m / e for m, e in zip(wall["ME"], wall["EME"])]
    faster = sum(1 for r in exact if r < 1.0)
    print(f"ME / EME by round (wall): median {statistics.median(exact):.3f}, ME faster in "
          f"{faster} of {len(exact)} rounds")
    if differing:
        sys.exit(f"mode_benchmark.py: ME's images differ from EME's in {differing:,} pixels")
    print(f"images: ME's equal EME's in all {args.rounds + 1} rounds")


if __name__ == "__main__":
    main()
