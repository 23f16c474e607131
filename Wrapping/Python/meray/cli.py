"""meray's command-line tool.

``meray render [FILE]`` renders a tetrahedral unstructured grid (by default the bundled
combustion chamber) with vtkMERayVolumeMapper.RenderToImage -- no render window, no X server
-- writes a PNG or PPM image (or --orbit frames) and reports the render time and the memory the
mapper used; it also reads PLOT3D XYZ + Q files. ``meray info [FILE]`` prints the thesis' Table 3
counts, the cell types and arrays and the ME/EME memory measured at 128^2..1024^2.
``meray bench`` measures run time against error of meray's integrators and VTK's mappers
(meray/bench.py; ``meray bench --help``).

Run it through the ``bin/meray`` launcher, or as ``/usr/bin/python3 -m meray.cli`` with the
build tree's package on PYTHONPATH. Errors the user can fix (bad options, missing or unreadable
files, unknown arrays, non-tetrahedral grids) end the program with a one-line message on stderr
and exit status 1 (2 for command-line syntax errors), never with a traceback.
"""

import argparse
import math
import os
import resource
import sys
import time

from meray.options import (CELL_ORDERS, INTEGRATORS, INTERPOLATIONS, MODES, VECTOR_LANES, WALKS,
                           Parser, set_walk)
from meray.vtkcompat import cell_class_name, cell_types

EXAMPLE = (
    "bin/meray render Data/limb_ugrid.vtk --array chem_0 --size 800x600 "
    "--azimuth 30 --elevation 20 --mode ME -o limb.png"
)

# Defaults of `meray render`, chosen so that the bundled combustion chamber fills the image
# and its dense oxygen posts stand out from the lighter gas around them.
DEFAULT_SIZE = (1024, 1024)
DEFAULT_AZIMUTH = -40.0
DEFAULT_ELEVATION = 25.0
DEFAULT_ZOOM = 1.1
DEFAULT_VIEW_ANGLE = 30.0
COLORMAP_CHOICES = ("default", "Cool to Warm", "Viridis", "Inferno")
DEFAULT_OPACITY = 1.0
# The opacity unit distance defaults to this fraction of the grid's bounding-box diagonal, so
# a grid looks the same whatever its length unit.
DEFAULT_UNIT_DISTANCE_FRACTION = 0.05
DEFAULT_BACKGROUND = (0.0, 0.0, 0.0)
DEFAULT_OUTPUT = "meray.png"
# Azimuth step (degrees) between the frames of --frames N.
FRAME_AZIMUTH_STEP = 2.0
IMAGE_FORMATS = (".png", ".ppm")
INFO_EXAMPLE = "bin/meray info Data/combxyz.bin --q Data/combq.bin --function Density"
# The image sizes of the thesis' Tables 4 and 5 (square images).
INFO_SIZES = (128, 256, 512, 1024)

MAX_IMAGE_SIDE = 65536


class CLIError(Exception):
    """A problem the user can fix; reported as one line on stderr, exit status 1."""

    status = 1


class UsageError(CLIError):
    """Inconsistent options (found after parsing); one line on stderr, exit status 2."""

    status = 2


# ---------------------------------------------------------------------------
# Argument parsing
# ---------------------------------------------------------------------------


def _size(text):
    parts = text.lower().replace("*", "x").split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        width, height = int(parts[0]), int(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid size '{text}': expected WIDTHxHEIGHT in pixels, e.g. 1024x768"
        ) from None
    if not (1 <= width <= MAX_IMAGE_SIDE and 1 <= height <= MAX_IMAGE_SIDE):
        raise argparse.ArgumentTypeError(
            f"invalid size '{text}': width and height must be in [1, {MAX_IMAGE_SIDE}]"
        )
    return width, height


def _number(kind, low=None, high=None, low_open=False, what="value"):
    """An argparse type: `kind` (int or float) within [low, high] (low excluded if low_open)."""

    def convert(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"invalid {what} '{text}': expected {'an integer' if kind is int else 'a number'}"
            ) from None
        if kind is float and not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"invalid {what} '{text}': must be finite")
        if low is not None and (value <= low if low_open else value < low):
            bound = f"> {low:g}" if low_open else f">= {low:g}"
            raise argparse.ArgumentTypeError(f"invalid {what} '{text}': must be {bound}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"invalid {what} '{text}': must be <= {high:g}")
        return value

    return convert


def build_parser():
    parser = Parser(
        prog="meray",
        description="meray: robust, memory-efficient ray casting of tetrahedral unstructured\n"
        "grids (ME-Ray / EME-Ray) for VTK.",
        epilog=f"examples:\n  {EXAMPLE}\n  {INFO_EXAMPLE}\n\nRun 'meray render --help' for the "
        "render options, 'meray info --help' for the mesh report's, 'meray bench --help' for the "
        "benchmark's.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"meray {_version()}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    _add_render_parser(commands)
    _add_info_parser(commands)
    commands.add_parser(
        "bench", add_help=False,
        help="run time against error: meray's integrators vs VTK's mappers (meray bench --help)")
    return parser


def _version():
    try:
        import meray

        return meray.__version__
    except Exception:  # the version is informative only
        return "unknown"


def _add_render_parser(commands):
    p = commands.add_parser(
        "render",
        help="render a grid to a PNG or PPM (bundled combustion chamber by default)",
        description="Render an unstructured grid of linear 3D cells (tetrahedra, hexahedra,\n"
        "voxels, wedges, pyramids, prisms, mixed) with vtkMERayVolumeMapper into a PNG or PPM, "
        "with no\n"
        "window and no X server, and report the render time, the rays cast and the memory used.\n"
        "Without FILE it renders the bundled combustion chamber (Density, 215,040 tetrahedra,\n"
        "or 43,008 hexahedra with --hexahedra); FILE with --q Q_FILE is a PLOT3D pair.",
        epilog=(
            "examples:\n"
            f"  {EXAMPLE}\n"
            "  bin/meray render --size 512x512 --frames 5 --threads 1\n"
            "  bin/meray render Data/combxyz.bin --q Data/combq.bin --function Pressure "
            "--hexahedra -o p.ppm\n"
            "  bin/meray render --size 256x256 --orbit 36 -o frames/%04d.png\n"
            "  bin/meray render mesh.vtu --array pressure --cell --range 0 10 "
            "--parallel -o pressure.png\n\n"
            "The camera looks at the centre of the grid down -z; --azimuth and --elevation "
            "rotate it\n(about the view-up and the right axis), --zoom magnifies. The transfer "
            "function is a\nblue-white-orange colour ramp and an opacity ramp from 0 at LO to "
            "--opacity at HI.\nExit status: 0 on success, 1 on a bad file or rendering error, "
            "2 on bad options."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "file",
        nargs="?",
        metavar="FILE",
        help="a mesh file: .vtu, .vtk, .pvtu, .vtm, Exodus II (.e, .exo, .ex2, .g), CGNS, "
        "Fluent (.cas), OpenFOAM (a case folder, .foam or controlDict), Tecplot, EnSight "
        "(.case), .off; through meshio gmsh (.msh), Abaqus (.inp), Nastran (.bdf, .nas), MED, "
        "Medit, ... (see --format); or a PLOT3D XYZ file with --q (default: the bundled "
        "combustion chamber)",
    )

    g = p.add_argument_group("data")
    g.add_argument(
        "--array",
        metavar="NAME",
        help="point or cell array to render (default: the active scalars, else the first "
        "numeric point array, else the first cell array); component 0 of vector arrays",
    )
    assoc = g.add_mutually_exclusive_group()
    assoc.add_argument(
        "--point", dest="association", action="store_const", const="point",
        help="take the array from the point data",
    )
    assoc.add_argument(
        "--cell", dest="association", action="store_const", const="cell",
        help="take the array from the cell data",
    )
    g.add_argument(
        "--tetrahedralize",
        action="store_true",
        help="split all 3D cells into tetrahedra first (vtkDataSetTriangleFilter); needed for "
        "Lagrange cells and polyhedra, optional otherwise",
    )
    _add_file_arguments(g)
    _add_plot3d_arguments(g)

    g = p.add_argument_group("image and camera")
    g.add_argument(
        "--size", type=_size, default=DEFAULT_SIZE, metavar="WxH",
        help=f"image size in pixels (default {DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]})",
    )
    g.add_argument("--width", type=_number(int, 1, MAX_IMAGE_SIDE, what="width"), metavar="W",
                   help="image width (overrides --size)")
    g.add_argument("--height", type=_number(int, 1, MAX_IMAGE_SIDE, what="height"), metavar="H",
                   help="image height (overrides --size)")
    g.add_argument("--azimuth", type=_number(float, what="azimuth"), default=DEFAULT_AZIMUTH,
                   metavar="DEG", help=f"camera azimuth in degrees (default {DEFAULT_AZIMUTH:g})")
    g.add_argument("--elevation", type=_number(float, what="elevation"),
                   default=DEFAULT_ELEVATION, metavar="DEG",
                   help=f"camera elevation in degrees (default {DEFAULT_ELEVATION:g})")
    g.add_argument("--zoom", type=_number(float, 0.0, low_open=True, what="zoom"),
                   default=DEFAULT_ZOOM, metavar="F",
                   help=f"zoom factor, > 1 magnifies (default {DEFAULT_ZOOM:g})")
    proj = g.add_mutually_exclusive_group()
    proj.add_argument("--parallel", dest="parallel", action="store_true",
                      help="parallel (orthographic) projection")
    proj.add_argument("--perspective", dest="parallel", action="store_false",
                      help="perspective projection (default)")
    g.add_argument("--view-angle", type=_number(float, 0.0, 179.0, low_open=True,
                                                what="view angle"),
                   default=DEFAULT_VIEW_ANGLE, metavar="DEG",
                   help=f"perspective view angle in degrees (default {DEFAULT_VIEW_ANGLE:g})")
    g.add_argument("--background", type=_number(float, 0.0, 1.0, what="background component"),
                   nargs=3, default=list(DEFAULT_BACKGROUND), metavar=("R", "G", "B"),
                   help="background colour, components in [0, 1] (default 0 0 0)")
    g.add_argument("-o", "--output", default=DEFAULT_OUTPUT, metavar="IMAGE",
                   help="output image, PNG or binary PPM (P6) by its extension .png or .ppm; with "
                   "--orbit a printf pattern such as frames/%%04d.png (default "
                   f"{DEFAULT_OUTPUT})")

    g = p.add_argument_group("transfer function")
    g.add_argument("--opacity", type=_number(float, 0.0, what="opacity"),
                   default=DEFAULT_OPACITY, metavar="A",
                   help="opacity (attenuation per unit distance) at the top of the 2-point "
                   f"opacity ramp (default {DEFAULT_OPACITY:g})")
    g.add_argument("--unit-distance", type=_number(float, 0.0, low_open=True,
                                                   what="unit distance"),
                   metavar="D",
                   help="scalar opacity unit distance, in the grid's units (default "
                   f"{DEFAULT_UNIT_DISTANCE_FRACTION:g} x the bounding-box diagonal)")
    g.add_argument("--range", type=_number(float, what="range bound"), nargs=2,
                   metavar=("LO", "HI"),
                   help="scalar range of the transfer function (default: the array's range, "
                   "or its percentiles with --ramp percentiles)")
    g.add_argument("--scale", choices=("auto", "linear", "log"), default="auto",
                   help="colour and opacity linear in the value or in its logarithm (default "
                   "auto: log for a positive field spanning more than 3 decades)")
    g.add_argument("--ramp", choices=("range", "percentiles"), default="range",
                   help="the opacity ramp and colour map over the array's whole range, or over "
                   "its 2nd to 98th percentiles, so that a few outliers do not flatten the "
                   "picture (default range)")
    g.add_argument("--colormap", choices=COLORMAP_CHOICES, default="default", metavar="NAME",
                   help="colour map: " + ", ".join(f"'{c}'" for c in COLORMAP_CHOICES)
                   + " (default: meray's blue-white-orange)")

    g = p.add_argument_group("mapper")
    g.add_argument("--mode", type=str.upper, choices=tuple(MODES), default="EME",
                   help="EME stores no faces; ME spends memory on per-cell and per-point records "
                   "(tetrahedra) or cached face parameters (other cells); same image (default EME)")
    g.add_argument("--interpolation", type=str.lower, choices=tuple(INTERPOLATIONS),
                   default="faces",
                   help="scalar inside non-tetrahedral cells: linear between the entry and exit "
                   "faces (default, the thesis) or the cell's own (trilinear) interpolation")
    g.add_argument("--integrator", type=str.lower, choices=tuple(INTEGRATORS),
                   default="preint",
                   help="ray integrator: partial pre-integration (preint, the mapper's default), "
                   "exact linear, the thesis' 2nd-order update, homogeneous (exact for cell "
                   "scalars) or the slow reference (default preint)")
    g.add_argument("--threads", type=_number(int, 0, 1024, what="thread count"), default=0,
                   metavar="N", help="render threads, 0 = all hardware threads (default 0)")
    g.add_argument("--walk", choices=WALKS, default="auto",
                   help="the ray walk: vectorised where the mesh is all tetrahedra with point "
                   "scalars, eight rays at once where the CPU has AVX-512 and four where it has "
                   "AVX2 (auto, avx512: the default), four at most (avx2), or always scalar; "
                   "same image")
    g.add_argument("--cell-order", choices=tuple(CELL_ORDERS), default="auto",
                   help="the order the walk holds the cells in: along a space-filling curve "
                   "where the input's is scattered (auto, the default: a mesher's insertion "
                   "order), always the input's (input: no copy) or always the curve's "
                   "(space-filling); same image")
    g.add_argument("--sample-distance", type=_number(float, 0.1, 100.0, what="sample distance"),
                   default=1.0, metavar="PX",
                   help="distance between rays in pixels, > 1 renders coarser and scales up "
                   "(default 1)")
    frames = g.add_mutually_exclusive_group()
    frames.add_argument("--frames", type=_number(int, 1, what="frame count"), default=1,
                        metavar="N", help="render N frames, each after a "
                        f"{FRAME_AZIMUTH_STEP:g} degree azimuth step, to compare the first frame "
                        "(which builds the topology) with later ones; the image is the first "
                        "frame (default 1)")
    frames.add_argument("--orbit", type=_number(int, 1, 100000, what="frame count"),
                        metavar="N",
                        help="write N frames around the grid (azimuth steps of 360/N degrees), "
                        "one image each, named by the -o pattern (a plain name gets _%%04d "
                        "before its extension; its folder is created), and print each frame's "
                        "time")
    p.set_defaults(parallel=False, handler=run_render)
    return p


def _add_file_arguments(group):
    from meray.formats import formats

    group.add_argument(
        "--format", choices=list(formats()), metavar="NAME",
        help="read FILE as this format instead of by its extension: "
        + ", ".join(formats()))
    group.add_argument(
        "--time", type=int, metavar="STEP",
        help="the time step to read (from 0) of a file with several: Exodus, CGNS, OpenFOAM, "
        "EnSight (default 0)")
    group.add_argument(
        "--block", action="append", metavar="NAME_OR_INDEX",
        help="read only this block (element block, zone, piece: by name or index; repeat for "
        "several; default all, merged into one grid)")


def _add_plot3d_arguments(group):
    group.add_argument(
        "--q", metavar="Q_FILE",
        help="PLOT3D solution (Q) file: FILE is then the PLOT3D XYZ (grid) file, read by VTK's "
        "vtkMultiBlockPLOT3DReader (first block)")
    group.add_argument(
        "--function", metavar="NAME_OR_NUMBER",
        help="PLOT3D scalar function to compute and render, by VTK's name or number: "
        + ", ".join(f"{name} {number}" for number, name in _plot3d_functions().items())
        + " (default Density 100)")
    group.add_argument(
        "--hexahedra", action="store_true",
        help="PLOT3D input (the bundled combustion chamber or FILE with --q): keep the native "
        "hexahedra (43,008 for the chamber) instead of splitting them into tetrahedra")


def _plot3d_functions():
    from meray.data import PLOT3D_FUNCTIONS

    return PLOT3D_FUNCTIONS


def _add_info_parser(commands):
    p = commands.add_parser(
        "info",
        help="a grid's counts (the thesis' Table 3), cell types, arrays and measured ME/EME memory",
        description="Describe an unstructured grid as the thesis does: its Table 3 columns\n"
        "(vertices, boundary vertices, faces, boundary faces, cells; each face counted once, a\n"
        "quadrilateral or polygon as one face), its cells by type, its numeric arrays and\n"
        "their ranges, and the auxiliary memory vtkMERayVolumeMapper needs in ME and EME mode at\n"
        "128^2 ... 1024^2 pixels (the thesis' Tables 4 and 5), measured by building the\n"
        "structures and rendering one frame per size with the camera and transfer function of\n"
        "'meray render'. Without FILE it describes the bundled combustion chamber.",
        epilog=(
            "examples:\n"
            "  bin/meray info\n"
            f"  {INFO_EXAMPLE} --hexahedra\n"
            "  bin/meray info Data/limb_ugrid.vtk --json\n\n"
            "Exit status: 0 on success, 1 on a bad file or rendering error, 2 on bad options."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", nargs="?", metavar="FILE",
                   help="any grid 'meray render' reads (default: the bundled combustion chamber)")
    g = p.add_argument_group("data")
    _add_file_arguments(g)
    g.add_argument("--array", metavar="NAME",
                   help="array whose transfer function the memory frames use (default as in "
                   "'meray render')")
    assoc = g.add_mutually_exclusive_group()
    assoc.add_argument("--point", dest="association", action="store_const", const="point",
                       help="take the array from the point data")
    assoc.add_argument("--cell", dest="association", action="store_const", const="cell",
                       help="take the array from the cell data")
    g.add_argument("--tetrahedralize", action="store_true",
                   help="split all 3D cells into tetrahedra first, as 'meray render' does")
    _add_plot3d_arguments(g)
    g = p.add_argument_group("report")
    g.add_argument("--sizes", type=_sizes, default=INFO_SIZES, metavar="N[,N...]",
                   help="square image sizes at which to measure the memory (default "
                   + ",".join(map(str, INFO_SIZES)) + ")")
    g.add_argument("--threads", type=_number(int, 0, 1024, what="thread count"), default=0,
                   metavar="N", help="render threads, 0 = all hardware threads (default 0)")
    g.add_argument("--json", action="store_true",
                   help="print the report as one JSON object instead of text")
    p.set_defaults(handler=run_info)
    return p


def _sizes(text):
    try:
        sizes = tuple(int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid sizes '{text}': expected image sides separated by commas, e.g. 128,256"
        ) from None
    if not sizes or not all(1 <= n <= MAX_IMAGE_SIDE for n in sizes):
        raise argparse.ArgumentTypeError(
            f"invalid sizes '{text}': each side must be in [1, {MAX_IMAGE_SIDE}]")
    return sizes


# ---------------------------------------------------------------------------
# VTK messages: captured instead of printed, so errors stay one line
# ---------------------------------------------------------------------------


class _VTKMessages:
    """Routes VTK's error/warning text to a string while active (and silences vtkLogger's
    stderr copy); messages() returns them as one line each."""

    def __enter__(self):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow

        self._logger = vtkLogger
        self._stderr_verbosity = vtkLogger.GetCurrentVerbosityCutoff()
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
        self._output_window = vtkOutputWindow
        self._previous = vtkOutputWindow.GetInstance()
        self.window = vtkStringOutputWindow()
        vtkOutputWindow.SetInstance(self.window)
        return self

    def __exit__(self, *exc):
        self._output_window.SetInstance(self._previous)
        self._logger.SetStderrVerbosity(self._stderr_verbosity)
        return False

    def messages(self):
        found = []
        for block in self.window.GetOutput().split("\n\n"):
            lines = [line.strip() for line in block.strip().splitlines() if line.strip()]
            if lines and " In " in lines[0] and ", line " in lines[0]:
                lines = lines[1:]  # "ERROR: In ./IO/foo.cxx, line 12"
            if not lines:
                continue
            text = lines[0]
            # "vtkXMLReader (0x1234): message" -> "message"
            head, sep, rest = text.partition("): ")
            if sep and " (0x" in head:
                text = rest
            if text not in found:
                found.append(text)
        return found


# ---------------------------------------------------------------------------
# render
# ---------------------------------------------------------------------------


def _fmt_bytes(n):
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if abs(n) < 1024.0 or unit == "GiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024.0
    return f"{n:.1f} GiB"


def _load(args, vtk_messages):
    """Reads the input grid; returns (grid, description)."""
    import meray

    if args.file is None or args.q is not None:
        for option, value in (("--format", args.format), ("--time", args.time),
                              ("--block", args.block)):
            if value is not None:
                raise UsageError(f"{option} applies to a mesh FILE, not to PLOT3D input")
        return _load_plot3d(args)
    if args.hexahedra:
        raise UsageError("--hexahedra applies to PLOT3D input: give no FILE (the bundled data) "
                         "or an XYZ FILE with --q")
    if args.function is not None:
        raise UsageError("--function chooses a PLOT3D function: give no FILE (the bundled data) "
                         "or an XYZ FILE with --q")

    path = args.file
    try:
        result = _read_with_progress(path, args)
    except (ValueError, OSError) as e:
        if "unknown file type" in str(e):
            raise CLIError(f"{e}; a PLOT3D XYZ file needs its Q file given by --q") from None
        # The first message is the cause; the pipeline's "returned failure" ones add nothing.
        details = [m for m in vtk_messages.messages()
                   if "returned failure for request" not in m and str(e) not in m]
        raise CLIError(str(e) + (f" (VTK: {details[0]})" if details else "")) from None
    args.read_notes = result.notes
    return result.grid, path


def _load_plot3d(args):
    """The bundled combustion chamber, or FILE + --q read as PLOT3D; returns (grid, description)."""
    import meray

    try:
        number = meray.data.plot3d_function(args.function if args.function is not None else 100)
    except ValueError as e:
        raise CLIError(str(e)) from None
    cells = "hexahedra" if args.hexahedra else "tetrahedralised"
    name = meray.data.PLOT3D_FUNCTIONS[number]
    if args.file is None:
        if args.q is not None:
            raise UsageError(f"--q {args.q}: give the PLOT3D XYZ file as FILE")
        try:
            grid = meray.data.combustion_chamber(tetrahedra=not args.hexahedra,
                                                 scalar_function=number)
        except OSError as e:  # Data/ not found
            raise CLIError(f"cannot load the bundled combustion chamber: {e}") from None
        except ValueError as e:
            raise CLIError(str(e)) from None
        return grid, f"bundled combustion chamber (NASA PLOT3D, {cells})"
    for option, path in (("", args.file), ("--q ", args.q)):
        _check_file(path, "a PLOT3D file", option)
    try:
        grid = meray.data.read_plot3d(args.file, args.q, number, tetrahedra=not args.hexahedra)
    except (ValueError, OSError) as e:
        raise CLIError(str(e)) from None
    return grid, f"{args.file} + {args.q} (PLOT3D, {name} {number}, {cells})"


def _check_output(args):
    """The output path (with --orbit: a printf pattern with one integer field, its folder
    created), checked for a known extension and a writable folder."""
    output = args.output
    if not output.lower().endswith(IMAGE_FORMATS):
        raise UsageError(f"--output {output}: unknown image type, expected a .png or .ppm file")
    if args.orbit:
        if "%" not in output:
            stem, ext = os.path.splitext(output)
            output = stem + "_%04d" + ext
        try:
            names = {output % 0, output % 1}
        except (TypeError, ValueError):
            names = set()
        if len(names) != 2:
            raise UsageError(f"--output {args.output}: with --orbit, expected a name or a printf "
                             "pattern with one integer field, e.g. frames/%04d.png")
        out_dir = os.path.dirname(os.path.abspath(output % 0))
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise CLIError(f"--output {args.output}: cannot create {out_dir}: "
                           f"{e.strerror or e}") from None
        if not os.access(out_dir, os.W_OK):
            raise CLIError(f"--output {args.output}: permission denied")
        return output
    out_dir = os.path.dirname(os.path.abspath(output))
    if not os.path.isdir(out_dir):
        raise CLIError(f"--output {output}: directory {out_dir} does not exist")
    if not os.access(out_dir, os.W_OK) or (os.path.exists(output) and not os.access(output, os.W_OK)):
        raise CLIError(f"--output {output}: permission denied")
    return output


def _write_image(path, image, background):
    import meray

    rgb = meray.composite_over(image, tuple(background))
    try:
        meray.write_image(path, rgb)
    except OSError as e:
        raise CLIError(f"{path}: {e}") from None


def _orbit_frame_line(args, index, stats, path):
    """One line per --orbit frame; the first frame's topology build is shown apart."""
    azimuth = (args.azimuth + 360.0 * index / args.orbit + 180.0) % 360.0 - 180.0
    text = (f"frame {index + 1:{len(str(args.orbit))}d}/{args.orbit}: azimuth {azimuth:7.2f}, "
            f"{stats['seconds']['total']:.3f} s (")
    if stats["rebuilt_topology"]:
        text += f"preprocess incl. topology {stats['seconds']['preprocess']:.3f} s, "
    text += f"rays {stats['seconds']['rays']:.3f} s) -> {path}"
    return text


def _check_file(path, expected, option=""):
    """meray.data.check_file as a one-line CLI error."""
    import meray

    try:
        meray.data.check_file(path, expected)
    except (OSError, ValueError) as e:
        raise CLIError(f"{option}{e}") from None


def _read_with_progress(path, args):
    """meray.formats.read with a bar on a terminal (large files take seconds)."""
    from meray import formats
    from meray.progress import Progress

    with Progress(f"reading {os.path.basename(os.path.normpath(path))}") as bar:
        return formats.read(path, args.format, args.time, args.block, progress=bar)


class _RenderProgress:
    """The bar of `meray render` on a terminal: within each frame the mapper's progress events
    (the topology, then the rays), and the frames; in rays per second."""

    STAGES = {"Building the topology": "topology", "Casting rays": "rays"}

    def __init__(self, mapper, frames, rays):
        from meray.progress import Progress

        self.mapper, self.frames, self.rays = mapper, frames, max(1, rays)
        self.frame = 0
        self.bar = Progress("render", total=frames * self.rays, unit="rays")
        self.tag = None
        if self.bar.enabled:  # no observer, no progress work in the mapper
            self.tag = mapper.AddObserver("ProgressEvent", self._observe)

    def _observe(self, obj, event):
        label = self.STAGES.get(obj.GetProgressText(), "render")
        if self.frames > 1:
            label = f"frame {self.frame + 1}/{self.frames} {label}"
        if label != self.bar.label:
            self.bar.set_label(label)
        self.bar.update((self.frame + obj.GetProgress()) * self.rays)

    def render(self, frame, volume, camera, width, height):
        import meray

        self.frame = frame
        try:
            image = meray.render_array(self.mapper, volume, camera, width, height)
        except BaseException:
            self.close()
            raise
        self.bar.update((frame + 1) * self.rays)
        return image

    def close(self):
        if self.tag is not None:
            self.mapper.RemoveObserver(self.tag)
            self.tag = None
        self.bar.close()


def _cell_type_summary(grid):
    """{cell type name: count} of the grid's cells."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    types = cell_types(grid)
    counts = np.bincount(types)
    summary = {}
    for t in np.nonzero(counts)[0]:
        name = cell_class_name(int(t)) or f"type {t}"
        summary[name[3:].lower() if name.startswith("vtk") else name] = int(counts[t])
    return summary


LINEAR_3D = ("tetra", "voxel", "hexahedron", "wedge", "pyramid", "pentagonalprism",
             "hexagonalprism")
# Rendered as the linear cells of their node lattice (vtkMERayLagrangeCells).
LAGRANGE_3D = ("lagrangetetra", "lagrangehexahedron", "lagrangewedge", "beziertetra",
               "bezierhexahedron", "bezierwedge")
LAGRANGE_TYPES = (71, 72, 73)  # VTK_LAGRANGE_TETRAHEDRON, _HEXAHEDRON, _WEDGE
BEZIER_TYPES = (78, 79, 80)  # VTK_BEZIER_TETRAHEDRON, _HEXAHEDRON, _WEDGE


def _check_cells(grid, source, tetrahedralize):
    """The grid to render: linear 3D cells as they are (2D cells are left out by the mapper,
    which warns), anything else only with --tetrahedralize."""

    _check_cell_types(grid, source)
    summary = _cell_type_summary(grid)
    if tetrahedralize and list(summary) != ["tetra"]:
        import meray

        out = meray.data.tetrahedralise(grid, tetrahedra_only=True)
        if out.GetNumberOfCells() == 0:
            raise CLIError(f"{source}: no 3D cells to tetrahedralise")
        return out, True
    others = {}
    for t in range(256):
        name = cell_class_name(t) or ""
        short = name[3:].lower() if name.startswith("vtk") else name
        if short in summary and short not in LINEAR_3D + ("polyhedron",) + LAGRANGE_3D and \
                _dimension(t) == 3 and not _linear_pieces(t):
            others[short] = summary[short]
    if others:
        listed = ", ".join(f"{name}: {n:,}" for name, n in others.items())
        raise CLIError(
            f"{source}: {sum(others.values()):,} of {grid.GetNumberOfCells():,} cells are not "
            f"linear 3D cells ({listed}); meray renders tetrahedra, hexahedra, voxels, wedges, "
            "pyramids, pentagonal and hexagonal prisms, polyhedra, Lagrange and Bezier cells, "
            "and the "
            "quadratic cells of 10, 12, 13, 15, 18, 20 and 27 nodes: "
            "re-run with --tetrahedralize"
        )
    if not any(name in LINEAR_3D + ("polyhedron",) + LAGRANGE_3D or name in _quadratic_names()
               for name in summary):
        raise CLIError(f"{source}: no 3D cells to render ("
                       + ", ".join(f"{name}: {n:,}" for name, n in summary.items()) + ")")
    return grid, False


def _linear_pieces(cell_type):
    """The linear pieces a quadratic cell of this type is rendered as (0: not cut)."""
    import meray

    return meray.vtkMERayVolumeMapper.GetNumberOfLinearPieces(int(cell_type))


def _quadratic_names():

    names = (cell_class_name(t) for t in range(256) if _linear_pieces(t))
    return {name[3:].lower() for name in names if name}


def _subdivision_note(grid):
    """'note:' text for the quadratic cells rendered as linear pieces of their nodes, or None."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    counts = np.bincount(cell_types(grid), minlength=256)
    parts, pieces = [], 0
    for t in np.nonzero(counts)[0]:
        k = _linear_pieces(t)
        if k:
            name = cell_class_name(int(t))[3:]
            parts.append(f"{int(counts[t]):,} {name} cells into {k} each")
            pieces += k * int(counts[t])
    notes = []
    if parts:
        notes.append(f"quadratic cells rendered as {pieces:,} linear cells of their own nodes ("
                     + ", ".join(parts)
                     + "): straight edges between the nodes, the field linear in each")
    lagrange = int(sum(counts[t] for t in LAGRANGE_TYPES))
    if lagrange:
        notes.append(f"{lagrange:,} Lagrange cells rendered as the linear cells of their node "
                     "lattice: straight edges between the nodes, the field linear in each")
    bezier = int(sum(counts[t] for t in BEZIER_TYPES))
    if bezier:
        notes.append(f"{bezier:,} Bezier cells rendered as the linear cells of their control "
                     "net: the cell where it is straight, a bound of it where it curves")
    polyhedra = int(counts[42])  # VTK_POLYHEDRON
    if polyhedra:
        notes.append(f"{polyhedra:,} polyhedra rendered as tetrahedra (cones over their faces' "
                     "triangles from a vertex, or from the centre, a new point with the mean "
                     "value: exact, the field linear in each)")
    return "; ".join(notes) or None


def _check_cell_types(grid, source):
    """A one-line error at the first cell whose type id is no VTK cell type (a damaged file)."""
    import numpy as np

    ids = cell_types(grid)
    if ids.size == 0:
        return
    bad = [int(t) for t in np.unique(ids) if _dimension(t) < 0]
    if bad:
        c = int(np.argmax(np.isin(ids, bad)))
        raise CLIError(f"{source}: cell {c} has cell type {int(ids[c])}, which is no VTK cell "
                       "type: the grid is damaged")


def _dimension(cell_type):
    """A VTK cell type's dimension from its id (-1: no VTK cell type): VTK has no cell object
    for some types, so none is asked."""
    import meray

    return meray.vtkMERayVolumeMapper.GetCellTypeDimension(int(cell_type))


def _describe_cells(grid):
    summary = _cell_type_summary(grid)
    plural = {"tetra": "tetrahedra", "hexahedron": "hexahedra", "voxel": "voxels",
              "wedge": "wedges", "pyramid": "pyramids",
              "pentagonalprism": "pentagonal prisms", "hexagonalprism": "hexagonal prisms",
              "polyhedron": "polyhedra"}
    return ", ".join(f"{n:,} {plural.get(name, name + ' cells')}" for name, n in summary.items())


def _array_names(data):
    names = []
    for i in range(data.GetNumberOfArrays()):
        if data.GetArray(i) is not None:  # numeric arrays only
            names.append(data.GetArrayName(i) or f"#{i}")
    return names


def _choose_array(grid, name, association):
    """Returns (association, index, array, why)."""
    point, cell = grid.GetPointData(), grid.GetCellData()
    places = [("point", point), ("cell", cell)]
    if association:
        places = [p for p in places if p[0] == association]

    if name is not None:
        for assoc, data in places:
            for i in range(data.GetNumberOfArrays()):
                array = data.GetArray(i)
                if array is not None and data.GetArrayName(i) == name:
                    why = "chosen with --array"
                    if association is None and assoc == "point" and cell.GetArray(name):
                        why = "point data; a cell array has the same name, use --cell for it"
                    return assoc, i, array, why
        where = f"{association} data" if association else "point or cell data"
        available = "; ".join(
            f"{assoc} arrays: {', '.join(_array_names(data)) or 'none'}"
            for assoc, data in places
        )
        raise CLIError(f"array '{name}' not found in the {where} ({available})")

    for assoc, data in places:
        active = data.GetScalars()
        if active is not None:
            for i in range(data.GetNumberOfArrays()):
                if data.GetArray(i) is active:
                    return assoc, i, active, f"the active {assoc} scalars"
    for assoc, data in places:
        for i in range(data.GetNumberOfArrays()):
            if data.GetArray(i) is not None:
                return assoc, i, data.GetArray(i), f"the first numeric {assoc} array"
    if association is None and point.GetNumberOfArrays() == 0 and \
            cell.GetNumberOfArrays() == 0 and grid.GetNumberOfPoints() > 0:
        return "point", _add_points_z(grid), point.GetArray("Points_Z"), \
            "the grid has no arrays (a mesh without results): its points' z, as ParaView's Points_Z"
    where = f"{association} data" if association else "grid"
    raise CLIError(f"the {where} has no numeric array to render")


def _add_points_z(grid):
    """Adds the points' z coordinate as point array 'Points_Z'; returns its index."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    z = vtk_to_numpy(grid.GetPoints().GetData())[:, 2].astype(np.float64)
    array = numpy_to_vtk(np.ascontiguousarray(z), deep=1)
    array.SetName("Points_Z")
    return grid.GetPointData().AddArray(array)


def _setup_mapper(grid, args, assoc, index, array):
    import meray

    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    mapper.CountMissingRaysOn()
    if assoc == "point":
        mapper.SetScalarModeToUsePointFieldData()
    else:
        mapper.SetScalarModeToUseCellFieldData()
    name = array.GetName()
    if name:
        mapper.SelectScalarArray(name)
    else:
        mapper.SelectScalarArray(index)
    mapper.SetMode(MODES[args.mode])
    mapper.SetCellInterpolation(INTERPOLATIONS[args.interpolation])
    mapper.SetIntegrator(INTEGRATORS[args.integrator])
    mapper.SetNumberOfThreads(args.threads)
    set_walk(mapper, getattr(args, "walk", "auto"))  # meray info has no --walk
    mapper.SetCellOrder(CELL_ORDERS[getattr(args, "cell_order", "auto")])
    mapper.SetImageSampleDistance(args.sample_distance)
    return mapper


# What one pixel of `meray render` takes at least: the mapper's float RGBA, its NumPy copy
# (rows flipped) and the PNG's bytes (the compositing over the background takes more for a
# moment: a MemoryError there is one line too).
RENDER_BYTES_PER_PIXEL = 16 + 16 + 4


def _available_memory():
    """Bytes the kernel says a process can still have (MemAvailable), or None where unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _check_image_memory(width, height):
    """A one-line error before anything is read when the image alone cannot fit in memory."""
    need = RENDER_BYTES_PER_PIXEL * width * height
    available = _available_memory()
    if available is not None and need > available:
        gib = 1024.0 ** 3
        raise CLIError(
            f"a {width} x {height} image needs about {need / gib:.1f} GiB of memory "
            f"({RENDER_BYTES_PER_PIXEL} bytes a pixel: float RGBA, its copy, the PNG's bytes), "
            f"more than the {available / gib:.1f} GiB available: use a smaller --size")


def _transfer_property(args, grid, array, name, lo, hi, say):
    """The transfer function from the options and the array's range (or percentiles)."""
    from meray import transfer

    why = "--range" if args.range is not None else "the array's range"
    tf_lo, tf_hi = args.range if args.range is not None else (lo, hi)
    try:
        scale = transfer.choose_scale(args.scale, tf_lo, tf_hi)
    except ValueError as e:
        raise CLIError(str(e)) from None
    if args.range is None and args.ramp == "percentiles":
        found = transfer.percentile_range(array, positive=scale == "log")
        if found and found[1] > found[0]:
            (tf_lo, tf_hi), why = found, "its 2nd to 98th percentiles"
    if not tf_hi > tf_lo:
        # A constant field is a homogeneous medium: the ramp ends at its value, so that it
        # gets the full opacity (a ramp starting there would give it none: a blank image).
        tf_lo, tf_hi = tf_lo - max(1.0, abs(tf_lo) * 2.0 ** -20), tf_lo
        say(f"note:     array '{name}' is constant ({tf_hi:.6g}): rendered as a "
            f"homogeneous medium of opacity {args.opacity:g}; transfer function range "
            f"[{tf_lo:.6g}, {tf_hi:.6g}]")
    bounds = grid.GetBounds()
    diagonal = math.hypot(*(bounds[2 * i + 1] - bounds[2 * i] for i in range(3)))  # no overflow
    unit = args.unit_distance or (DEFAULT_UNIT_DISTANCE_FRACTION * diagonal or 1.0)
    if scale == "log" and not tf_lo > 0:
        scale = "linear"  # a constant field's widened range
    try:
        prop = transfer.field_property(tf_lo, tf_hi, scale, args.colormap, args.opacity, unit)
    except ValueError as e:
        raise CLIError(str(e)) from None
    spans = transfer.decades(tf_lo, tf_hi)
    scale_text = (f"log scale ({spans:.1f} decades)" if scale == "log" else "linear scale"
                  + (f" ({spans:.1f} decades)" if spans else ""))
    say(f"transfer: range [{tf_lo:.6g}, {tf_hi:.6g}] ({why}), {scale_text}, colour map "
        f"{args.colormap}, opacity 0 -> {args.opacity:g}, unit distance {unit:.4g}")

    return prop


def _camera(args, volume, width, height, say):
    """The camera of the first frame, and the render lines."""
    import meray

    # fit_camera fits the bounding sphere vertically; narrow images also need it to fit
    # horizontally.
    zoom = args.zoom * min(1.0, width / height)
    camera = meray.fit_camera(volume.GetBounds(), azimuth=args.azimuth,
                              elevation=args.elevation, zoom=zoom, parallel=args.parallel,
                              view_angle=args.view_angle)
    projection = "parallel" if args.parallel else f"perspective {args.view_angle:g} deg"
    threads = args.threads or (os.cpu_count() or 1)
    say(f"render:   {width} x {height} px, {projection}, azimuth {args.azimuth:g}, "
        f"elevation {args.elevation:g}, zoom {args.zoom:g}"
        + (f", sample distance {args.sample_distance:g} px" if args.sample_distance != 1 else ""))
    say(f"          {args.mode} mode, {args.integrator} integrator, {threads} thread"
        + ("s" if threads != 1 else "") + (" (all)" if args.threads == 0 else "")
        + f", {args.interpolation} interpolation in non-tetrahedral cells")

    return camera


def _render_frames(args, mapper, volume, camera, width, height, output, source, out):
    """Every frame's record (meray.frame_statistics) and the first frame's image; --orbit
    writes each frame as it comes."""
    import meray

    frames = []
    first_image = None
    rays = (int(width / args.sample_distance) or 1) * (int(height / args.sample_distance) or 1)
    count = args.orbit or args.frames
    progress = _RenderProgress(mapper, count, rays)
    for frame in range(count):
        if frame:
            camera.Azimuth(360.0 / args.orbit if args.orbit else FRAME_AZIMUTH_STEP)
        try:
            image = progress.render(frame, volume, camera, width, height)
        except meray.MERayError as e:
            raise CLIError(f"{source}: {e}") from None
        if first_image is None:
            first_image = image
        frames.append(meray.frame_statistics(mapper))
        if args.orbit:
            _write_image(output % frame, image, args.background)
            progress.bar.print(_orbit_frame_line(args, frame, frames[-1], output % frame),
                               file=out)
    progress.close()

    return frames, first_image


def _report_frames(args, frames, width, height, say):
    """The time, ray and walk lines of the frames' records."""
    f = frames[0]
    say(f"time:     first frame {f['seconds']['total']:.3f} s (preprocess {f['seconds']['preprocess']:.3f} s"
        + (" incl. topology" if f["rebuilt_topology"] else "")
        + f", setup {f['seconds']['setup']:.3f} s, rays {f['seconds']['rays']:.3f} s)")
    if len(frames) > 1:
        later = frames[1:]
        totals = [x["seconds"]["total"] for x in later]
        step = 360.0 / args.orbit if args.orbit else FRAME_AZIMUTH_STEP
        say(f"          later frames ({len(later)}, {step:g} deg azimuth "
            f"steps): mean {sum(totals) / len(totals):.3f} s, min {min(totals):.3f} s, "
            f"max {max(totals):.3f} s (preprocess mean "
            f"{sum(x['seconds']['preprocess'] for x in later) / len(later):.3f} s)")
    lost = sum(x["lost_rays"] for x in frames)
    missing = sum(max(0, x["missing_rays"]) for x in frames)
    pixels = (int(width / args.sample_distance) or 1) * (int(height / args.sample_distance) or 1)
    say(f"rays:     {f['rays']:,} of {pixels:,} pixels hit the mesh, "
        f"{f['steps']:,} cell steps, {f['predicates']:,} side tests "
        f"({f['exact_predicates']:,} exact)")
    say(f"          lost rays: {lost}, missing rays: {missing}"
        + (" (all frames)" if len(frames) > 1 else ""))
    last = frames[-1]
    if last["walk"] in VECTOR_LANES:
        share = 100 * last["vector_steps"] / last["steps"] if last["steps"] else 0.0
        integrated = 100 * last["vector_integrations"]["lanes"] / last["steps"] if last["steps"] else 0.0
        say(f"walk:     {last['walk']} ({VECTOR_LANES[last['walk']]} rays per lane block; "
            f"{share:.1f} % of cell steps in lanes, "
            f"{last['vector_exact_steps']:,} exact steps, {integrated:.1f} % integrated "
            "in lanes)")
    else:
        say("walk:     scalar" + (f" ({last['scalar_walk_reason']})"
                              if last["scalar_walk_reason"] else ""))
    spread = f" (consecutive cells {last['cell_spread']:.1f} edges apart)" if last["cell_spread"] else ""
    say("cells:    " + ("reordered along a space-filling curve" if last["cells_reordered"]
                        else "in the input's order") + spread)



def _report_memory(mapper, grid, say):
    """What the mapper holds beyond the input grid, part by part, and the process's peak."""
    import meray

    cells = grid.GetNumberOfCells()
    stats = meray.frame_statistics(mapper)
    held = stats["bytes"]
    say(f"memory:   auxiliary {_fmt_bytes(held['auxiliary'])} = "
        f"{held['auxiliary'] / cells:.1f} bytes/cell (beyond the input grid)")
    extras = {
        "face_cache": f", {stats['cached_faces']:,} faces",
        "entry_lists": ", peak of the last frame",
        "preint_table": (f", {mapper.GetPreIntegrationTableSize()}^2, fixed size"
                         if held["preintegration_table"] else ""),
    }
    for key, label, name in MEMORY_PARTS:
        if key == "visibility":
            continue  # in the auxiliary total; only empty-space skipping holds any
        say(f"          {label + ':':13s}{_fmt_bytes(held[name]):>11s}  "
            f"{held[name] / cells:6.1f} B/cell{extras.get(key, '')}")
    say(f"          topology build peak {_fmt_bytes(held['peak_topology'])}")
    # ru_maxrss is in KiB on Linux.
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    say(f"          peak RSS {_fmt_bytes(peak)} (whole process)")



def run_render(args, out=sys.stdout):
    import meray

    width, height = args.size
    width = args.width or width
    height = args.height or height
    if args.range is not None and not args.range[0] < args.range[1]:
        raise UsageError(f"--range {args.range[0]:g} {args.range[1]:g}: LO must be less than HI")
    _check_image_memory(width, height)

    output = _check_output(args)

    def say(text=""):
        print(text, file=out, flush=True)

    with _VTKMessages() as vtk_messages:
        t0 = time.perf_counter()
        grid, source = _load(args, vtk_messages)
        grid, split = _check_cells(grid, source, args.tetrahedralize)
        load_seconds = time.perf_counter() - t0
        assoc, index, array, why = _choose_array(grid, args.array, args.association)

        name = array.GetName() or f"#{index}"
        comps = array.GetNumberOfComponents()
        lo, hi = array.GetRange(0)
        say(f"input:    {source}" + (" (tetrahedralised with --tetrahedralize)" if split else ""))
        say(f"          {grid.GetNumberOfPoints():,} points, {_describe_cells(grid)}, "
            f"{_fmt_bytes(_grid_bytes(grid))} in VTK arrays, "
            f"read in {load_seconds:.2f} s")
        for note in getattr(args, "read_notes", []) + [_subdivision_note(grid)]:
            if note:
                say(f"note:     {note}")
        say(f"array:    {name} ({assoc} data, {why}), range [{lo:.6g}, {hi:.6g}]"
            + (f", component 0 of {comps}" if comps > 1 else ""))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise CLIError(f"{source}: array '{name}' holds NaN or infinite values")

        prop = _transfer_property(args, grid, array, name, lo, hi, say)
        mapper = _setup_mapper(grid, args, assoc, index, array)
        volume = meray.make_volume(mapper, prop)
        camera = _camera(args, volume, width, height, say)
        frames, first_image = _render_frames(args, mapper, volume, camera, width, height, output,
                                             source, out)
        _report_frames(args, frames, width, height, say)
        _report_memory(mapper, grid, say)
        if args.orbit:
            say(f"wrote:    {args.orbit} frames {output} ({width} x {height})")
        else:
            _write_image(output, first_image, args.background)
            say(f"wrote:    {output} ({width} x {height})")

        # The mapper's "rendering component 0" warning is already in the array line.
        warnings = [m for m in vtk_messages.messages() if "rendering component 0" not in m]
    for w in warnings:
        print(f"meray render: VTK: {w}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------
# info
# ---------------------------------------------------------------------------

TABLE3 = (("vertices", "vertices"), ("boundary_vertices", "boundary vertices"),
          ("faces", "faces"), ("boundary_faces", "boundary faces"), ("cells", "cells"))
# (JSON key, text heading, mapper getter) of each structure the memory table lists.
# The structures meray info's memory table lists: its JSON key, its heading, and its name in
# the frame's record (meray.frame_statistics(mapper)["bytes"]).
MEMORY_PARTS = (
    ("neighbours", "neighbours", "neighbors"),
    ("view_points", "view points", "view_points"),
    ("face_cache", "face cache", "face_cache"),
    ("entry_lists", "entry lists", "entry_lists"),
    ("copies", "copies", "copied_arrays"),
    ("preint_table", "preint table", "preintegration_table"),
    ("visibility", "visibility", "visibility"),
)


def _array_report(grid):
    arrays = []
    for assoc, data in (("point", grid.GetPointData()), ("cell", grid.GetCellData())):
        for i in range(data.GetNumberOfArrays()):
            array = data.GetArray(i)
            if array is None:  # not numeric
                continue
            lo, hi = array.GetRange(0)
            arrays.append({"name": data.GetArrayName(i) or f"#{i}", "association": assoc,
                           "components": array.GetNumberOfComponents(),
                           "active": array is data.GetScalars(),
                           # JSON has no NaN or infinity
                           "range": [v if math.isfinite(v) else None for v in (lo, hi)]})
    return arrays


def _info_settings(args, mode):
    """The mapper settings of `meray render`'s defaults, in `mode`."""
    return argparse.Namespace(mode=mode, interpolation="faces", integrator="preint",
                              threads=args.threads, sample_distance=1.0)


def _measure_memory(grid, assoc, index, array, args):
    """One frame per mode and size, each with a new mapper (as the thesis measured each image
    size in its own run): the auxiliary bytes and what each structure holds."""
    import meray

    lo, hi = array.GetRange(0)
    bounds = grid.GetBounds()
    diagonal = math.hypot(*(bounds[2 * i + 1] - bounds[2 * i] for i in range(3)))
    prop = meray.default_property((lo, hi), opacity=DEFAULT_OPACITY,
                                  unit_distance=DEFAULT_UNIT_DISTANCE_FRACTION * diagonal or 1.0)
    rows = []
    for mode in ("ME", "EME"):
        for size in args.sizes:
            mapper = _setup_mapper(grid, _info_settings(args, mode), assoc, index, array)
            volume = meray.make_volume(mapper, prop)
            camera = meray.fit_camera(volume.GetBounds(), azimuth=DEFAULT_AZIMUTH,
                                      elevation=DEFAULT_ELEVATION, zoom=DEFAULT_ZOOM,
                                      view_angle=DEFAULT_VIEW_ANGLE)
            try:
                meray.render_array(mapper, volume, camera, size, size)
            except meray.MERayError as e:
                raise CLIError(f"{mode} at {size}x{size}: {e}") from None
            stats = meray.frame_statistics(mapper)
            held = stats["bytes"]
            row = {"mode": mode, "size": size, "auxiliary": held["auxiliary"]}
            for key, _, name in MEMORY_PARTS:
                row[key] = held[name]
            row["cached_faces"] = stats["cached_faces"]
            row["topology_peak"] = held["peak_topology"]
            rows.append(row)
    return rows


def _info_report(args, vtk_messages):
    grid, source = _load(args, vtk_messages)
    grid, split = _check_cells(grid, source, args.tetrahedralize)
    assoc, index, array, why = _choose_array(grid, args.array, args.association)
    lo, hi = array.GetRange(0)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise CLIError(f"{source}: array '{array.GetName()}' holds NaN or infinite values")
    mapper = _setup_mapper(grid, _info_settings(args, "EME"), assoc, index, array)
    counts = [0] * 5
    if not mapper.ComputeMeshStatistics(counts):
        raise CLIError(f"{source}: {mapper.GetLastErrorMessage() or 'cannot build the topology'}")
    memory = _measure_memory(grid, assoc, index, array, args)
    return {
        "input": source + (" (tetrahedralised with --tetrahedralize)" if split else ""),
        "table3": {key: int(n) for (key, _), n in zip(TABLE3, counts)},
        "cell_types": _cell_type_summary(grid),
        "subdivision": _subdivision_note(grid),
        "read_notes": getattr(args, "read_notes", []),
        "arrays": _array_report(grid),
        "grid_bytes": _grid_bytes(grid),
        "memory_array": {"name": array.GetName() or f"#{index}", "association": assoc},
        "memory": memory,
    }


def _grid_bytes(grid):
    """Bytes of a grid's arrays: points, cells, cell types, polyhedron faces, point and cell
    data. Not GetActualMemorySize(): VTK 9.1 counts the cell links a reader leaves built
    (vtkStaticCellLinks) in bytes where the rest is in KiB, 1024 times too much."""
    arrays = [grid.GetPoints().GetData() if grid.GetPoints() else None]
    cells = grid.GetCells()
    if cells is not None:
        arrays += [cells.GetConnectivityArray(), cells.GetOffsetsArray()]
    from .vtkcompat import cell_types_array

    arrays.append(cell_types_array(grid))
    if hasattr(grid, "GetPolyhedronFaces"):  # VTK >= 9.4
        for faces in (grid.GetPolyhedronFaces(), grid.GetPolyhedronFaceLocations()):
            if faces is not None:
                arrays += [faces.GetConnectivityArray(), faces.GetOffsetsArray()]
    else:
        arrays += [grid.GetFaces(), grid.GetFaceLocations()]
    kib = sum(a.GetActualMemorySize() for a in arrays if a is not None)
    kib += grid.GetPointData().GetActualMemorySize() + grid.GetCellData().GetActualMemorySize()
    return kib * 1024


def _mib(n):
    return f"{n / 2**20:.2f}"


def _print_info(report, say):
    say(f"input:    {report['input']}")
    say("mesh:     the thesis' Table 3 columns (each face once: a triangle, or a cell's "
        "quadrilateral or polygon)")
    for key, label in TABLE3:
        say(f"          {label + ':':19s}{report['table3'][key]:>12,}")
    say("cells:    " + ", ".join(f"{name} {n:,}" for name, n in report["cell_types"].items()))
    for note in report.get("read_notes", []) + [report.get("subdivision")]:
        if note:
            say(f"note:     {note}")
    for i, a in enumerate(report["arrays"]):
        extra = ", active" if a["active"] else ""
        if a["components"] > 1:
            extra += f", {a['components']} components, range of component 0"
        say(("arrays:   " if i == 0 else "          ")
            + f"{a['name']} ({a['association']}{extra}): ["
            + ", ".join("non-finite" if v is None else f"{v:.6g}" for v in a["range"]) + "]")
    if not report["arrays"]:
        say("arrays:   none")
    m = report["memory_array"]
    say(f"memory:   MiB beyond the input grid ({_mib(report['grid_bytes'])} MiB in VTK arrays), "
        f"measured with one frame per size")
    say(f"          (the thesis' Tables 4 and 5; array {m['name']}, default camera and transfer "
        "function)")
    headings = ["auxiliary"] + [label for _, label, _ in MEMORY_PARTS]
    say(f"          {'mode':4s} {'size':>9s} " + " ".join(f"{h:>12s}" for h in headings))
    for row in report["memory"]:
        size = f"{row['size']}x{row['size']}"
        values = [row["auxiliary"]] + [row[key] for key, _, _ in MEMORY_PARTS]
        say(f"          {row['mode']:4s} {size:>9s} " + " ".join(f"{_mib(v):>12s}" for v in values))


def run_info(args, out=sys.stdout):
    import json

    with _VTKMessages() as vtk_messages:
        report = _info_report(args, vtk_messages)
        warnings = [m for m in vtk_messages.messages() if "rendering component 0" not in m]
    if args.json:
        print(json.dumps(report, indent=2), file=out, flush=True)
    else:
        _print_info(report, lambda text="": print(text, file=out, flush=True))
    for w in warnings:
        print(f"meray info: VTK: {w}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------
# main
# ---------------------------------------------------------------------------


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["bench"]:
        # The benchmark parses its own options (and re-runs itself under xvfb-run if needed).
        from meray import bench

        try:
            return bench.main(argv[1:])
        except KeyboardInterrupt:
            print("meray bench: interrupted", file=sys.stderr)
            return 130
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "handler", None) is None:
        parser.exit(2, "meray: error: missing command, e.g. 'meray render' (see meray --help)\n")
    try:
        return args.handler(args)
    except CLIError as e:
        print(f"meray {args.command}: error: {e}", file=sys.stderr)
        return e.status
    except KeyboardInterrupt:
        print(f"meray {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1
    except Exception as e:  # expected failure types; anything else is a bug and shows a traceback
        import meray

        if isinstance(e, (meray.MERayError, ValueError, OSError)):
            print(f"meray {args.command}: error: {e}", file=sys.stderr)
            return 1
        if isinstance(e, MemoryError):  # NumPy's copies of an image that just fitted
            print(f"meray {args.command}: error: out of memory: use a smaller --size",
                  file=sys.stderr)
            return 1
        raise


if __name__ == "__main__":
    sys.exit(main())
