"""Command line: keyframe files -> shape manifold -> a path through its domain -> frames.

    python3 -m shape_manifold KEYFRAMES... --through A B C --frames 60 -o out/

KEYFRAMES are mesh files (.obj, .off, .ply) with one shared connectivity, or one folder holding them.
The path goes through 2D domain points (--path "x,y" ...), blending whatever keyframes the manifold
gives there, or through named keyframes in order (--through, names are the file names without
extension), where each in-between blends only the two keys around it and their neighbours in the
order. Writes the frames (OBJ files or one .npz) and a PNG of the domain with the labelled keyframes,
the path and its samples.
"""

import argparse
import collections
import contextlib
import importlib
import os
import pathlib
import re
import shutil
import signal
import sys
import tempfile
import threading
import time

import numpy as np

try:
    import fcntl   # POSIX: lets a run lock its output folder
except ImportError:
    fcntl = None

from .mesh_files import ObjFrames, keyframe_files, read_keyframes, texture_coordinates, topology_notes

LAYOUTS = {"lle": "LLE", "isomap": "Isomap", "ltsa": "LTSA", "sequence": "Sequence"}
SPACINGS = {"parameter": "Parameter", "arc-length": "ArcLength", "shape": "ShapeChange"}
MAX_FRAMES = 1_000_000
DEFAULT_STEPS = 5
# A domain point whose x is negative ("-0.5,0.3") or a negative number ("-1e1", a key frame), which argparse
# would take for an option.
NEGATIVE_POINT = re.compile(r"-[0-9.].*,.*|-(\d|\.\d)[\d.eE+-]*")


class OneLineParser(argparse.ArgumentParser):
    """Reports every usage error as one line, `shape_manifold: error: ...`, with exit code 2."""

    def error(self, message):
        self.exit(2, f"shape_manifold: error: {message}\n")


def parse_arguments(argv):
    parser = OneLineParser(prog="python3 -m shape_manifold", description=__doc__,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("keyframes", nargs="+", type=pathlib.Path, help="keyframe mesh files, or one folder of them")
    parser.add_argument("-o", "--out", type=pathlib.Path, required=True, help="folder for the frames and the PNG")
    parser.add_argument("--force", action="store_true",
                        help="replace the frames of an earlier run in OUT (without it such a folder is refused)")
    route = parser.add_mutually_exclusive_group(required=True)
    route.add_argument("--path", nargs="+", action="extend", metavar="X,Y", type=domain_point,
                       help="2D domain points to pass through (--path=X,Y may repeat)")
    route.add_argument("--through", nargs="+", metavar="NAME",
                       help="keyframe names to pass through, in order (a name twice in a row holds that key for a segment)")
    parser.add_argument("--closed", action="store_true", help="closed (periodic) path, for cycles such as walks")
    count = parser.add_mutually_exclusive_group()
    count.add_argument("--frames", type=positive_int, default=60, help="frames along the whole path (default 60)")
    count.add_argument("--frames-per-segment", type=positive_int,
                       help="frames per path segment; every path point is then exactly a frame")
    count.add_argument("--key-frames", nargs="+", type=float, metavar="FRAME",
                       help="the frame of each --through key, in order (with --closed one more: the frame the cycle "
                            "is back at its first key); a frame is made at every whole frame from the first, the "
                            "motion timed by them, each key on its own frame")
    parser.add_argument("--spacing", choices=list(SPACINGS), default="parameter",
                        help="frames in equal steps of the path parameter (default: each segment between two keys or "
                             "points gets the same number), of the drawn path's arc length, or of shape change "
                             "(equal keyframe gaps give even motion)")
    parser.add_argument("--even-speed", action=argparse.BooleanOptionalAction, default=None,
                        help="with --through: even out each key's velocity by the keys' motion, so that the motion "
                             "does not slow at keys where it turns (default: with --closed, as a cycle keeps "
                             "moving through its keys; --no-even-speed: never; an open sequence of distinct poses "
                             "eases through its keys, and rushes through them evened out)")
    parser.add_argument("--ease-ends", action="store_true",
                        help="an open path starts from rest and comes to rest (its first and last segments ease in "
                             "and out; every key keeps its frame); default: it starts and stops at full speed")
    parser.add_argument("--layout", choices=list(LAYOUTS), default="lle",
                        help="keyframe layout (default lle, the paper's); sequence: the keyframes round a circle "
                             "(--closed) or an arc in the order of --through (or of the files), so that the "
                             "sequence runs along the domain's rim")
    parser.add_argument("--raw-layout", action="store_true",
                        help="keep the raw layout as the paper draws it (default: relaxed where its domain folds)")
    parser.add_argument("--neighbours", type=positive_int, default=0, help="layout neighbours k (default ceil(n/2))")
    parser.add_argument("--interpolation", choices=["exact", "progressive"], default="exact",
                        help="exact interpolation of the keyframes (default) or the paper's progressive iteration")
    parser.add_argument("--steps", type=positive_int, default=DEFAULT_STEPS,
                        help=f"progressive iteration steps (default {DEFAULT_STEPS})")
    parser.add_argument("--mode", choices=["auto", "fast", "accurate"], default="auto",
                        help="reconstruction: fast, accurate (each frame refined on the shell energy; patches can "
                             "snap between frames, and it takes seconds to minutes a frame on large meshes), or "
                             "auto (default: fast)")
    parser.add_argument("--format", choices=["obj", "npz"], default="obj",
                        help="frames as OBJ files (default) or one .npz (frames, corner_vertices, polygon_sizes, and "
                             "uvs and corner_uvs where the first keyframe has a UV layout)")
    parser.add_argument("--png", type=pathlib.Path, help="picture of the domain (default OUT/domain.png)")
    parser.add_argument("--threads", type=int, default=0, help="threads for reconstruction (default: all cores)")
    # A leading space keeps "-0.5,0.3" a value: float() ignores it, argparse no longer sees an option.
    return parser.parse_args([f" {a}" if NEGATIVE_POINT.fullmatch(a) else a for a in argv])


def domain_point(text):
    try:
        x, y = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a 2D point written as x,y")
    if not (np.isfinite(x) and np.isfinite(y)):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite point")
    return (x, y)


def positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number")
    if not 1 <= value <= MAX_FRAMES:
        raise argparse.ArgumentTypeError(f"{text} must be at least 1 and at most {MAX_FRAMES:,}")
    return value


def manifold_options(sm, args, mode, names):
    layout = getattr(sm.LayoutMethod, LAYOUTS[args.layout])
    order = keyframe_order(names, args.through) if args.through and args.layout == "sequence" else []
    interpolation = sm.InterpolationMode.Exact if args.interpolation == "exact" else sm.InterpolationMode.Progressive
    return sm.ShapeManifoldOptions(
        layout=sm.LayoutOptions(method=layout, neighbours=args.neighbours, order=order, closed=args.closed),
        relax_layout=not args.raw_layout,
        surface=sm.LoopSurfaceOptions(interpolation=interpolation, progressive_steps=args.steps),
        reconstruction=sm.ReconstructionOptions(mode=mode))


def keyframe_order(names, through):
    """Indices of the --through names in the keyframe list; ValueError for unknown names."""
    unknown = [name for name in through if name not in names]
    if unknown:
        raise ValueError(f"--through names unknown keyframes: {', '.join(unknown)} (known: {', '.join(names)})")
    return [names.index(name) for name in through]


def path_frames(sm, manifold, names, args):
    """(sampling.PathFrames of the frames, (k, 2) drawing of the path, (m, 2) frame points, (p, 2) path points)."""
    from . import sampling
    if args.through:
        path = sampling.played_sequence(manifold, sm.KeyframeSequence(manifold.keyframe_count, keyframe_order(
            names, args.through), args.closed, args.key_frames), args.even_speed)
        path_points = manifold.keyframe_points[path.order]
    else:
        path = sm.InterpolatingSpline(np.array(args.path, dtype=float), args.closed)
        path_points = path.points
    frames = sampling.frames_of(manifold, path, args.frames, args.frames_per_segment,
                                getattr(sm.PathSpacing, SPACINGS[args.spacing]), args.ease_ends,
                                every_frame=bool(args.key_frames))
    samples, outside = frames.points, frames.outside
    if args.through:
        missed = [names[key] for key in sampling.keys_between_frames(path, frames.weights)]
        cycle = args.key_frames[-1] - args.key_frames[0] if args.key_frames and args.closed else 0
        if abs(cycle - round(cycle)) > 1e-9:
            print(f"shape_manifold: warning: the cycle is back at its first key at frame {args.key_frames[-1]:g}, "
                  f"between frames: played in a loop, the {len(frames)} frames hitch at the seam; give a whole number of "
                  "frames after the first key's", file=sys.stderr)
        if missed:
            visits = path.segment_count + (0 if path.closed else 1)
            remedy = ("whole numbers of frames apart in --key-frames" if args.key_frames else
                      f"--frames {visits} or more" if args.spacing == "parameter" and len(frames) < visits
                      else "--spacing parameter, or --frames-per-segment")
            print(f"shape_manifold: warning: {', '.join(missed)} fall{'s' if len(missed) == 1 else ''} between frames: "
                  f"use {remedy} to show every key", file=sys.stderr)
    if outside:
        print(f"shape_manifold: warning: {outside} of {len(samples)} path samples lie outside the domain; they show "
              "the shape at the nearest point of its outline", file=sys.stderr)
    return frames, sampling.drawing(manifold, path), samples, path_points


@contextlib.contextmanager
def keyframes_named(sm, names):
    """The core's errors about keyframes of the manifold or the sequence, with their file names."""
    try:
        yield
    except (ValueError, RuntimeError) as error:
        raise type(error)(sm.named_keyframes(str(error), names)) from None


def frame_count_of(args):
    """Frames the run makes, known before anything is read: --frames, the whole frames --key-frames span, or
    --frames-per-segment times the path's segments (one more at the end of an open path)."""
    if args.key_frames:
        from . import sampling
        return sampling.whole_frame_count(args.key_frames, args.closed)
    if not args.frames_per_segment:
        return args.frames
    points = len(args.through) if args.through else len(args.path)
    segments = max(points if args.closed else points - 1, 1)
    return args.frames_per_segment * segments + (0 if args.closed else 1)


def check_route(sm, args, names):
    """Checks what the path asks for before anything is read or built: the --through names and their order
    (a closed path not ending on its first key, to which it returns by itself; a key twice in a row is a
    hold), and at most MAX_FRAMES frames in all. Raises ValueError naming the problem."""
    if args.key_frames and not args.through:
        raise ValueError("--key-frames times the keys of --through; a --path has no keys to time")
    if args.through:
        with keyframes_named(sm, names):
            try:
                sm.KeyframeSequence(len(names), keyframe_order(names, args.through), args.closed, args.key_frames)
            except ValueError as error:
                raise ValueError(str(error).replace("key_times", "--key-frames")) from None
    total = frame_count_of(args)
    if total > MAX_FRAMES:
        given = (f"--key-frames {args.key_frames[0]:g} .. {args.key_frames[-1]:g}" if args.key_frames else
                 f"--frames-per-segment {args.frames_per_segment}")
        raise ValueError(f"{given} makes {total:,} frames along the path; at most {MAX_FRAMES:,}" if total < 10 * MAX_FRAMES
                         else f"{given} makes more than {10 * MAX_FRAMES:,} frames along the path; at most {MAX_FRAMES:,}")


def frame_files(out, count, format):
    """The files a run writes its `count` frames to."""
    return [out / "frames.npz"] if format == "npz" else [out / f"frame_{index:04d}.obj" for index in range(count)]


FRAME_FILE = re.compile(r"frame_\d{4,}\.obj")


def earlier_frames(out):
    """Frame files of earlier runs in the folder `out`."""
    if not out.is_dir():
        return []
    return sorted(p for p in out.glob("frame_*.obj") if FRAME_FILE.fullmatch(p.name)) + sorted(out.glob("frames.npz"))


def picture_path(args):
    return args.png or args.out / "domain.png"


# Bytes of an OBJ frame per vertex (a `v` line of three shortest round-trip doubles) and per face corner.
OBJ_BYTES_PER_VERTEX, OBJ_BYTES_PER_CORNER = 64, 16


def room_needed(args, source, vertex_count, corner_count, frame_count):
    """(bytes of disk, bytes of memory) the run's frames take about: every frame is staged on disk until all
    are written (as the first keyframe's file, `source.obj`, where it is an OBJ), and an .npz holds every
    frame in memory until the end (twice, as it is put together)."""
    if args.format == "npz":
        solved = 8 * 3 * vertex_count * frame_count
        return solved, 2 * solved
    per_frame = (source.obj.frame_bytes() if source.obj is not None else
                 OBJ_BYTES_PER_VERTEX * vertex_count + OBJ_BYTES_PER_CORNER * corner_count)
    return frame_count * per_frame, 0


def free_room(out):
    """(bytes free on the disk OUT is on, bytes of memory available or None where the system does not say)."""
    folder = out
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    disk = shutil.disk_usage(folder).free
    memory = None
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/meminfo") as info:
            fields = dict(line.split(":", 1) for line in info)
        memory = int(fields["MemAvailable"].split()[0]) * 1024
    return disk, memory


def check_room(args, needed, free):
    """Refuses, before anything is built, a run whose frames would not fit: `needed` (disk, memory) bytes from
    room_needed(), `free` from free_room(). Raises ValueError naming both and the remedy."""
    (disk, memory), (free_disk, free_memory) = needed, free
    gigabytes = lambda count: f"{count / 1e9:.1f} GB" if count >= 1e8 else f"{count / 1e6:.1f} MB"
    if free_memory is not None and memory > free_memory:
        raise ValueError(f"--format npz holds every frame in memory, about {gigabytes(memory)}, and "
                         f"{gigabytes(free_memory)} are available: make fewer frames, or write OBJ frames")
    if disk > free_disk:
        raise ValueError(f"the frames need about {gigabytes(disk)} on the disk of {args.out} (all are written before "
                         f"any is put in place) and {gigabytes(free_disk)} are free: make fewer frames, or write "
                         "them elsewhere")


def check_output(args, keyframe_paths, frame_count):
    """Checks, before anything is solved or written, that the run can write where it is told, over none of
    its keyframes and none of its own files, and over no existing picture file unless --force. Returns the
    frame files of an earlier run in OUT, which the run replaces once all its files are written (--force;
    without it such a folder is refused). Raises ValueError naming the path."""
    out, picture = args.out, picture_path(args)
    if out.exists() and not out.is_dir():
        raise ValueError(f"-o {out} is a file, not a folder")
    if out.resolve() in {path.resolve().parent for path in keyframe_paths}:
        raise ValueError(f"-o {out} holds keyframe files: frames written there would be read as keyframes by the "
                         "next run; choose another folder")
    frames = frame_files(out, frame_count, args.format)
    if picture.resolve() in {path.resolve() for path in keyframe_paths}:
        raise ValueError(f"--png {picture} is a keyframe file: the picture would replace it; choose another name")
    if picture.resolve() in {path.resolve() for path in frames}:
        raise ValueError(f"--png {picture} is one of the frame files this run writes; choose another name")
    if picture.is_dir():
        raise ValueError(f"--png {picture} is a folder; give the picture's file name")
    if picture.resolve().parent != out.resolve() and not picture.resolve().parent.is_dir():
        raise ValueError(f"--png {picture}: there is no folder {picture.parent}")
    earlier = earlier_frames(out)
    if earlier and not args.force:
        raise ValueError(f"{out} holds {len(earlier)} frame file(s) of an earlier run ({earlier[0].name} ...): "
                         "use --force to replace them, or another folder")
    if picture.is_file() and not args.force:
        raise ValueError(f"--png {picture} exists: use --force to replace it, or choose another name"
                         if args.png else f"{picture} exists: use --force to replace it, --png to name the picture "
                         "otherwise, or another folder")
    return earlier


class StagedFiles:
    """Files written under hidden temporary names beside their places (staged()), moved into place together
    by commit() once every one is written; discard() removes what was not committed. So a run that fails
    or is interrupted leaves the folder as it found it."""

    def __init__(self):
        self._staged = []   # (temporary, final)

    @staticmethod
    def folder_of(path):
        """The folder where `path`'s temporary goes, or None where `path` is written directly: it exists and
        is not a regular file (a device such as /dev/null, a pipe)."""
        if path.exists() and not path.is_file():
            return None
        return (path.resolve() if path.is_symlink() else path).parent   # a link keeps pointing where it did

    LEFTOVER = re.compile(r"\..+\.(?P<pid>\d+)\.partial(\.[^.]*)?")   # .NAME.PID.partial.SUFFIX

    @classmethod
    def remove_leftovers(cls, folder):
        """Removes the temporaries that runs killed outright (SIGKILL, a power cut) left in `folder`: those
        of processes no longer running. Only for a caller that holds the folder's lock, so that no running
        run's files are among them."""
        for path in folder.iterdir():
            match = cls.LEFTOVER.fullmatch(path.name)
            if match and int(match["pid"]) != os.getpid() and not _running(int(match["pid"])):
                with contextlib.suppress(OSError):
                    path.unlink()

    def staged(self, path):
        """The name to write `path` under: a hidden temporary beside it (same suffix; beside the file a link
        points to), or `path` itself where it is written directly (folder_of)."""
        if self.folder_of(path) is None:
            return path
        path = path.resolve() if path.is_symlink() else path
        temporary = path.with_name(f".{path.stem}.{os.getpid()}.partial{path.suffix}")   # this run's own
        self._staged.append((temporary, path))
        return temporary

    def write(self, what, path, write):
        """Calls write(name to write `path` under); raises OSError naming `what` and `path` if that fails."""
        target = self.staged(path)
        try:
            write(str(target))
        except (OSError, RuntimeError) as error:
            reason = os.strerror(error.errno) if isinstance(error, OSError) and error.errno else str(error)
            raise OSError(f"could not write {what} {path} ({reason.replace(f'{target}: ', '')}); "
                          "nothing was written") from None

    def commit(self):
        """Moves every staged file into place."""
        for temporary, final in self._staged:
            temporary.replace(final)
        self._staged = []

    def discard(self):
        """Removes the staged files; one that cannot be removed is left (the error being handled matters more)."""
        for temporary, _ in self._staged:
            with contextlib.suppress(OSError):
                temporary.unlink(missing_ok=True)
        self._staged = []


FrameSource = collections.namedtuple("FrameSource", "obj uvs")
"""What frames keep of the first keyframe's file: `obj`, an ObjFrames or None; `uvs`, its UV layout or None."""


def frame_source(path, corners, sizes, args):
    """The FrameSource of the first keyframe file for the format asked for: its lines for OBJ frames, its UV
    layout for an .npz."""
    if args.format == "npz":
        return FrameSource(None, texture_coordinates(path, len(corners)))
    return FrameSource(ObjFrames.of(path, corners, sizes, args.out), None)


def solve_and_write(sm, manifold, frames, corners, sizes, source, args, files, stops):
    """Solves the frames in chunks, printing progress, and writes them as staged `files` (StagedFiles):
    each OBJ as soon as its chunk is solved (as the first keyframe's file with its vertices moved,
    `source.obj`, an ObjFrames, where it is an OBJ), an .npz once all are (with the first keyframe's UV
    layout, `source.uvs`, texture_coordinates() or None). A stop (`stops`, StopSignals) ends a chunk
    being solved within a frame or an accurate iteration."""
    write_frame = source.obj.write if source.obj is not None else lambda path, frame: sm.write_obj(path, frame, corners, sizes)
    chunk = 16
    frame_paths = frame_files(args.out, len(frames), args.format)
    solved = []
    start = time.monotonic()
    for begin in range(0, len(frames), chunk):
        cancellation = sm.Cancellation()
        positions, _ = stops.wait_for(lambda: frames.solve(manifold, begin, begin + chunk, args.threads, cancellation),
                                      cancellation)
        if args.format == "npz":
            solved.append(positions)
        else:
            for index, frame in enumerate(positions, begin):
                files.write("frame", frame_paths[index], lambda path: write_frame(path, frame))
        done = begin + len(positions)
        progress = f"frames {done}/{len(frames)}  {time.monotonic() - start:.1f} s"
        if sys.stderr.isatty():   # one line counting up; a log (a farm's) gets a line per chunk
            print(f"\r{progress}", end="", file=sys.stderr, flush=True)
        else:
            print(progress, file=sys.stderr, flush=True)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    if args.format == "npz":
        frames = np.concatenate(solved)
        layout = {} if source.uvs is None else dict(zip(("uvs", "corner_uvs"), source.uvs))
        files.write("the frames", frame_paths[0],
                    lambda path: np.savez_compressed(path, frames=frames, corner_vertices=corners, polygon_sizes=sizes,
                                                     **layout))


def warn_of_topology(report):
    """Connectivity that the frames treat apart (a TopologyReport): said, as the frames are still made."""
    for note in topology_notes(report):
        print(f"shape_manifold: warning: {note}", file=sys.stderr)


def warn_of_ignored_options(args):
    """Options that the others given make of no effect: said, not silently dropped."""
    if args.frames_per_segment and args.spacing != "parameter":
        print(f"shape_manifold: warning: --spacing {args.spacing} has no effect with --frames-per-segment "
              "(every segment gets that many frames, in equal steps)", file=sys.stderr)
    if args.key_frames and args.spacing != "parameter":
        print(f"shape_manifold: warning: --spacing {args.spacing} has no effect with --key-frames "
              "(a frame at every whole frame, timed by the keys' frames)", file=sys.stderr)
    if args.even_speed is not None and not args.through:
        flag = "--even-speed" if args.even_speed else "--no-even-speed"
        print(f"shape_manifold: warning: {flag} has no effect with --path (it is about a --through sequence's keys)",
              file=sys.stderr)
    if args.ease_ends and args.closed:
        print("shape_manifold: warning: --ease-ends has no effect with --closed (a closed path loops and has no ends)",
              file=sys.stderr)
    if args.steps != DEFAULT_STEPS and args.interpolation != "progressive":
        print("shape_manifold: warning: --steps has no effect without --interpolation progressive", file=sys.stderr)


def main(argv=None):
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    warn_of_ignored_options(args)
    with StopSignals() as stops:
        return run(args, stops)


def run(args, stops):
    """The run of parsed arguments: returns the exit status (0 done, 2 an error, 130 Ctrl+C, 143 SIGTERM).
    `stops` (StopSignals) tells an error that a stop caused from one of the run's own."""
    try:
        sm = importlib.import_module(__package__)   # the package this command line belongs to
        paths = keyframe_files(args.keyframes)
        names = [p.stem for p in paths]
        check_route(sm, args, names)
        topology, keyframes, corners, sizes = read_keyframes(paths)
        source = frame_source(paths[0], corners, sizes, args)
        check_room(args, room_needed(args, source, topology.vertex_count, len(corners), frame_count_of(args)),
                   free_room(args.out))
        warn_of_topology(topology.report)
        mode = sm.reconstruction_mode(args.mode)
        print(f"{len(paths)} keyframes, {topology.vertex_count} vertices: building the manifold "
              f"({mode.name.lower()} reconstruction)", file=sys.stderr)
        with keyframes_named(sm, names):
            manifold = sm.ShapeManifold(topology, keyframes, manifold_options(sm, args, mode, names))
            frames, curve, samples, path_points = path_frames(sm, manifold, names, args)
        if manifold.seam_vertex_count:
            print(f"{manifold.seam_vertex_count} vertices lie on others in every keyframe (a mesh split at its UV "
                  "seams, doubled vertices) and move as one with them", file=sys.stderr)
        check_output(args, paths, len(frames))
        with writing_to(args):
            earlier = check_output(args, paths, len(frames))   # again, now that no other run can write there
            written = write_outputs(sm, manifold, frames, (corners, sizes, source), (names, curve, path_points, samples),
                                    earlier, args, stops)
    except (ValueError, RuntimeError, OSError) as error:
        if stops.received is not None:
            return stopped(stops.received, args)
        print(f"shape_manifold: error: {error}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Terminated) as stop:
        return stopped(stop, args)
    if stops.received is not None:   # while the frames were moved into place: they were, all of them
        print("shape_manifold: a stop came while the frames were moved into place; all of them were", file=sys.stderr)
    what = f"{len(frames)} frames to {written[0]}" if args.format == "npz" else f"{len(written)} frame file(s) to {args.out}"
    print(f"wrote {what} and the domain picture {picture_path(args)}",
          file=sys.stderr)
    return 0


def stopped(stop, args):
    """Reports a run stopped by `stop` (KeyboardInterrupt or Terminated); returns its exit status."""
    what = "interrupted" if isinstance(stop, KeyboardInterrupt) else "terminated"
    print(f"\nshape_manifold: {what}: nothing was written to {args.out}", file=sys.stderr)
    return STOPPED_STATUS[KeyboardInterrupt if isinstance(stop, KeyboardInterrupt) else Terminated]


def exit_with(status):
    """Ends the process with `status`, main()'s. A stop's is kept exact by os._exit once the output is flushed:
    CPython 3.11 ends a `-m` run by SIGINT, whatever status it exits with, once a KeyboardInterrupt has passed
    through Python source that C code ran (PyRun_String, as compiled extension modules do)."""
    if status in STOPPED_STATUS.values():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)


class Terminated(BaseException):
    """SIGTERM (a render farm's timeout, kill): handled as Ctrl+C is, so that nothing is left half-written."""


STOPPED_STATUS = {KeyboardInterrupt: 130, Terminated: 143}   # a shell's 128 + the signal's number


class StopSignals:
    """Ctrl+C (SIGINT) and SIGTERM while the `with` block runs, in the main thread (where Python handles
    signals; elsewhere nothing changes). The first raises KeyboardInterrupt or Terminated and is kept in
    `received`; later ones are ignored, so that the clean-up it sets off (removing the staged files) runs to
    its end. So a stop which code on its way turned into another error, or swallowed, is still known to be one:
    Python itself turns an exception raised while a class is created (as during an import) into a
    RuntimeError."""

    STOPS = {signal.SIGINT: KeyboardInterrupt, signal.SIGTERM: Terminated}

    def __init__(self):
        self.received = None
        self._previous = {}
        self._deferring = False

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._previous = {number: signal.signal(number, self._stop) for number in self.STOPS}
        return self

    def __exit__(self, *_exception):
        for number, previous in self._previous.items():
            if previous is not None:   # None: a handler installed outside Python, which Python cannot put back
                signal.signal(number, previous)
        self._previous = {}

    def wait_for(self, compute, cancellation):
        """compute() on a worker thread while this one waits where Python runs its signal handlers: returns
        what compute() returns or raises what it raises. A stop meanwhile requests `cancellation` (the
        sm.Cancellation that compute() solves with), which ends compute() within a frame or an accurate
        iteration, and is raised once it has."""
        outcome, finished = {}, threading.Event()   # not Thread.join(): one that a stop interrupted no longer waits

        def work():
            try:
                outcome["value"] = compute()
            except BaseException as error:   # raised again in this thread, below
                outcome["error"] = error
            finally:
                finished.set()

        threading.Thread(target=work, name="shape_manifold frames", daemon=True).start()
        try:
            while not finished.wait(0.1):
                pass
        except BaseException:
            cancellation.request()
            finished.wait()
            raise
        if "error" in outcome:
            raise outcome["error"]
        return outcome["value"]

    @contextlib.contextmanager
    def deferred(self):
        """A block that a stop does not break off (the frames being moved into place: stopped halfway, OUT
        would hold some of them): one received meanwhile is kept in `received`, and the block runs on."""
        self._deferring = True
        try:
            yield
        finally:
            self._deferring = False

    def raise_if_received(self):
        """Raises the stop received, if one was (one that something on its way swallowed)."""
        if self.received is not None:
            raise self.received

    def _stop(self, number, _frame):
        if self.received is not None:
            return   # the first stop stands: a second must not break off the clean-up the first started
        self.received = self.STOPS[number]()
        if not self._deferring:
            raise self.received


@contextlib.contextmanager
def writing_to(args):
    """Holds OUT for the run: creates it if it is missing (and removes it again if the run leaves it empty),
    locks it (where the system can), so that a second run writing to the same folder at the same time is
    refused instead of mixing its frames with this one's, and checks that the run can create its files there
    and where the picture goes. Raises OSError or ValueError naming the folder."""
    out = args.out
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OSError(f"cannot create the folder {out} ({error.strerror})") from None
    held = False
    try:
        with _locked(out) as locked:
            held = True
            for folder in {out, StagedFiles.folder_of(picture_path(args))} - {None}:
                _check_writable(folder)
            if locked:
                StagedFiles.remove_leftovers(out)
            yield
    finally:
        if created and held:   # a refused run leaves the folder to the run that holds it
            with contextlib.suppress(OSError):
                out.rmdir()   # only if the run left it empty


@contextlib.contextmanager
def _locked(folder):
    """An exclusive lock on `folder` while the block runs, which gets whether it holds one; ValueError if
    another run holds it. No lock where the system cannot take one (no fcntl, as on Windows; a folder it may
    write in but not read; a file system without locks)."""
    try:
        descriptor = os.open(folder, os.O_RDONLY) if fcntl is not None else None
    except OSError:
        descriptor = None
    locked = False
    try:
        if descriptor is not None:
            try:
                fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
                locked = True
            except BlockingIOError:
                raise ValueError(f"another run is writing to {folder}: wait for it to finish, or choose another "
                                 "folder") from None
            except OSError:
                pass   # no locks here: the run goes on unlocked
        yield locked
    finally:
        if descriptor is not None:
            os.close(descriptor)   # releases the lock


def _check_writable(folder):
    """Raises OSError naming `folder` unless a file can be created in it."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise OSError(f"cannot write in {folder} ({error.strerror}); nothing was solved") from None


def _running(pid):
    """Whether a process `pid` runs, as far as this process can tell (POSIX: signal 0 checks and sends
    nothing; another user's process counts as running)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):
        return True
    return True


def write_outputs(sm, manifold, frames, polygons, drawing, earlier, args, stops):
    """Solves and writes the frames and the domain picture, all staged and moved into place only when every
    one is written and no stop was received (`stops`, StopSignals); then removes the earlier run's frames that
    the new ones did not replace. Returns the frame files. On any failure OUT is left as it was."""
    from .domain_picture import draw_domain
    files = StagedFiles()
    try:
        solve_and_write(sm, manifold, frames, *polygons, args, files, stops)
        names, curve, path_points, samples = drawing
        files.write("the domain picture", picture_path(args),
                    lambda path: draw_domain(manifold, names, curve, args.closed, path_points, samples, path))
        stops.raise_if_received()
        with stops.deferred():
            files.commit()
    except BaseException:
        files.discard()
        raise
    written = frame_files(args.out, len(frames), args.format)
    for path in set(earlier) - set(written) - {picture_path(args)}:
        path.unlink(missing_ok=True)
    return written
