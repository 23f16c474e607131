#!/usr/bin/python3
"""What rendering a curved quadratic cell as linear pieces of its nodes approximates, measured:
the volume meray renders against the cell's true volume, for one boundary mid-edge node moved
out of its straight edge by delta (a fraction of the edge's length).

The true volume is the integral of det J of VTK's own interpolation (InterpolationDerivs) by a
Gauss rule exact for it. The rendered volume is the integral of meray's path lengths over a
parallel view (pixel area times the sum over 1024^2 pixels): what the renderer draws, not what
the subdivision table says. Writes docs/quadratic.md (the first line gives this command).

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/quadratic_approximation.py
        [--size 1024] [--output docs/quadratic.md]
"""
import argparse
import os

import numpy as np

import meray
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import (
    vtkQuadraticHexahedron, vtkQuadraticTetra, vtkQuadraticWedge, vtkUnstructuredGrid)

# (name, VTK class, VTK type, the moved mid-edge node, its edge's ends, a direction out of the
# cell across that edge, the parametric domain).
CELLS = [
    ("10-node tetrahedron", vtkQuadraticTetra, 24, 4, (0, 1), (0.0, -1.0, 0.0), "simplex"),
    ("20-node hexahedron", vtkQuadraticHexahedron, 25, 8, (0, 1), (0.0, -1.0, 0.0), "cube"),
    ("15-node wedge", vtkQuadraticWedge, 26, 6, (0, 1), (0.0, -1.0, 0.0), "prism"),
]
DELTAS = [0.0, 0.05, 0.1, 0.2]


def gauss(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def quadrature(domain, n=8):
    """Points and weights on [0,1]^3, the unit prism or the unit simplex (collapsed cube)."""
    x, w = gauss(n)
    g = np.array(np.meshgrid(x, x, x, indexing="ij")).reshape(3, -1).T
    wt = np.einsum("i,j,k->ijk", w, w, w).ravel()
    if domain == "cube":
        return g, wt
    if domain == "prism":  # (r, s) in the triangle by collapsing s, t along
        r, s, t = g[:, 0], g[:, 1] * (1.0 - g[:, 0]), g[:, 2]
        return np.stack([r, s, t], 1), wt * (1.0 - g[:, 0])
    r = g[:, 0]
    s = g[:, 1] * (1.0 - r)
    t = g[:, 2] * (1.0 - r - s)
    return np.stack([r, s, t], 1), wt * (1.0 - g[:, 0]) * (1.0 - g[:, 0] - s)


def true_volume(cell_class, nodes, domain):
    cell = cell_class()
    n = len(nodes)
    total = 0.0
    for p, w in zip(*quadrature(domain)):
        d = [0.0] * (3 * n)
        cell.InterpolationDerivs(list(p), d)
        d = np.array(d).reshape(3, n)
        total += w * np.linalg.det(d @ nodes)
    return abs(total)


def rendered_volume(cell_type, nodes, size):
    grid = vtkUnstructuredGrid()
    points = vtkPoints()
    points.SetDataTypeToDouble()
    points.SetData(numpy_to_vtk(nodes, deep=True))
    grid.SetPoints(points)
    grid.InsertNextCell(cell_type, len(nodes), list(range(len(nodes))))
    s = numpy_to_vtk(np.zeros(len(nodes)), deep=True)
    s.SetName("s")
    grid.GetPointData().SetScalars(s)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetMaximumOpacity(1.0)
    prop = meray.transfer_property([(0.0, (1, 1, 1)), (1.0, (1, 1, 1))], [(0.0, 0.1), (1.0, 0.1)])
    camera = meray.fit_camera(grid.GetBounds(), 0.0, 0.0, parallel=True)  # looking down -z
    _, length = meray.render_array(m, meray.make_volume(m, prop), camera, size, size,
                                   path_length=True)
    pixel = 2.0 * camera.GetParallelScale() / size
    return float(length.astype(np.float64).sum()) * pixel * pixel


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--output", default=os.path.join("docs", "quadratic.md"))
    args = parser.parse_args()
    rows = []
    for name, cls, vtk_type, node, (a, b), out, domain in CELLS:
        reference = np.array(cls().GetParametricCoords()).reshape(-1, 3)
        base = None
        for delta in DELTAS:
            nodes = reference.copy()
            edge = np.linalg.norm(nodes[b] - nodes[a])
            nodes[node] += delta * edge * np.array(out)
            exact = true_volume(cls, nodes, domain)
            drawn = rendered_volume(vtk_type, nodes, args.size)
            base = base or (exact, drawn)
            share = (drawn - base[1]) / (exact - base[0]) if delta > 0 else float("nan")
            rows.append((name, delta, exact, drawn, (drawn - exact) / exact, share))
            print(f"{name}, delta {delta:.2f}: true {exact:.6f}, rendered {drawn:.6f}, "
                  f"{100 * (drawn - exact) / exact:+.3f} %, share of the added volume "
                  f"{share:.3f}", flush=True)
    with open(args.output, "w") as f:
        f.write("`PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 "
                "scripts/quadratic_approximation.py`\n\n")
        f.write("# Quadratic cells as linear pieces: what is approximated\n\n")
        f.write("meray renders a quadratic cell as linear cells of its own nodes "
                "(`Filters/Core/QuadraticCells.h`): exact where the cell's edges are straight "
                "and its field linear along them (the oracle tests of `test_quadratic_cells`). A "
                "curved cell's edges and faces become the straight ones through its nodes: along "
                "an edge whose mid-node lies delta off the straight edge, the parabola is at "
                "most delta / 4 from the two chords through its mid-node (at a quarter and "
                "three quarters along); the same holds for the field: where a mid-node's value "
                "departs by e from the mean of its edge's ends, the linear pieces are at most "
                "e / 4 off the quadratic interpolant along the edge, and exact at every node.\n\n")
        f.write(f"The volume rendered ({args.size}² parallel view, path lengths summed) against "
                "the cell's true volume (VTK's interpolation, Gauss quadrature), one boundary "
                "mid-edge node moved out of the cell by delta times the edge's length, the "
                "reference cell's other nodes at VTK's parametric coordinates:\n\n")
        f.write("| cell | delta | true volume | rendered | relative difference | share of the "
                "volume the curving adds that is rendered |\n")
        f.write("| --- | ---: | ---: | ---: | ---: | ---: |\n")
        for name, delta, exact, drawn, rel, share in rows:
            f.write(f"| {name} | {delta:.2f} | {exact:.6f} | {drawn:.6f} | {100 * rel:+.3f} % | "
                    + ("" if delta == 0 else f"{share:.3f}") + " |\n")
        f.write("\nAt delta 0 the difference is the pixel sampling of the volume integral alone "
                "(the silhouette's pixels); the last column, rendered minus rendered at delta 0 "
                "over true minus true at delta 0, cancels most of it. The linear pieces take in "
                "about 3/4 of the volume the curving adds, as a parabolic segment has 4/3 the "
                "area of the triangle through its mid-point: a quarter of the curving is lost, "
                "on every cell kind alike (the spread around 0.75 is the sampling's).\n")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
