"""The ``lqgltr`` command line: ``init`` a study file; ``design``, ``simulate``, ``report``, ``sweep`` and ``calibrate`` a study.

Every command reads a study YAML (:mod:`lqgltr.config`), validates all of it before doing any
work, and writes its files through :func:`lqgltr._io.atomic_output_dir`, so a failed run leaves
the output directory as it was. Exit codes:

* 0 — success;
* 2 — invalid config or argument (unknown key, bad YAML, wrong shape, unstabilizable plant,
  missing file, ...): one line ``lqgltr: error: <field>: <what is wrong>`` on stderr, nothing
  written;
* 1 — an unexpected internal error: one line on stderr (the traceback only with ``--debug``).

See ``docs/cli.md``.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import math
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from lqgltr import __version__, campaign, mission, report  # lazy packages: loaded by their command
from lqgltr import config as study_config
from lqgltr._atomic import output_target
from lqgltr._blas import pinned_blas
from lqgltr._io import (
    CANONICAL_DIGITS,
    atomic_create_text,
    atomic_output_dir,
    atomic_write_bytes,
    figure_bytes,
    read_json_object,
    silence_stdout,
    write_json,
    write_npz,
)
from lqgltr._lazy import lazy_module
from lqgltr._paths import resolve_in_study_folder
from lqgltr._text import EscapingWriter, text_table
from lqgltr.errors import InputError
from lqgltr.study_checks import check_mission
from lqgltr.study_template import study_template

if TYPE_CHECKING:
    from lqgltr.report.figure_step import DrawPool

# python-control, scipy and matplotlib: not needed for --help, --version or a refused argument
study = lazy_module("lqgltr.study")
plots = lazy_module("lqgltr.analysis.plots")
report_render = lazy_module("lqgltr.report.render")
fidelity = lazy_module("lqgltr.fidelity.run")
fidelity_config = lazy_module("lqgltr.fidelity.config")
figure_step = lazy_module("lqgltr.report.figure_step")
robust_study = lazy_module("lqgltr.robust_study")

__all__ = ["COMMANDS", "Command", "UsageError", "build_parser", "command", "main"]

PROG = "lqgltr"

#: Significant digits of the floats in design.json: the canonical digits (lqgltr._io), which keep
#: the file identical across BLAS kernels and CPUs that differ only in the last bits.
DESIGN_JSON_DIGITS = CANONICAL_DIGITS
#: Entries of a matrix below this fraction of its largest entry are written as 0 (round-off).
DESIGN_JSON_CLEAN = 1e-12


class UsageError(InputError):
    """A bad command-line argument; ``argument`` is the option or positional (``--runs``,
    ``CONFIG``), ``str(err)`` is ``"<argument>: <what is wrong>"``."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that raises typed errors instead of printing usage and exiting.

    Argument errors surface as :class:`argparse.ArgumentError` (``exit_on_error=False``), which
    carries the argument's name; :func:`parse_args` turns them, missing required arguments and
    unrecognized ones into :class:`UsageError` from argparse's structured data. The only
    messages argparse still formats itself (an ambiguous abbreviation) arrive here and are
    reported whole, on the ``arguments`` argument.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("exit_on_error", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        raise UsageError("arguments", message)


def _positive_int(name: str) -> Callable[[str], int]:
    def conv(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
        return v

    conv.__name__ = name
    return conv


def _seed(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {v}")
    return v


# --------------------------------------------------------------------------- command registry
@dataclass(frozen=True)
class Command:
    """A subcommand: its name, one-line help, its arguments and the function that runs it.

    ``arguments`` adds the command's arguments to its subparser; ``run`` takes the parsed
    namespace and returns the exit code. ``study`` commands take the ``CONFIG`` positional,
    ``--out`` and ``--debug`` before their own arguments.
    """

    name: str
    help: str
    run: Callable[[argparse.Namespace], int]
    arguments: Callable[[argparse.ArgumentParser], None] | None = None
    study: bool = True


#: The subcommands in ``--help`` order; add one with :func:`command`.
COMMANDS: dict[str, Command] = {}


def command(name: str, help: str, arguments: Callable[[argparse.ArgumentParser], None] | None = None,
            *, study: bool = True) -> Callable[[Callable[[argparse.Namespace], int]], Callable[[argparse.Namespace], int]]:
    """Register the decorated function as the subcommand ``name`` (see :class:`Command`)."""

    def register(run: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
        if name in COMMANDS:
            raise ValueError(f"name: command {name!r} is already registered")
        COMMANDS[name] = Command(name, help, run, arguments, study)
        return run

    return register


def _out_path(text: str) -> Path:
    """``--out``: a path; the empty string is refused (``Path("")`` would mean the working directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("empty path; give a directory (use . for the working directory)")
    return Path(text)


def _study_arguments(p: argparse.ArgumentParser) -> None:
    config = p.add_argument("config", metavar="CONFIG", help="study YAML file")
    config.required = False  # checked by parse_args, so that a missing CONFIG is a UsageError
    p.add_argument("--out", metavar="DIR", type=_out_path, default=None,
                   help="output directory (default: reports/<study name>/)")


def build_parser() -> argparse.ArgumentParser:
    """The ``lqgltr`` argument parser (one subparser per registered :data:`COMMANDS` entry)."""
    parser = _Parser(prog=PROG, description="LQG/LTR design, analysis, mission simulation and reports.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help)
        if cmd.study:
            _study_arguments(p)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show tracebacks of internal errors")
        if cmd.arguments is not None:
            cmd.arguments(p)
    return parser


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    """Parse ``argv``; every problem is a :class:`UsageError` naming the argument.

    Raises
    ------
    SystemExit
        For ``--help`` and ``--version`` (code 0).
    UsageError
        Missing command or ``CONFIG``, an unrecognized argument, or a bad value.
    """
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(list(argv))
    except argparse.ArgumentError as exc:
        raise UsageError(exc.argument_name or "arguments", exc.message) from None
    if args.command is None:
        raise UsageError("COMMAND", "required argument is missing")
    if COMMANDS[args.command].study and getattr(args, "config", None) is None:
        raise UsageError("CONFIG", "required argument is missing")
    if extra:
        raise UsageError(extra[0], "unrecognized argument")
    return args


def _load_and_design(args: argparse.Namespace, subdir: str = "", check: Any = None, *,
                     margins: bool = True) -> tuple[Any, Path, Any]:
    """Load the study, check ``--out`` (default ``reports/<study>/<subdir>``) and whatever ``check``
    validates, then design every plant; every refusal comes before anything is written."""
    cfg = study_config.load_study(args.config)
    out = args.out if args.out is not None else Path("reports") / cfg.name / subdir
    if out.exists() and not out.is_dir():
        raise UsageError("--out", f"{out} exists and is not a directory")
    output_target(out, "--out")  # a dangling link or the root: refused before the design runs
    if check is not None:
        check(cfg)
    design = study.design_study(cfg) if margins else study.design_study(cfg, margins=False)
    _print_warnings(design)
    return cfg, out, design


# --------------------------------------------------------------------------- commands
def _summary(design: Any) -> str:
    rows = [("plant", "n", "m", "p", "dummy", "rho", "recovery err", "LQG err", "slowest pole")]
    for pd in design.plants:
        d = pd.data
        dummy = pd.ltr.dummy_columns
        ndummy = 0 if dummy is None else int(dummy.shape[1])
        rows.append((
            pd.name, str(d.A.shape[0]), str(d.B.shape[1]), str(d.C.shape[0]), str(ndummy),
            f"{pd.choice.rho:.3g}", f"{pd.choice.error:.3g}",
            f"{float(pd.lqg.recovery_error[0]):.3g}", _slowest_pole(pd),
        ))
    return text_table(rows, left=1)


def _slowest_pole(pd: Any) -> str:
    """The closed-loop pole nearest instability: ``Re <max Re(s)>``, or ``|z| <max |z|>`` for a
    design at a sampling rate (stable when below 0 and 1)."""
    poles = [complex(p) for p in pd.closed_loop_poles]
    if getattr(pd, "dt", None) is not None:
        return f"|z| {max(abs(p) for p in poles):.3g}"
    return f"Re {max(p.real for p in poles):.3g}"


def _signals_summary(design: Any) -> str:
    """The signal names (with units) of every plant, as the design record holds them."""
    lines = []
    for pd in design.plants:
        units = getattr(pd.data, "units", None) or (None, None, None)
        def named(names: Any, u: Any) -> str:
            u = u or [None] * len(names)
            return ", ".join(f"{n} [{x}]" if x else str(n) for n, x in zip(names, u))
        # the names the design record holds (SystemData), python-control's defaults only without them
        ins = pd.system.input_labels or pd.plant.input_labels
        outs = pd.system.output_labels or pd.plant.output_labels
        lines.append(f"{pd.name}: inputs {named(ins, units[1])}; outputs {named(outs, units[2])}")
    return "\n".join(lines)


def _margins_summary(design: Any) -> str:
    """Multiloop disk margins (skew 0) where each loop is recovered (the plant input, or the output
    for side="output" designs): target, plain LQG and LQG/LTR side by side."""
    rows = [("plant", "loop", "side", "disk alpha", "disk GM", "disk PM [deg]", "min sv(I+L)")]
    for pd in design.plants:
        for r in pd.margins.select(side=pd.ltr.side, channel="all"):
            smin = r.sigma_min_I_plus_L
            rows.append((
                pd.name, r.loop, r.side, f"{r.disk_alpha:.3g}",
                f"[{r.disk_gm_lower:.3g}, {r.disk_gm_upper:.3g}]", f"{r.disk_phase_margin:.3g}",
                "-" if smin is None or math.isnan(smin) else f"{smin:.3g}",
            ))
    return text_table(rows, left=3)


def _print_warnings(design: Any) -> None:
    for i, pd in enumerate(design.plants):
        for w in pd.warnings:
            print(f"{PROG}: warning: plants[{i}] ({pd.name}): {w}", file=sys.stderr)


def _robustness_summary(rob: Sequence[Any]) -> str:
    """Robust stability margin (1 = the declared uncertainty box), critical frequency and
    destabilizing values of the LQG/LTR loop of the plants with an ``uncertainty:`` section
    (:mod:`lqgltr.robust_study`; the report adds the target and plain LQG loops and the worst-case
    disk margins)."""
    rows = [("plant", "loop", "robust stability margin (1 = box)", "at [rad/s]", "destabilizing")]
    for r in rob:
        for lp in r.loops:
            worst = ", ".join(f"{k} {v:.4g}" for k, v in lp.destabilizing.items()) or "none found"
            rows.append((r.plant, lp.name, f"[{lp.lower:.3g}, {lp.upper:.3g}]", f"{lp.critical_frequency:.3g}", worst))
    return text_table(rows, left=2)


#: The recovery plots of ``lqgltr design``, per plant: the file-name prefix of each.
DESIGN_FIGURES = ("recovery", "rho_family")


def _design_figure(pd: Any, kind: str) -> dict[str, bytes]:
    """File name -> bytes of the plot ``kind`` (:data:`DESIGN_FIGURES`) of one plant's design
    ``pd``, PNG and SVG (:func:`lqgltr._io.figure_bytes`)."""
    if kind == "recovery":
        res, i = pd.ltr, pd.choice.index
        fig = plots.sigma_plot(res.target_system(), res.loop_system(i), res.omega, rho=float(res.rho[i]),
                               title=f"{pd.name}: target loop vs LQG/LTR at ρ = {pd.choice.rho:.3g}")
    else:
        fig = plots.rho_family_plot(pd.ltr, title=f"{pd.name}: recovery over the ρ sweep")
    return {f"{kind}_{pd.name}.{fmt}": data for fmt, data in figure_bytes(fig).items()}


def design_figures(design: Any, *, beside: bool = False) -> DrawPool[dict[str, bytes]]:
    """Start drawing the recovery plots of ``design`` (:data:`DESIGN_FIGURES` of every plant).

    They are independent, so they are drawn in forked worker processes
    (:class:`lqgltr.report.figure_step.DrawPool`: one per usable core, or
    ``LQGLTR_FIGURE_WORKERS``; ``beside``: one fewer, for the work this process does meanwhile);
    the bytes do not depend on the number of workers. Returns the pool, whose ``results()`` are
    one mapping file name -> bytes per plot; use it as a context manager.

    matplotlib is imported here, before the workers fork, so that they inherit it: this process
    needs it too (python-control, which the robust margin imports, loads it, and ``results()``
    draws the plots that no worker has started); importing it in each worker instead costs 0.4 s
    more CPU per worker.
    """
    plots.sigma_plot  # noqa: B018 -- matplotlib loaded once, before forking
    jobs = [functools.partial(_design_figure, pd, kind) for pd in design.plants for kind in DESIGN_FIGURES]
    return figure_step.DrawPool(jobs, beside=beside)


def write_design(design: Any, out: Path, robustness: Sequence[Any] = (), *,
                 figures: DrawPool[dict[str, bytes]] | None = None) -> list[str]:
    """Write ``design.json`` (with the ``robustness`` of the plants that have an uncertainty box)
    and the recovery plots of ``design`` into the directory ``out``; return the file names.

    The plots (``recovery_<plant>`` and ``rho_family_<plant>``, PNG + SVG) are those of
    ``figures``, a pool :func:`design_figures` started (then this call only collects them), or
    drawn here.
    """
    names = ["design.json"]
    data = design.to_json_dict()
    if robustness:
        data["robustness"] = [r.to_dict() for r in robustness]
    write_json(out / "design.json", data, digits=DESIGN_JSON_DIGITS, clean=DESIGN_JSON_CLEAN)
    with figures if figures is not None else design_figures(design) as pool:
        drawn = pool.results()
    for files in drawn:
        for name, content in files.items():
            atomic_write_bytes(out / name, content)
            names.append(name)
    return names


@command("design", "design every plant; write design.json and recovery plots")
def cmd_design(args: argparse.Namespace) -> int:
    """``lqgltr design CONFIG``."""
    _, out, design = _load_and_design(args)
    # the plots are drawn in worker processes while this one computes the robust margin
    with design_figures(design, beside=True) as figures:
        rob = robust_study.study_robustness(design, loops=("ltr",), disk=False)  # the report has the rest
        with atomic_output_dir(out) as stage:
            written = write_design(design, stage, rob, figures=figures)
    print(_summary(design))
    print()
    print(_signals_summary(design))
    print()
    print(_margins_summary(design))
    if rob:
        print()
        print(_robustness_summary(rob))
    print(f"wrote {', '.join(written)} to {out}")
    return 0


def _seed_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--seed", type=_seed, default=None, help=f"override the {what} seed")


@command("simulate", "run the six Table 1 missions; write results.json and trajectories.npz",
         lambda p: _seed_argument(p, "study"))
def cmd_simulate(args: argparse.Namespace) -> int:
    """``lqgltr simulate CONFIG``."""
    # Its own subdirectory by default: its results.json is not the report's (same name, other
    # content), and the report's directory is often committed.
    cfg, out, design = _load_and_design(args, "simulate", check=check_mission,  # the mission's plants, first
                                        margins=False)  # margins tables unused
    spec = cfg.mission_spec()
    seed = cfg.seed if args.seed is None else args.seed
    controllers = mission.controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant,
                                                  as_data=True)  # matrices: no python-control system built
    both = mission.run_table1_both(spec, controllers, seed)  # study plant + the other plant, same seeds
    result = both.study
    data = result.to_json_dict()
    data["seed"] = seed
    data["study"] = cfg.name
    data["plant"] = spec.plant
    data["counterpart_plant"] = both.counterpart_json()
    with atomic_output_dir(out) as stage:
        write_json(stage / "results.json", data)
        write_npz(stage / "trajectories.npz", result.trajectories)
    print(_table1_summary(data))
    print(f"on the {both.counterpart_plant} plant (same seeds, counterpart_plant in results.json):")
    print(_table1_summary(data["counterpart_plant"]))
    print(f"wrote results.json, trajectories.npz to {out}")
    return 0


def _table1_summary(res: dict) -> str:
    lines = [f"{'scenario':<11} {'current':<8} {'t_total [min]':>13}  sigma_tr per vehicle [m]"]
    for row in res.get("table1", []):
        sig = ", ".join(f"{s:.3g}" if isinstance(s, (int, float)) else "---" for s in row["sigma_tr"])
        t = row["t_total_min"]
        t_txt = f"{t:>13.3g}" if isinstance(t, (int, float)) else f"{t!s:>13}"
        lines.append(f"{row['scenario']:<11} {str(row['current']).lower():<8} {t_txt}  {sig}")
    return "\n".join(lines)


def _campaign_results(cfg: Any, config_path: Any) -> Any:
    """The configured ``report.campaign_results`` summary (relative to the study file, inside its
    folder: :mod:`lqgltr._paths`), read and checked before any work."""
    if cfg.report is None or cfg.report.campaign_results is None:
        return None
    field = "report.campaign_results"
    p = resolve_in_study_folder(cfg.report.campaign_results, config_path, field)
    summary = read_json_object(p / "summary.json" if p.is_dir() else p, field)
    if not isinstance(summary.get("campaign"), dict):
        raise UsageError(field, f"{p} is not a campaign summary of `lqgltr sweep` (no 'campaign' object)")
    return summary


def _report_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--template-dir", metavar="DIR", type=Path, default=None,
                   help="template directory overriding the built-in templates (rendered sandboxed; "
                        "unlike report.template_dir it may be outside the study file's folder)")


@command("report", "design, analyse and simulate; write the HTML + PDF report", _report_arguments)
def cmd_report(args: argparse.Namespace) -> int:
    """``lqgltr report CONFIG``."""
    loaded: dict[str, Any] = {}

    def check(cfg: Any) -> None:  # the campaign file and the template directory, before the design
        loaded.update(campaign=_campaign_results(cfg, args.config))
        report_render.resolve_template_dir(cfg, args.config, args.template_dir, argument="--template-dir")
        if cfg.mission is not None:  # the report flies the mission of a mission: section
            check_mission(cfg)

    cfg, out, design = _load_and_design(args, check=check)
    campaign_src = loaded.get("campaign")
    if campaign_src is None and (cfg.report is None or cfg.report.campaign_results is None):
        # the default output of `lqgltr sweep` is <report dir>/campaign/
        cand = out / "campaign" / "summary.json"
        if cand.is_file() and not any((out / n).is_file() for n in ("campaign.json", "summary.json")):
            campaign_src = cand
    artifacts = report.build_report(cfg, out, design=design, campaign=campaign_src, config_path=Path(args.config),
                                    existing=out, template_dir=args.template_dir)
    print(f"wrote {', '.join(str(p) for p in artifacts)} to {out}")
    return 0


def _sweep_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", type=_positive_int("runs"), default=None, help="Monte Carlo runs per case")
    _seed_argument(p, "campaign")
    p.add_argument("--scheduler", metavar="ADDR", default=None,
                   help="address of a running Dask scheduler (default: local workers)")


@command("sweep", "Monte Carlo / robustness campaign, locally or on Dask", _sweep_arguments)
def cmd_sweep(args: argparse.Namespace) -> int:
    """``lqgltr sweep CONFIG``."""

    def check(cfg: Any) -> None:
        if args.runs is not None and args.runs < 2:
            raise UsageError("--runs", f"must be >= 2 (a confidence interval needs two runs), got {args.runs}")
        check_mission(cfg)  # the campaign flies the mission's plants: check them before the design

    # refusals (including the design's) surface before the campaign directory is created
    cfg, out, design = _load_and_design(args, "campaign", check)
    result = campaign.run_campaign(cfg, runs=args.runs, seed=args.seed, out_dir=out, scheduler=args.scheduler,
                                   design=design, study=campaign.StudyFunctions.of_study(study))
    print(result.summary())
    print(f"campaign written to {out}")
    return 0


def _init_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", metavar="NAME", help="study name (letters, digits, _ . -)")
    p.add_argument("--out", metavar="FILE", type=_out_path, default=None, help="file to write (default: NAME.yaml)")


@command("init", "write a commented study YAML template to fill in", _init_arguments, study=False)
def cmd_init(args: argparse.Namespace) -> int:
    """``lqgltr init NAME``: write the commented study template (:func:`lqgltr.study_template.study_template`)."""
    text = study_template(args.name)
    out = args.out if args.out is not None else Path(f"{args.name}.yaml")
    if out.exists():
        raise UsageError("--out", f"{out} exists; not overwriting it")
    if not out.parent.is_dir():
        raise UsageError("--out", f"directory {out.parent} does not exist")
    atomic_create_text(out, text)  # FileExistsError (exit 2) if another writer created it meanwhile
    print(f"wrote {out}: fill in the plant, then `lqgltr design {out}`")
    return 0


def _calibrate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--refit", action="store_true", help="fit even when calibration.fitted pins the values")


@command("calibrate", "test the causes of each paper claim, fit the calibration: section, predict the other "
         "claims; write fidelity.json", _calibrate_arguments)
def cmd_calibrate(args: argparse.Namespace) -> int:
    """``lqgltr calibrate CONFIG`` (docs/reproduction.md)."""
    # the calibration section and its claim set are checked before the design and any mission
    cfg, out, design = _load_and_design(args, "fidelity", lambda c: (fidelity.check_study(c), check_mission(c)))
    result = fidelity.run_fidelity(cfg, design, refit=args.refit)
    with atomic_output_dir(out) as stage:
        write_json(stage / "fidelity.json", result.to_json_dict(), digits=fidelity_config.JSON_DIGITS)
    print(_calibration_summary(result))
    print(f"wrote fidelity.json to {out}")
    return 0


def _calibration_summary(result: Any) -> str:
    cal = result.calibration
    lines = [f"{sum(r.verdict == 'reproduces' for r in result.values.values())} of {len(result.claims)} claims "
             f"reproduce ({result.simulated_runs} missions simulated)"]
    if cal is None:
        return lines[0]
    rows = [("parameter", "baseline", "fitted")] + [(n, f"{cal.baseline[n]:.6g}", f"{cal.fitted[n]:.6g}") for n in cal.names]
    lines.append(text_table(rows, left=1))
    lines.append(f"held-out claims: {cal.n_predicted}; mean |ln(ours/paper)| baseline {cal.distance_baseline:.3g}, "
                 f"calibrated {cal.distance_fitted:.3g}; reproduced {cal.reproduced_baseline} -> {cal.reproduced_fitted}; "
                 f"calibrated model {'closer' if cal.closer else 'NOT closer'} to the paper")
    if not cal.pinned:
        pins = ", ".join(f"{n}: {cal.fitted[n]:.6g}" for n in cal.names)
        lines.append(f"pin the fit in the study with  calibration.fitted: {{{pins}}}")
    return "\n".join(lines)


def _one_line(text: Any) -> str:
    return " ".join(str(text).split())


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like :class:`KeyboardInterrupt` for SIGINT, so that the
    same clean-up runs (the output stage removed, workers shut down)."""


def _on_sigterm(signum: int, frame: Any) -> None:
    raise Terminated


@contextlib.contextmanager
def _escaped_output() -> Iterator[None]:
    """Within the block, stdout and stderr escape control characters (:class:`EscapingWriter`)."""
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = EscapingWriter(out), EscapingWriter(err)
    try:
        yield
    finally:
        sys.stdout, sys.stderr = out, err


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` (main thread only; restored after)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _fail(code: int, message: str, debug: bool) -> int:
    if debug:
        traceback.print_exc()
    print(f"{PROG}: {message}", file=sys.stderr)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lqgltr`` console script; returns the exit code.

    * 0: success (also ``--help`` / ``--version``);
    * 2: an :class:`~lqgltr.errors.InputError` (bad argument, invalid config, a refused design,
      a resource limit) or an :class:`OSError` of the environment (missing or unwritable
      files, a full disk): one line ``lqgltr: error: <field>: <reason>``;
    * 1: anything else, an internal error: one line, the traceback only with ``--debug``;
    * 130: interrupted (SIGINT); 143: terminated (SIGTERM), after the same clean-up;
    * 141: stdout was closed by its reader (``| head``), after the command's files were written.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    with _escaped_output():
        return _main(argv)


def _one_line_warning(message: Any, category: Any, filename: str, lineno: int, line: str | None = None) -> str:
    """A warning as the CLI prints it: one line ``lqgltr: warning: <message>``."""
    return f"{PROG}: warning: {_one_line(message)}\n"


def _main(argv: list[str]) -> int:
    debug = "--debug" in argv
    if not debug:
        warnings.formatwarning = _one_line_warning
    try:
        try:
            args = parse_args(argv)
        except SystemExit as exc:  # --help / --version
            return int(exc.code or 0)
        with _sigterm_raises(), pinned_blas():  # same bits whatever OPENBLAS_NUM_THREADS says (lqgltr._blas)
            return COMMANDS[args.command].run(args)
    except InputError as exc:
        return _fail(2, f"error: {_one_line(exc)}", debug)
    except BrokenPipeError:  # the reader of stdout left (``lqgltr design ... | head``): quiet, as cat does
        silence_stdout()
        return 128 + 13  # the shell's status of a process ended by SIGPIPE
    except OSError as exc:
        target = getattr(exc, "filename", None)
        msg = f"output: {target}: {_one_line(exc.strerror or exc)}" if target else f"output: {_one_line(exc)}"
        return _fail(2, f"error: {msg}", debug)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print(f"{PROG}: terminated", file=sys.stderr)
        return 128 + 15
    except Exception as exc:  # noqa: BLE001 - the edge: one line, no traceback unless --debug
        return _fail(1, f"internal error: {type(exc).__name__}: {_one_line(exc)}"
                        + ("" if debug else " (rerun with --debug for the traceback)"), debug)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
