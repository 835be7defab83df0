"""``slungload fuzzy ...`` subcommands (export, surface, sets, eval)."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.errors import ConfigError

NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-inf$")
"""A negative number on the command line, with an exponent (``-1e-3``) or ``-inf``."""


def _load(ref: str | None):
    from slungload.fuzzy import load_tuner

    return load_tuner("paper" if ref is None else ref)


def _out(path: str, suffix: str) -> Path:
    p = Path(path)
    if p.suffix.lower() != suffix:
        raise ConfigError(f"{path}: the output file must end in {suffix}")
    if not p.parent.is_dir():
        raise ConfigError(f"{path}: folder {p.parent} does not exist")
    return p


def _cmd_export(args: argparse.Namespace) -> int:
    from slungload.fuzzy import save_engine, write_fis

    engine = _load(args.tuner)
    p = Path(args.output)
    if p.suffix.lower() == ".fis":
        write_fis(engine, _out(args.output, ".fis"))
    elif p.suffix.lower() == ".toml":
        save_engine(engine, _out(args.output, ".toml"))
    else:
        raise ConfigError(f"{args.output}: export writes .fis (MATLAB) or .toml files")
    print(f"wrote {p} ({len(engine.rules)} rules, outputs {', '.join(engine.output_names)})")
    return 0


def _figure_path(args: argparse.Namespace) -> Path:
    """The figure file: its suffix must be a figure format, and match ``--format`` if given."""
    from slungload.plots.flight import FORMATS

    p = Path(args.output)
    suffix = p.suffix.lower().lstrip(".")
    fmt = args.figure_format or suffix
    if suffix not in FORMATS or suffix != fmt:
        want = f".{fmt}" if args.figure_format else " or ".join(f".{f}" for f in FORMATS)
        raise ConfigError(f"{args.output}: the output file must end in {want}")
    return _out(args.output, p.suffix.lower())


def _save(fig, args: argparse.Namespace) -> Path:
    from slungload.plots.flight import save_figure

    return save_figure(fig, _figure_path(args), dpi=args.dpi)


def _cmd_surface(args: argparse.Namespace) -> int:
    from slungload.plots.fuzzy import plot_surfaces

    _figure_path(args)
    if args.points < 3:
        raise ConfigError(f"--points must be at least 3, got {args.points}")
    engine = _load(args.tuner)
    if len(engine.inputs) != 2:
        raise ConfigError(f"{args.tuner}: a control surface needs 2 inputs")
    with figures_as_asked(args):
        fig = plot_surfaces(engine, points=args.points)
    print(f"wrote {_save(fig, args)}")
    return 0


def _cmd_sets(args: argparse.Namespace) -> int:
    from slungload.plots.fuzzy import plot_sets

    engine = _load(args.tuner)
    with figures_as_asked(args):
        fig = plot_sets(engine)
    print(f"wrote {_save(fig, args)}")
    return 0


def _cmd_eval(args: argparse.Namespace) -> int:
    engine = _load(args.tuner)
    if len(args.values) != len(engine.inputs):
        raise ConfigError(
            f"eval needs {len(engine.inputs)} values ({', '.join(engine.input_names)}), "
            f"got {len(args.values)}"
        )
    out = engine.evaluate(list(args.values))
    for name in engine.output_names:
        print(f"{name} = {float(out[name]):.12g}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``fuzzy`` command and its subcommands to ``sub``."""
    p = sub.add_parser("fuzzy", help="the fuzzy gain tuner: export .fis, plot surfaces and sets")
    p.set_defaults(handler=lambda args: (p.print_help(), 0)[1])
    fsub = p.add_subparsers(dest="fuzzy_command", metavar="SUBCOMMAND")
    tuner_help = "tuner file (.toml as slungload/data/paper_tuner.toml, or MATLAB .fis); "
    tuner_help += "default: the paper's tuner"

    e = fsub.add_parser("export", help="write the tuner as a MATLAB .fis (or .toml) file")
    e.add_argument("output", help="file to write, e.g. paper.fis")
    e.add_argument("--tuner", help=tuner_help)
    e.set_defaults(handler=_cmd_export)

    s = fsub.add_parser("surface", help="figure of the control surfaces dK(e, ec)")
    s.add_argument("output", help="figure file to write (.png, .pdf or .svg)")
    s.add_argument("--tuner", help=tuner_help)
    s.add_argument("--points", type=int, default=61, help="grid points per input (default 61)")
    add_figure_options(s)
    s.set_defaults(handler=_cmd_surface)

    m = fsub.add_parser("sets", help="figure of the membership functions")
    m.add_argument("output", help="figure file to write (.png, .pdf or .svg)")
    m.add_argument("--tuner", help=tuner_help)
    add_figure_options(m)
    m.set_defaults(handler=_cmd_sets)

    v = fsub.add_parser("eval", help="evaluate the tuner at one point and print the outputs")
    v.add_argument("values", type=float, nargs="+", help="input values in order (e ec)")
    v.add_argument("--tuner", help=tuner_help)
    # argparse takes "-1e-3" for an option (its pattern knows no exponent); no option
    # of eval looks like a number, so every number is a value
    v._negative_number_matcher = NEGATIVE_NUMBER
    v.set_defaults(handler=_cmd_eval)
