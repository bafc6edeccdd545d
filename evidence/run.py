"""Evidence: quality and speed of the shape manifold against Blender's own shape-key interpolation and
the paper's measures, in one run:

    python3 -m evidence --out results/evidence [--datasets PATH] [--quick] [--accurate]

For every case (cases.py) every method (methods.py) makes the same frames from the
same keyframes in the same order; measures.py scores them (closed cases, cycles, round the seam too).
The targets (issue 9) hold ours_sequence, the product's default for keys in order, against Blender's
Catmull-Rom keys. Writes into --out:

  evidence.json        every figure: per-frame curves and per-sequence summaries of every method and
                       case (and of a captured case's true frames, "truth"), the targets and whether they
                       are met, the timing rows
  summary.md           the summary table (with the true frames of captured cases, measured alike) and the targets
  curves_<case>.png    per-frame edge-length deviation, smoothness (and volume, ground truth) per method
  strip_<case>.png     key frames and halfway frames of every method, for the cases where a part turns by
                       more than 180 degrees (or those named by --strip)
  timing.png           time of each stage against vertex count, log-log, with Blender's key evaluation
"""

import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np

import shape_manifold as sm
from . import REPOSITORY, measures, plots, timing
from .cases import all_cases, gallop_name
from .methods import OURS_SEQUENCE, all_frames, topology_of

DATASETS = REPOSITORY.parent / "shared" / "datasets"
REFERENCE_METHOD = "blender_linear"
CATMULL_ROM = "blender_catmull_rom"
OURS_EXACT = "ours_exact"
TRUTH_ROW = "captured truth"  # the true frames of a captured case, measured as the methods are
# Targets of ours_sequence: the largest multiple of Catmull-Rom's figure it may reach, and the keyframe error.
TRUTH_FACTORS = {gallop_name(3): 1.0, gallop_name(4): 0.85, gallop_name(6): 1.0}
ORDER_FACTORS = {"smooth_max": 1.5, "length_deviation_mean": 0.5}
KEYFRAME_ERROR = 1e-6
LARGE_TURN_LENGTH_DEVIATION = 0.015
SEQUENCE_REDUCTIONS = {"volume_change": np.max, "truth_distance_max": np.max, "truth_distance_mean": np.mean,
                       "truth_distance_rms": lambda rms: np.sqrt(np.mean(np.square(rms)))}


def parse_arguments(argv):
    """The command line's options (see --help); exits with a usage message on bad ones."""
    parser = argparse.ArgumentParser(prog="python3 -m evidence", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, required=True, help="results folder")
    parser.add_argument("--datasets", type=pathlib.Path, default=DATASETS, help=f"pose sets (default {DATASETS})")
    parser.add_argument("--quick", action="store_true",
                        help="the smallest dataset, the gallop with a keyframe every 4th frame, the examples and the "
                             "analytic captured motions; timing without refinement")
    parser.add_argument("--even-speed", action=argparse.BooleanOptionalAction, default=None,
                        help="keys in order with their speed evened out through the keys (ShapeManifold.even_speed), "
                             "or --no-even-speed never; default: as the command line does, on closed cases")
    parser.add_argument("--accurate", action="store_true",
                        help="accurate (Levenberg-Marquardt) reconstruction: far slower above ~10k vertices")
    parser.add_argument("--frames-per-segment", type=int, default=8, help="frames per step between keyframes (default 8)")
    parser.add_argument("--capture-step", type=int, default=8, help="analytic captured motions: keyframe every k-th frame (default 8; "
                             "the gallop: every 3rd, 4th and 6th)")
    parser.add_argument("--cases", nargs="+", metavar="NAME", help="only these cases (default: all)")
    parser.add_argument("--strip", nargs="*", help="cases to draw picture strips of (default: those turning > 180 degrees)")
    parser.add_argument("--no-timing", action="store_true", help="skip the time-against-vertex-count measurement")
    parser.add_argument("--threads", type=int, default=0, help="reconstruction threads (default: all cores)")
    args = parser.parse_args(argv)
    if args.frames_per_segment < 2 or args.capture_step < 2:
        parser.error("--frames-per-segment and --capture-step must be at least 2 (frames between keyframes)")
    return args


def finite_or_none(values):
    """A list of floats with NaN as None (JSON has no NaN)."""
    return [None if not math.isfinite(v) else float(v) for v in np.asarray(values, dtype=np.float64)]


def per_frame_measures(case, frames, topology, diagonal, closed_surface):
    """{measure: (F,) array} of one method's frames (see measures.py); volume only of a closed surface."""
    keys = case.path_keyframes
    curves = {}
    curves["length_deviation_max"], curves["length_deviation_mean"] = measures.length_deviation(
        frames, keys, case.key_frames, topology.edges, case.closed)
    curves["smoothness_mean"], curves["smoothness_max"] = measures.smoothness(frames, diagonal, case.closed)
    if closed_surface:
        curves["volume_change"] = measures.volume_change(frames, keys, case.key_frames, topology.triangles, case.closed)
    if case.truth is not None:
        curves["truth_distance_max"], curves["truth_distance_mean"], curves["truth_distance_rms"] = \
            measures.ground_truth_distance(frames, case.truth, diagonal)
    return curves


def sequence_summary(case, frames, curves, diagonal):
    """Per-sequence figures: means and maxima of the curves, the RMS distance to the truth, keyframe
    error, jumps at interior keyframes (every keyframe of a closed case)."""
    summary = {"length_deviation_mean": float(np.mean(curves["length_deviation_mean"])),
               "length_deviation_max": float(np.max(curves["length_deviation_max"])),
               "smooth_mean": float(np.nanmean(curves["smoothness_mean"])),
               "smooth_max": float(np.nanmax(curves["smoothness_max"])),
               "keyframe_error": float(measures.keyframe_error(frames, case.path_keyframes, case.key_frames, diagonal,
                                                               case.closed).max())}
    if case.closed or len(case.path) > 2:
        summary["keyframe_jump_max"] = float(measures.keyframe_jumps(frames, case.key_frames, diagonal, case.closed).max())
    for name, reduce in SEQUENCE_REDUCTIONS.items():
        if name in curves:
            summary[name] = float(reduce(curves[name]))
    return summary


def evaluate_case(case, accurate, threads, even_speed=None):
    """(report of the case, {method: frames}) with every method's curves, summary and timings."""
    topology = topology_of(case)
    diagonal = sm.bounding_box_diagonal(case.keyframes.reshape(-1, 3))
    closed_surface = measures.is_closed(topology.triangles)
    report = {"description": case.description, "vertices": int(case.keyframes.shape[1]),
              "keyframes": list(case.keyframe_names), "path": [case.keyframe_names[i] for i in case.path],
              "frames": case.frame_count, "key_frames": case.key_frames.tolist(), "closed": case.closed,
              "closed_surface": closed_surface, "diagonal": diagonal, "methods": {}}
    frames_of = {}
    for method, result in all_frames(case, accurate, threads, even_speed).items():
        if "error" in result:
            report["methods"][method] = {"error": result["error"]}
            continue
        curves = per_frame_measures(case, result["frames"], topology, diagonal, closed_surface)
        report["methods"][method] = {
            "summary": sequence_summary(case, result["frames"], curves, diagonal),
            "seconds_per_frame": result["seconds_per_frame"], "build_seconds": result["build_seconds"],
            "per_frame": {name: finite_or_none(values) for name, values in curves.items()}}
        if "domain" in result:
            report["methods"][method]["domain"] = result["domain"]
        frames_of[method] = result["frames"]
    if case.truth is not None:
        curves = per_frame_measures(case, case.truth, topology, diagonal, closed_surface)
        report["truth"] = {"summary": sequence_summary(case, case.truth, curves, diagonal),
                           "per_frame": {name: finite_or_none(values) for name, values in curves.items()}}
    return report, frames_of


def _summary(report, case, method):
    return report["cases"][case]["methods"].get(method, {}).get("summary")


def _target(name, case, value, threshold, met, why=""):
    return {"target": name, "case": case, "value": value, "threshold": threshold, "met": bool(met), "note": why}


def _within_factor(case, measure, ours, catmull, factor):
    """Target row: ours' figure at most factor x Catmull-Rom's."""
    threshold = factor * catmull[measure]
    ratio = ours[measure] / catmull[measure] if catmull[measure] > 0.0 else math.inf
    return _target(f"{measure} <= {factor:g} x Catmull-Rom", case, ours[measure], threshold,
                   ours[measure] <= threshold, f"(ratio {ratio:.3g})")


def order_targets(report, case, truth_factor=None):
    """Rows of ours_sequence against Blender's Catmull-Rom keys on one case of keys in order: distance to
    the truth (when truth_factor is given), smoothness and length deviation within ORDER_FACTORS, and
    the keyframe error."""
    ours, catmull = _summary(report, case, OURS_SEQUENCE), _summary(report, case, CATMULL_ROM)
    if ours is None or catmull is None:
        return [_target("all measures", case, None, None, False, "a method failed on this case")]
    factors = ({"truth_distance_rms": truth_factor} if truth_factor is not None else {}) | ORDER_FACTORS
    rows = [_within_factor(case, measure, ours, catmull, factor) for measure, factor in factors.items()]
    rows.append(_target("keyframe_error / diagonal", case, ours["keyframe_error"], KEYFRAME_ERROR,
                        ours["keyframe_error"] <= KEYFRAME_ERROR))
    return rows


def targets(report, dataset_names, large_turn_cases):
    """The issue's targets, one entry per (target, case): value, threshold, met. The gallop cases of the
    report (TRUTH_FACTORS) and the dataset cases by order_targets(); the large turns: ours_sequence's
    largest length deviation, and Blender's linear keys losing volume (their collapse)."""
    rows = []
    for case, factor in TRUTH_FACTORS.items():
        if case in report["cases"]:
            rows += order_targets(report, case, factor)
    for case in dataset_names:
        rows += order_targets(report, case)
    for case in large_turn_cases:
        ours, linear = _summary(report, case, OURS_SEQUENCE), _summary(report, case, REFERENCE_METHOD)
        if ours is None or linear is None:
            continue
        rows.append(_target(f"> 180 deg: max length deviation ({OURS_SEQUENCE})", case, ours["length_deviation_max"],
                            LARGE_TURN_LENGTH_DEVIATION, ours["length_deviation_max"] <= LARGE_TURN_LENGTH_DEVIATION))
        if "volume_change" in linear:
            rows.append(_target("> 180 deg: Blender linear volume loss (collapse)", case, linear["volume_change"], 0.1,
                                linear["volume_change"] >= 0.1, "met when Blender's blend loses >= 10 % volume"))
    return rows


def summary_markdown(report):
    """The summary table (one row per case and method) and the targets, as Markdown."""
    columns = ["length_deviation_mean", "length_deviation_max", "smooth_mean", "smooth_max", "keyframe_jump_max",
               "keyframe_error", "volume_change", "truth_distance_mean", "truth_distance_rms"]
    lines = ["| case | method | " + " | ".join(columns) + " | ms / frame |", "|---|---|" + "---|" * (len(columns) + 1)]
    def row(name, method, summary, milliseconds):
        cells = [f"{summary[c]:.3g}" if c in summary else "" for c in columns]
        return f"| {name} | {method} | " + " | ".join(cells) + f" | {milliseconds} |"

    for name, case in report["cases"].items():
        for method, result in case["methods"].items():
            if "error" in result:
                lines.append(f"| {name} | {method} | failed: {result['error'][:80]} |")
                continue
            lines.append(row(name, method, result["summary"], f"{1e3 * result['seconds_per_frame']:.3g}"))
        if "truth" in case:
            lines.append(row(name, TRUTH_ROW, case["truth"]["summary"], ""))
    lines += ["", f"Domain of {OURS_EXACT} along the path (folds and outline snapping break smoothness):", "",
              "| case | folded tessellation triangles | samples outside the domain | most negative weight |",
              "|---|---|---|---|"]
    for name, case in report["cases"].items():
        domain = case["methods"].get(OURS_EXACT, {}).get("domain")
        if domain:
            lines.append(f"| {name} | {domain['folded_triangles']} / {domain['tessellation_triangles']} | "
                         f"{domain['samples_outside']} / {domain['samples']} | {domain['min_weight']:.3f} |")
    lines += ["", "| target | case | value | threshold | met |", "|---|---|---|---|---|"]
    for row in report["targets"]:
        value = "" if row["value"] is None else f"{row['value']:.3g}"
        threshold = "" if row["threshold"] is None else f"{row['threshold']:.3g}"
        lines.append(f"| {row['target']} | {row['case']} | {value} | {threshold} | "
                     f"{'yes' if row['met'] else 'NO'} {row['note']} |")
    if report.get("timing"):
        stages = [k for k in report["timing"][0] if k not in ("mesh", "vertices", "keyframes")]
        lines += ["", "| mesh | vertices | " + " | ".join(f"{s} (ms)" for s in stages) + " |",
                  "|---|---|" + "---|" * len(stages)]
        for row in report["timing"]:
            lines.append(f"| {row['mesh']} | {row['vertices']:,} | " + " | ".join(f"{1e3 * row[s]:.3g}" for s in stages) + " |")
    return "\n".join(lines) + "\n"


def run(args):
    """Runs every case and the timing; writes the JSON, the Markdown summary and the plots; returns the report."""
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    cases = all_cases(args.datasets, args.frames_per_segment, args.capture_step, args.quick)
    if args.cases:
        unknown = sorted(set(args.cases) - {case.name for case in cases})
        if unknown:
            raise ValueError(f"--cases names unknown cases: {', '.join(unknown)} "
                             f"(known: {', '.join(case.name for case in cases)})")
        cases = [case for case in cases if case.name in args.cases]
    report = {"settings": {"reconstruction": "accurate" if args.accurate else "fast", "quick": args.quick,
                           "frames_per_segment": args.frames_per_segment, "capture_step": args.capture_step,
                           "datasets": str(args.datasets)}, "cases": {}}
    for case in cases:
        case_started = time.perf_counter()
        report["cases"][case.name], frames_of = evaluate_case(case, args.accurate, args.threads, args.even_speed)
        plots.curves(case.name, report["cases"][case.name], args.out / f"curves_{case.name}.png")
        if (case.name in args.strip if args.strip is not None else case.large_turn) and frames_of:
            plots.strip(case, frames_of, report["cases"][case.name], args.out / f"strip_{case.name}.png")
        print(f"case {case.name}: {case.keyframes.shape[1]} vertices, {case.frame_count} frames, "
              f"{time.perf_counter() - case_started:.1f} s", file=sys.stderr, flush=True)
    dataset_names = [c.name for c in cases if c.kind == "dataset"]
    report["targets"] = targets(report, dataset_names, [c.name for c in cases if c.large_turn])
    if not args.no_timing:
        report["timing"] = timing.scaling(args.datasets, refinements=0 if args.quick else 2)
        if report["timing"]:
            plots.timing(report["timing"], args.out / "timing.png")
    report["run_seconds"] = time.perf_counter() - started
    (args.out / "evidence.json").write_text(json.dumps(report, indent=1))
    (args.out / "summary.md").write_text(summary_markdown(report))
    return report


def main(argv=None):
    """Runs the evidence from command-line arguments; returns the exit status (2 on bad input or a failure)."""
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    try:
        report = run(args)
    except (ValueError, RuntimeError, OSError) as error:
        print(f"evidence: error: {error}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}/evidence.json, summary.md and plots in {report['run_seconds']:.0f} s", file=sys.stderr)
    return 0

