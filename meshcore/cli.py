"""The ``leppmesh`` command.

::

    leppmesh                                  open the app
    leppmesh gui [--example NAME] [--open FILE] [--steps N] [--screenshot FILE.png]
                 [--layers KEY,-KEY] [--view X0,Y0,X1,Y1] [--hover X,Y]
    leppmesh gui --record FILE.gif|.png|.mp4 --steps A:B [--size WxH] [--fps N]
                 [--every K] [--example NAME] [--open FILE] [--layers ...] [--view ...]
    leppmesh mesh INPUT -o OUTPUT [--min-angle DEG] [--max-area A] [--max-points N]
                  [--stats FILE.json] [--edges FILE.csv] [--quiet] [--debug]

``mesh`` also writes the Voronoi control volume of every vertex as point data
(``control_volume``, and ``control_volume_region_<id>`` per region), and with ``--edges``
the edge table of the box method (:mod:`meshcore.control_volumes`).

Exit codes: 0 success; 1 internal error (a bug: the message says so, ``--debug`` shows the
traceback); 2 bad input or bad usage (one line ``leppmesh: <file>:<line>: <problem>`` on
stderr, and no output file: an existing one is left as it was); 3 the point cap
(``--max-points``) stopped the refinement: the mesh reached so far is written, and the message
says so; 130 interrupted.

Only :func:`main` returns exit codes; nothing here calls ``sys.exit``. Start-up is kept cheap:
numpy, meshio and the compiled kernels load only once a command needs them.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
import warnings

from . import options

PROGRAM = "leppmesh"


class _Parser(argparse.ArgumentParser):
    """argparse without its ``sys.exit``: usage errors come back as exit code 2 from main()."""

    def error(self, message):
        self.print_usage(sys.stderr)
        raise _UsageError(message)

    def exit(self, status=0, message=None):
        if message:
            sys.stderr.write(message)
        raise _Exit(status)


class _UsageError(Exception):
    pass


class _Exit(Exception):
    def __init__(self, status: int):
        self.status = status


def build_parser() -> argparse.ArgumentParser:
    from .io.formats import names_sentence

    parser = _Parser(
        prog=PROGRAM,
        description="Quality nonobtuse-boundary Delaunay meshes for control-volume solvers.",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    gui = commands.add_parser("gui", help="open the app (the default with no command)")
    gui.add_argument("--example", metavar="NAME", help="open a bundled example geometry")
    gui.add_argument("--open", metavar="FILE", help="open a geometry file")
    gui.add_argument("--steps", metavar="N|A:B", type=_steps,
                     help="run N refinement steps; with --record, record steps A to B (B a "
                     "step number, 'phase': the end of the phase, or 'end')")
    gui.add_argument("--screenshot", metavar="FILE.png",
                     help="save a screenshot of the window and quit")
    gui.add_argument("--record", metavar="FILE",
                     help="record the steps (--steps A:B) as an animation (.gif, .png: "
                     "animated PNG, .mp4 with an encoder installed) and quit")
    gui.add_argument("--size", metavar="WxH", default="640x480",
                     help="frame size of the recording, in pixels (default 640x480)")
    gui.add_argument("--fps", metavar="N", type=float, default=10.0,
                     help="frames per second of the recording (default 10)")
    gui.add_argument("--every", metavar="K", type=_count, default=1,
                     help="steps per frame of the recording (default 1)")
    gui.add_argument("--layers", metavar="KEY,-KEY",
                     help="layers to switch on, or off with a leading minus (cv-all,cv-cursor)")
    gui.add_argument("--view", metavar="X0,Y0,X1,Y1", help="the area to show")
    gui.add_argument("--hover", metavar="X,Y", help="where the cursor is (for the layers that "
                     "follow it)")

    mesh = commands.add_parser("mesh", help="mesh a geometry file",
                               description=f"Mesh INPUT ({names_sentence('read_geometry')}) "
                               f"into OUTPUT ({names_sentence('write_mesh')}; the extension "
                               "decides).")
    mesh.add_argument("input", metavar="INPUT")
    mesh.add_argument("-o", "--output", metavar="OUTPUT", required=True)
    mesh.add_argument("--min-angle", metavar="DEG", type=_number,
                      default=options.DEFAULT_MIN_ANGLE,
                      help="smallest angle to reach, in degrees (default "
                      f"{options.DEFAULT_MIN_ANGLE:g}; 0: the plain constrained Delaunay "
                      "triangulation)")
    mesh.add_argument("--max-area", metavar="A", type=_number, help="largest triangle area")
    mesh.add_argument("--max-points", metavar="N", type=_count,
                      help="stop with an error rather than exceed N points")
    mesh.add_argument("--snap", metavar="TOL", type=_number,
                      help="snapping tolerance, relative to the bounding box diagonal "
                      f"(default {options.SNAP_DEFAULT:g}; 0: take the input exactly): closer "
                      "vertices merge, a "
                      "vertex closer to a segment splits it, a crossing closer to a vertex "
                      "is that vertex, and no edge shorter than it is made")
    # Checked by options.check_variant (in _mesh), so a bad value gets the one-line
    # message the API gives, not argparse's usage.
    mesh.add_argument("--variant", metavar="|".join(options.VARIANTS),
                      default=options.DEFAULT_VARIANT,
                      help="the algorithm: ours (improved, the default: Lepp-centroid, "
                      "off-centres for the worst triangles, taken worst first, and the inserted "
                      "vertices not needed removed at the end) or the paper's as "
                      "written (paper: terminal-edge midpoints, Figure 9's boundary rule, "
                      "section 5's constructions at midpoints, no Lepp refinement during "
                      "the postprocess)")
    mesh.add_argument("--lepp-point", choices=options.LEPP_POINTS,
                      help="point inserted for an interior terminal pair: the terminal "
                      "quadrilateral's centroid (default) or the terminal edge's midpoint, "
                      "as in the paper (and the paper variant)")
    mesh.add_argument("--no-nonobtuse", action="store_true",
                      help="stop after the Lepp stage: skip the postprocess that removes "
                      "obtuse angles opposite boundary and interface edges")
    mesh.add_argument("--no-coarsen", action="store_true",
                      help="keep every inserted vertex: skip our variant's last step, which "
                      "removes the inserted vertices the mesh does not need (each removal "
                      "keeping the angles, the nonobtuse boundary and the Delaunay property)")
    mesh.add_argument("--stop-after", metavar="N", type=_count,
                      help="stop the refinement after N inserted points and write the mesh "
                      "as it stands then")
    mesh.add_argument("--trace", metavar="FILE.jsonl",
                      help="write one JSON line per inserted point (step, phase, case, x, y, "
                      "target, lepp, ...)")
    mesh.add_argument("--stats", metavar="FILE.json",
                      help="write the quality statistics of each stage to FILE.json")
    mesh.add_argument("--edges", metavar="FILE.csv",
                      help="write the box-method edge table to FILE.csv: columns i,j,length,"
                      "voronoi_face,region, one row per edge and region it borders (an "
                      "interface edge has two rows) with that region's part of the edge's "
                      "Voronoi face; i < j are 0-based vertex numbers in OUTPUT's order")
    mesh.add_argument("--msh-version", choices=("2.2", "4.1"), default="2.2",
                      help="the Gmsh format of a .msh OUTPUT (default 2.2, which DEVSIM and "
                      "FiPy read; 4.1 is Gmsh's current one)")
    mesh.add_argument("--msh-binary", action="store_true",
                      help="write a .msh OUTPUT in Gmsh's binary form (default: ASCII)")
    mesh.add_argument("--msh-data", action="store_true",
                      help="add the vertex markers and control volumes to a .msh OUTPUT as "
                      "$NodeData views (which DEVSIM's reader refuses)")
    mesh.add_argument("--strict", action="store_true",
                      help="take the input exactly as given: refuse, in a drawing (.dxf, "
                      ".svg), loops that cross or overlap, gaps, zero-length and outside "
                      "lines, and in a .poly or .json, zero-length segments, instead of "
                      "healing or dropping them")
    mesh.add_argument("-q", "--quiet", action="store_true",
                      help="no warnings, progress or table")
    mesh.add_argument("--debug", action="store_true",
                      help="show tracebacks of errors, and why the kernels run slower than "
                      "they could (numba's JIT or a compile instead of the ahead-of-time module)")
    return parser


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative: {text!r}")
    return value


def _steps(text: str) -> int | str:
    """``--steps``: a count N, or a range A:B (read by the app's recorder)."""
    return text if ":" in text else _count(text)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv or ["gui"])
    except _UsageError as error:
        sys.stderr.write(f"{PROGRAM}: error: {error}\n")
        return 2
    except _Exit as done:  # --help
        return done.status
    try:
        if args.command in (None, "gui"):
            return _gui(args)
        return _run_mesh(args)
    except KeyboardInterrupt:
        sys.stderr.write(f"\n{PROGRAM}: interrupted\n")
        return 130


def _gui(args) -> int:
    try:
        from app.main import run_gui
    except ImportError as error:
        print(f"{PROGRAM}: the app is not available ({error}); "
              f"use '{PROGRAM} mesh INPUT -o OUTPUT' for the command line")
        return 0
    return int(run_gui(args) or 0)


def _run_mesh(args) -> int:
    from .errors import InputError

    try:
        return _mesh(args)
    except InputError as error:
        _report(args, str(error))
        return 2
    except OSError as error:
        # The system refused something (no permission, disk full): the user's to fix.
        where = f"{error.filename}: " if error.filename else ""
        _report(args, f"{where}{error.strerror or error}")
        return 2
    except Exception as error:  # a bug (MeshingError included): say so, briefly
        short = str(error).strip().splitlines()[0] if str(error).strip() else ""
        _report(args, f"internal error: {type(error).__name__}" + (f": {short}" if short else "")
                + ("" if args.debug else " (run again with --debug for the traceback)"))
        return 1


def _report(args, message: str) -> None:
    if args.debug:
        import traceback

        traceback.print_exc(file=sys.stderr)
    sys.stderr.write(f"{PROGRAM}: {message}\n")


def _mesh(args) -> int:
    """``leppmesh mesh``: read, mesh, write; returns the exit code (3: stopped at the cap)."""
    from . import _compile

    # Where numba must compile kernels (no AOT module, a cold cache), it says so on stderr;
    # with --debug, also why this process runs slower than it could (one line per cause).
    _compile.set_compile_notice(None if args.quiet else sys.stderr)
    _compile.set_debug(sys.stderr if args.debug else None)
    options.variant_lepp_point(args.variant, args.lepp_point)
    _check_output_paths(args)
    seconds = {}
    started = time.perf_counter()
    geometry = _read_input(args)
    seconds["read"] = time.perf_counter() - started
    started = time.perf_counter()
    trace = _Trace(args.trace) if args.trace is not None else None
    result, stopped = _run_mesher(args, geometry, trace)
    seconds["mesh"] = time.perf_counter() - started
    mesh = result.mesh
    if not args.quiet:
        for repair in mesh.repairs:
            sys.stderr.write(f"warning: {repair.message}\n")
    started = time.perf_counter()
    boxes, point_data = _control_volume_data(args, mesh)
    seconds["control_volumes"] = time.perf_counter() - started
    started = time.perf_counter()
    _write_outputs(args, mesh, geometry, boxes, point_data)
    seconds["write"] = time.perf_counter() - started
    if trace is not None:
        trace.save()
    if stopped is not None:
        sys.stderr.write(f"{PROGRAM}: {stopped}; the mesh so far ({mesh.n_vertices} "
                         f"vertices) was written to {args.output}\n")
        return 3
    if args.stats is not None:
        _write_statistics(args, result, seconds)
    if not args.quiet:
        from .quality import format_table

        print(format_table(result.stages))
        if result.inserted:
            print("inserted: " + ", ".join(f"{k} {v}" for k, v in result.inserted.items()
                                           if v))
        if result.removed:
            print(f"removed: {result.removed} (the coarsening: inserted vertices not needed)")
    return 0


def _check_output_paths(args) -> None:
    """Refuse a bad output name before spending time on meshing."""
    from . import io
    from .errors import InputError

    io.mesh_format(args.output)
    for path, extension, what in ((args.stats, ".json", "the statistics file"),
                                  (args.trace, ".jsonl", "the trace file"),
                                  (args.edges, ".csv", "the edge table")):
        if path is not None and os.path.splitext(path)[1].lower() != extension:
            raise InputError(f"{what} must end in {extension}", path)
    for path in (args.output, args.stats, args.trace, args.edges):
        if path is not None:
            directory = os.path.dirname(os.path.abspath(path))
            if not os.path.isdir(directory):
                raise InputError(f"cannot write here: the directory {directory} does not exist",
                                 path)


def _read_input(args):
    """The input geometry; each repair the reader made is a warning line on stderr, and its
    names are checked against the output format (a bad one stops the run before meshing)."""
    from . import io
    from .errors import RepairWarning
    from .io.names import check_geometry_names

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RepairWarning)
        geometry = io.read_geometry(args.input, strict=args.strict)
    if not args.quiet:
        for warning in caught:
            if issubclass(warning.category, RepairWarning):
                sys.stderr.write(f"warning: {warning.message}\n")
    for warning in caught:
        if not issubclass(warning.category, RepairWarning):
            warnings.showwarning(warning.message, warning.category, warning.filename,
                                 warning.lineno)
    check_geometry_names(geometry, args.output)
    return geometry


def _run_mesher(args, geometry, trace):
    """Mesh ``geometry`` with the options given (each step recorded into ``trace``, if
    any); returns ``(result, stopped)``: at the point
    cap, what was reached and the PointLimitError (to write it, say so, and exit 3)."""
    from .api import MeshResult, mesh_geometry
    from .errors import PointLimitError

    progress = _Progress(enabled=not args.quiet)
    try:
        result = mesh_geometry(geometry, min_angle=args.min_angle, max_area=args.max_area,
                               max_points=args.max_points, progress=progress,
                               stop_after=args.stop_after, trace=trace,
                               lepp_point=args.lepp_point, variant=args.variant,
                               nonobtuse=not args.no_nonobtuse,
                               coarsen=not args.no_coarsen,
                               # Statistics only for the table printed or the file asked for.
                               stats=not args.quiet or args.stats is not None,
                               expected=args.stats is not None,
                               snap=options.SNAP_DEFAULT if args.snap is None else args.snap)
        stopped = None
    except PointLimitError as error:
        result, stopped = MeshResult(mesh=error.mesh), error
    finally:
        progress.done()
    return result, stopped


def _control_volume_data(args, mesh):
    """The control volumes, and the point data written with the mesh: each vertex's volume,
    in all and per region. Warns of negative Voronoi faces. The faces themselves are kept
    only for the edge table (``--edges``): without it, the boxes alone, in one pass."""
    from .control_volumes import box_volumes, control_volumes

    if args.edges is not None:
        boxes = control_volumes(mesh)
        negative, n_edges = int(boxes.negative_face_mask().sum()), len(boxes.edges)
    else:
        boxes = box_volumes(mesh)
        negative, n_edges = boxes.n_negative_faces, boxes.n_edges
    if negative and not args.quiet:
        sys.stderr.write(f"warning: {negative} of {n_edges} edges have a negative "
                         "Voronoi face (obtuse angles opposite boundary or interface edges); "
                         "the control volumes are written signed\n")
    point_data = {"control_volume": boxes.volume}
    for column, region_id in enumerate(boxes.region_ids.tolist()):
        point_data[f"control_volume_region_{region_id}"] = boxes.volume_by_region[:, column]
    return boxes, point_data


def _write_outputs(args, mesh, geometry, boxes, point_data) -> None:
    """Write the mesh and, when asked for, the edge table: each under a temporary name,
    renamed into place only once both are written."""
    from . import io
    from .errors import InputError

    with contextlib.ExitStack() as pending:
        if args.edges is not None:
            from .io._atomic import atomic_paths

            (edges_temporary,) = pending.enter_context(atomic_paths(args.edges))
            try:
                _write_edge_table(boxes, edges_temporary)
            except OSError as error:
                raise InputError(f"cannot write the edge table: {error.strerror or error}",
                                 args.edges) from None
        try:
            io.write_mesh(mesh, args.output, geometry=geometry, point_data=point_data,
                          msh_version=args.msh_version, msh_binary=args.msh_binary,
                          msh_data=args.msh_data)
        except OSError as error:
            # Reported under the name the user gave, not that of the temporary file.
            raise InputError(f"cannot write the mesh: {error.strerror or error}",
                             args.output) from None


def _write_statistics(args, result, seconds) -> None:
    """The --stats JSON: the stage rows, the points inserted per case (with what the paper's
    Table 5 expects for this mesh) and the seconds per stage."""
    from .errors import InputError
    from .io.project_json import write_stats

    inserted = dict(result.inserted)
    if result.expected:
        inserted["expected"] = result.expected
    stats = {"stages": result.stages, "inserted": inserted, "removed": result.removed,
             "seconds": {**result.seconds, **seconds}}
    try:
        write_stats(stats, args.stats)
    except OSError as error:
        raise InputError(f"cannot write the statistics: {error.strerror or error}",
                         args.stats) from None


def _write_edge_table(boxes, path: str) -> None:
    """The --edges CSV: a header, then one row per (edge, region it borders)."""
    edges, length, face, region = boxes.edge_rows()
    # "+ 0.0" turns the -0.0 of an exact right angle into 0.0; repr keeps every digit.
    rows = zip(edges[:, 0].tolist(), edges[:, 1].tolist(), length.tolist(),
               (face + 0.0).tolist(), region.tolist(), strict=True)
    with open(path, "w", encoding="utf-8", newline="\n") as handle:
        handle.write("i,j,length,voronoi_face,region\n")
        handle.writelines(f"{i},{j},{size!r},{part!r},{region_id}\n"
                          for i, j, size, part, region_id in rows)


class _Trace:
    """Collects one JSON line per insertion; written whole (atomically) at the end."""

    def __init__(self, path: str):
        self.path = path
        self.lines: list[str] = []

    def __call__(self, record: dict) -> None:
        import json

        target = record["target_coordinates"]
        # The coarsening's step inserts no point: its coordinates are null.
        x, y = record["point"] or (None, None)
        line = {"step": record["step"], "phase": record["phase"], "case": record["case"],
                "x": x, "y": y, "target": target,
                "lepp": len(record["lepp"]), "where": record["where"],
                "flips": record["flips"]}
        self.lines.append(json.dumps(line))

    def save(self) -> None:
        from .io._atomic import atomic_paths

        with atomic_paths(self.path) as (temporary,):
            with open(temporary, "w", encoding="utf-8", newline="\n") as handle:
                handle.writelines(line + "\n" for line in self.lines)


class _Progress:
    """triangulate's progress callback: quiet for the first second, then a few lines a second.

    On a terminal the line is redrawn in place (``\\r``); otherwise each update is its own line.
    """

    DELAY = 1.0
    INTERVAL = 0.25

    def __init__(self, enabled: bool, stream=None):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.started = time.perf_counter()
        self.last = None
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.width = 0

    def __call__(self, fraction: float, message: str = "") -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.started < self.DELAY or (self.last is not None
                                              and now - self.last < self.INTERVAL):
            return
        self.last = now
        percent = f"{100 * max(0.0, min(1.0, fraction)):.0f}%"
        text = " ".join(part for part in (f"{PROGRAM}:", message, percent) if part)
        if self.tty:
            self.stream.write("\r" + text.ljust(self.width))
            self.width = len(text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def done(self) -> None:
        if self.tty and self.width:
            self.stream.write("\r" + " " * self.width + "\r")
            self.stream.flush()
            self.width = 0
