"""``slungload animate RESULTS_DIR``: a video of the run(s) in a results folder.

A run folder gives one panel; a comparison folder gives its PID and fuzzy PID runs
side by side (``--runs`` picks others, e.g. the ablation). MP4 needs the ``animation``
extra (the ffmpeg binary bundled by imageio-ffmpeg); GIF needs only Pillow.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from slungload._extras import install_hint, require_extra
from slungload.cli.common import positive_float, say
from slungload.conventions import TABLE1
from slungload.errors import ConfigError, MissingExtra, SlungloadError

EXTRA_HINT = install_hint("animation")
EVENT_SPEED = 0.25
"""Default simulated seconds per second of video around cable events (8x slower than 2)."""


def _nonneg_float(text: str) -> float:
    """Argparse type: a finite number >= 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (v >= 0 and v != float("inf")):
        raise argparse.ArgumentTypeError(f"must be finite and >= 0, got {text!r}")
    return v


def _check_format(fmt: str) -> None:
    if fmt == "mp4":
        try:
            imageio_ffmpeg = require_extra(
                "animation", "MP4 output (imageio-ffmpeg bundles ffmpeg)"
            )
            imageio_ffmpeg.get_ffmpeg_exe()
        except MissingExtra as exc:
            raise MissingExtra(f"{exc}; or write a GIF with --format gif") from None
        except RuntimeError:
            raise SlungloadError(
                "MP4 output needs the ffmpeg binary of imageio-ffmpeg, which it cannot find: "
                f"reinstall it ({EXTRA_HINT}), or write a GIF with --format gif"
            ) from None


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``animate`` command to ``sub``."""
    from slungload.plots.animation import VIEWS

    p = sub.add_parser(
        "animate",
        help="a video of a results folder: UAV, cable, load, path (side by side to compare)",
        description="Render the run(s) of a results folder as a video: the UAV at its "
        "recorded attitude (body, arms, rotors), the cable, the load and its trail, the "
        "reference path, the time and the swing angles; a comparison folder side by side.",
    )
    p.add_argument("results", metavar="RESULTS_DIR", help="folder written by run or compare")
    p.add_argument("--out", default=None,
                   help="video file (default: RESULTS_DIR/animation.FORMAT)")  # fmt: skip
    p.add_argument("--format", dest="fmt", choices=("mp4", "gif"), default=None,
                   help="mp4 (default; needs slungload[animation]) or gif")  # fmt: skip
    p.add_argument("--fps", type=positive_float, default=25.0,
                   help="frames per second of the video (default: 25)")  # fmt: skip
    p.add_argument("--speed", type=positive_float, default=2.0,
                   help="simulated seconds per second of video (default: 2)")  # fmt: skip
    p.add_argument("--event-speed", type=positive_float, default=EVENT_SPEED,
                   help="simulated seconds per second of video from 0.5 s before to 0.5 s "
                   "after each slack interval and snap of the cable (default: "
                   f"{EVENT_SPEED:g}: slowed down where the events happen; the --speed "
                   "value for none)")  # fmt: skip
    p.add_argument(
        "--start",
        type=_nonneg_float,
        default=None,
        help="first simulated time shown, s (default: the record's start)",
    )
    p.add_argument(
        "--end",
        type=positive_float,
        default=None,
        help="last simulated time shown, s (default: the record's end)",
    )
    p.add_argument("--view", choices=tuple(VIEWS), default="auto",
                   help="camera: auto (default: looking at the plane of the larger swing), "
                   "oblique, x-z (along y), y-z (along x) or top")  # fmt: skip
    p.add_argument("--trail", type=positive_float, default=4.0,
                   help="seconds of the load's past path drawn (default: 4)")  # fmt: skip
    p.add_argument("--dpi", type=positive_float, default=100.0,
                   help="pixels per inch of a 4.8-inch panel (default: 100)")  # fmt: skip
    p.add_argument("--runs", default=None,
                   help="comma-separated run tags to show (default: the main runs), "
                   "e.g. pid,pid_no_swing")  # fmt: skip
    p.add_argument("--overwrite", action="store_true", help="replace an existing video file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=_cmd_animate)


def _cmd_animate(args: argparse.Namespace) -> int:
    from slungload.plots.animation import Animation, write_animation
    from slungload.results_folder import read_results

    if not Path(args.results).is_dir():
        raise ConfigError(
            f"{args.results}: no such folder (write one with slungload run or compare)"
        )
    fmt = args.fmt
    if fmt is None and args.out is not None:
        suffix = Path(args.out).suffix.lower().lstrip(".")
        if suffix not in ("mp4", "gif"):
            raise ConfigError(f"{args.out}: the video file must end in .mp4 or .gif")
        fmt = suffix
    fmt = fmt or "mp4"
    out = Path(args.out) if args.out else Path(args.results) / f"animation.{fmt}"
    if out.suffix.lower() != f".{fmt}":
        raise ConfigError(f"{out}: --format {fmt} writes a .{fmt} file")
    if not out.parent.is_dir():
        raise ConfigError(f"{out}: folder {out.parent} does not exist")
    if out.exists() and not args.overwrite:
        raise ConfigError(f"{out}: exists (use --overwrite to replace it)")
    _check_format(fmt)
    folder = read_results(args.results)
    recorded = folder.recorded
    if not recorded:
        raise ConfigError(
            f"{folder.path}: no saved time series to animate (the runs were saved without "
            "them; rerun without --no-timeseries)"
        )
    if args.runs:
        tags = [t.strip() for t in args.runs.split(",") if t.strip()]
        unknown = [t for t in tags if t not in recorded]
        if unknown:
            raise ConfigError(
                f"--runs: no recorded run {', '.join(unknown)} in {folder.path}; "
                f"allowed: {', '.join(recorded)}"
            )
        chosen = {t: recorded[t] for t in tags}
    else:
        chosen = {k: r for k, r in recorded.items() if k in folder.main_runs} or recorded
    runs = {r.label: r for r in chosen.values()}
    plants = {r.label: r.scenario.plant.params() for r in chosen.values() if r.scenario}
    arms = {k: plants[k].L if k in plants else TABLE1["L"] for k in runs}
    cables = {k: plants[k].l if k in plants else TABLE1["l"] for k in runs}
    start, end = getattr(args, "start", None), getattr(args, "end", None)
    if start is not None and end is not None and not end > start:
        raise ConfigError(f"--start {start:g} and --end {end:g}: --end must be after --start")
    try:
        anim = Animation(runs, arms, cables, fps=args.fps, speed=args.speed, trail=args.trail,
                         dpi=args.dpi, start=start, end=end,
                         event_speed=getattr(args, "event_speed", EVENT_SPEED),
                         view=getattr(args, "view", "auto"))  # fmt: skip
    except ValueError as exc:  # a window outside the record
        raise ConfigError(f"{folder.path}: --start/--end: {exc}") from None
    n = len(anim)
    if not args.quiet:
        say(f"animating {', '.join(runs)}: {n} frames at {args.fps:g} fps -> {out}")
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=n, unit="frame", file=sys.stderr, disable=None)
    done = [0]

    def progress(k: int) -> None:
        if bar is not None:
            bar.update(k - done[0])
        done[0] = k

    try:
        write_animation(anim, out, fmt, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    slow = len(anim.event_windows)
    around = f", slowed down around {slow} cable event window(s)" if slow else ""
    print(f"animation written to {out} ({n} frames, {n / args.fps:.1f} s at {args.fps:g} fps"
          f"{around})")  # fmt: skip
    return 0


def add_animate_flag(p: argparse.ArgumentParser) -> None:
    """``--animate [mp4|gif]`` for ``run`` and ``compare``: also write the folder's video."""
    p.add_argument("--animate", nargs="?", const="mp4", choices=("mp4", "gif"), default=None,
                   metavar="mp4|gif",
                   help="also write OUT/animation.mp4 (or .gif) of the run(s), at the "
                   "defaults of slungload animate")  # fmt: skip


def check_animate(args: argparse.Namespace) -> None:
    """Before a long run: fail now if the asked-for video could not be written (exit 2)."""
    if getattr(args, "animate", None):
        _check_format(args.animate)


def maybe_animate(args: argparse.Namespace, folder: str | Path) -> None:
    """After ``run``/``compare`` wrote ``folder``: write its video if ``--animate`` asked."""
    fmt = getattr(args, "animate", None)
    if not fmt:
        return
    video = argparse.Namespace(results=str(folder), out=None, fmt=fmt, fps=25.0, speed=2.0,
                               trail=4.0, dpi=100.0, runs=None, overwrite=True,
                               quiet=False, start=None, end=None, event_speed=EVENT_SPEED,
                               view="auto")  # fmt: skip
    _cmd_animate(video)
