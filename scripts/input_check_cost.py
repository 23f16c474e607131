#!/usr/bin/python3
"""What the mapper's per-frame input checks cost when nothing changed: the median of
GetLastPreprocessSeconds() over later frames (the fingerprints of the arrays the renderer reads
in place, docs/robustness.md), against the frame's own time, on 1 and 2 threads.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/input_check_cost.py
        [--n 60] [--size 512] [--frames 20]

--n is rt_analytic's size (5 n^3 tetrahedra: 60 gives the 1.08 M-tet benchmark mesh).
"""
import argparse
import statistics

import meray


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=60)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--frames", type=int, default=20)
    args = parser.parse_args()
    grid = meray.data.rt_analytic(args.n)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (1, 1, 1)), (hi, (1, 1, 1))], [(lo, 0.0), (hi, 1.0)], 5.0)
    cam = meray.fit_camera(grid.GetBounds(), 30.0, 20.0)
    print(f"{grid.GetNumberOfCells():,} tetrahedra, {args.size}², {args.frames} later frames")
    for threads in (1, 2):
        m = meray.vtkMERayVolumeMapper()
        m.SetInputData(grid)
        m.SetNumberOfThreads(threads)
        vol = meray.make_volume(m, prop)
        meray.render_array(m, vol, cam, args.size, args.size)
        checks, frames = [], []
        for _ in range(args.frames):
            meray.render_array(m, vol, cam, args.size, args.size)
            checks.append(m.GetLastPreprocessSeconds())
            frames.append(m.GetLastRenderSeconds())
        check, frame = statistics.median(checks), statistics.median(frames)
        print(f"{threads} thread(s): input checks {1000 * check:.2f} ms of a {frame:.3f} s frame "
              f"({100 * check / frame:.2f} %)")


if __name__ == "__main__":
    main()
