"""The `pantors` command."""

# This module imports nothing heavy at its top: `import pantors.cli` (the console script's first
# line) stays a few milliseconds, and main() imports the rest where a Ctrl-C is handled.
from __future__ import annotations

import contextlib
import importlib
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

from ..errors import InputError

if TYPE_CHECKING:
    import argparse
    from pathlib import Path

#: Exit status after Ctrl-C, as a shell reports a command ended by SIGINT (128 + 2).
EXIT_INTERRUPTED = 130
#: Exit status of a usage error (argparse's own).
EXIT_USAGE = 2
#: Exit status when the work was done but its result could not be written, or a check failed.
EXIT_FAILED = 1
#: How long `pantors batch --dask` waits for the scheduler [s].
DASK_TIMEOUT = 5.0
#: The start-up `pantors run`'s figure leaves out [s], as `pantors reproduce`'s figures do.
FIGURE_START = 0.5

_T = TypeVar("_T")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `pantors`: 0 on success, 2 on bad input (a one-line message, no
    traceback), 130 after Ctrl-C at any moment, imports included."""
    parser = None
    _redeliver_swallowed_interrupts()
    try:
        with _warnings_on_one_line():
            with _interrupts_held():
                _import_core()
                parser = _parser()
                args = parser.parse_args(argv)
                for module in _MODULES[args.command]:
                    with contextlib.suppress(ImportError):  # said by the command if needed
                        importlib.import_module(module)
            return _run(args)
    except KeyboardInterrupt:
        print("pantors: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except InputError as err:
        if parser is not None:
            parser.print_usage(sys.stderr)
        print(f"pantors: error: {err}", file=sys.stderr)
        return EXIT_USAGE


#: The modules each command uses, imported by main() while a Ctrl-C is held.
_MODULES = {
    "reproduce": ("pantors.reports.reproduce", "pantors.fe.reproduce", "pantors.reports.plots",
                  "tqdm.auto"),
    "montecarlo": ("pantors.studies.montecarlo", "pantors.reports.reproduce",
                   "pantors.reports.plots", "tqdm.auto"),
    "run": ("pantors.model.scenario", "pantors.model.simulate", "pantors.reports.en50367",
            "pantors.reports.plots"),
    "batch": ("pantors.model.files", "pantors.studies.study", "pantors.reports.plots", "pandas",
              "tqdm.auto"),
    "study": ("pantors.studies.faultstudy", "pantors.studies.sampling",
              "pantors.studies.catenary", "pantors.reports.plots",
              "pandas", "tqdm.auto", "cvxpy"),
    "validate": ("pantors.fe.en50318", "pantors.fe", "pantors.fe.sensitivity",
                 "pantors.reports.plots", "pandas"),
    "calibrate": ("pantors.fe.calibrate", "pantors.fe", "pandas"),
}


@contextlib.contextmanager
def _interrupts_held() -> Iterator[None]:
    """A Ctrl-C inside the block is held until the block ends, then raised as a
    KeyboardInterrupt. Inside an import an interrupt can surface as another error (numpy's
    ImportError, a RuntimeError from ``__set_name__``, a panic of the core's start-up), so the
    command imports what it needs in such a block."""
    import signal

    caught: list[int] = []
    try:
        previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    except ValueError:  # not the main thread, which alone receives signals
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _redeliver_swallowed_interrupts() -> None:
    """Python drops an exception raised where it cannot propagate (a weakref callback of the
    import machinery's module locks, a ``__del__``), printing "Exception ignored": a Ctrl-C
    landing there would be lost and the command would run on to its end. From here on such a
    KeyboardInterrupt raises SIGINT again from a helper thread (raised here, inside the hook,
    it would be dropped in turn), so it surfaces at the next line of ordinary code."""
    import signal
    import threading

    previous = sys.unraisablehook

    def hook(unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            threading.Thread(target=signal.raise_signal, args=(signal.SIGINT,),
                             daemon=True).start()
            return
        previous(unraisable)

    sys.unraisablehook = hook


def _import_core() -> None:
    """numpy, then the core (whose module start-up imports numpy itself)."""
    import numpy  # noqa: F401

    from .. import _core  # noqa: F401


@contextlib.contextmanager
def _warnings_on_one_line() -> Iterator[None]:
    """Warnings print as one line, ``pantors: warning: ...``, without the source line a
    command's user has no use for."""
    import warnings

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: object = None, line: str | None = None) -> None:
        print(f"pantors: warning: {message}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


def _read(what: str, path: Path, read: Callable[[Path], _T]) -> _T:
    """`read(path)`, with a file that cannot be read refused in one line naming it."""
    try:
        return read(path)
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise InputError(what, str(path), f"cannot read the {what} file {path}: "
                         f"{reason}") from None


def _parser() -> argparse.ArgumentParser:
    import argparse
    from pathlib import Path

    from .. import __version__

    parser = argparse.ArgumentParser(prog="pantors", description=__doc__)
    parser.add_argument("--version", action="version", version=f"pantors {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="run Section 4 of the paper with baselines; write "
                         "figures and a metrics table")
    rep.add_argument("--out", type=Path, default=Path("reproduce-out"),
                     help="output directory (default: ./reproduce-out)")
    rep.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    rep.add_argument("--seeds", type=int, default=50, help="noise seeds of the spread (median, "
                     "5-95 %%) beside the seed's tables (default 50; 0: none)")
    rep.add_argument("--catenary", default="lumped", metavar="lumped|fe|FILE",
                     help="the catenary: the paper's lumped one (default), or a finite-element "
                     "one with the fault moved into the run: 'fe' (the bundled simple_55m, 10 "
                     "spans), a bundled name or a catenary TOML file")
    rep.add_argument("--sample-rate", type=float, default=None, metavar="HZ",
                     help="run the controllers as sampled firmware at HZ (its period a whole "
                     "number of the paper's step dt = 5e-5 s: 20 kHz divided by a whole "
                     "number, e.g. 1000); default: continuously, as the paper")
    rep.add_argument("--delay", type=float, default=None, metavar="MS",
                     help="with --sample-rate: from a sample to its command acting [ms], a "
                     "whole number of steps (default 0)")
    rep.add_argument("--precision", choices=["f64", "f32"], default=None,
                     help="with --sample-rate: what the firmware computes in (default f64)")
    rep.add_argument("--adc-bits", type=int, default=None, metavar="N",
                     help="with --sample-rate: every signal read through an N-bit ADC over "
                     "its span (Sensors.adc); default: exact readings")
    rep.add_argument("--start", choices=["paper", "operating-point"], default=None,
                     help="where the runs start: the paper's x0 = [0, 0, 0, 0, 1] (default; "
                     "no sampled adaptive FTC survives it) or the closed loop's static "
                     "operating point (lumped catenary only)")
    rep.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    mc = sub.add_parser("montecarlo", help="the paper scenario over many noise seeds (and "
                        "optionally random plants) for the adaptive FTC and the baselines")
    mc.add_argument("--runs", type=int, default=50, help="runs per controller (default 50)")
    mc.add_argument("--seed", type=int, default=0,
                    help="the Monte Carlo's seed: run i draws its noise seed (and plant) from "
                    "SeedSequence(seed, spawn_key=(i,)), as pantors.monte_carlo (default 0)")
    mc.add_argument("--spread", type=float, default=0.0,
                    help="relative spread of m1, b1, k1, m2, b2, kc0, bc0 (e.g. 0.1 = +/-10 %%)")
    mc.add_argument("--t-end", type=float, default=20.0, help="simulated time [s]")
    mc.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    mc.add_argument("--out", type=Path, default=Path("montecarlo-out"))
    mc.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    run = sub.add_parser("run", help="one scenario from a TOML file: metrics, EN 50367 and a "
                         "figure")
    run.add_argument("scenario", type=Path, help="scenario file (Scenario.to_toml())")
    run.add_argument("--out", type=Path, default=Path("run-out"))
    run.add_argument("--window", type=float, nargs=2, metavar=("T_FROM", "T_TO"),
                     help="metrics window [s] (default: the last 5 s)")
    bat = sub.add_parser("batch", help="a study from a TOML file (sweep or Monte Carlo), "
                         "metrics only, into a table")
    bat.add_argument("study", type=Path, help="study file (see pantors.model.files)")
    bat.add_argument("--out", type=Path, default=Path("study.parquet"),
                     help="the table: .parquet or .csv (default study.parquet)")
    bat.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    bat.add_argument("--resume", action="store_true",
                     help="go on from OUT.ckpt, the checkpoint of an interrupted run")
    bat.add_argument("--dask", metavar="ADDRESS", default=None,
                     help="run the chunks on the Dask cluster at ADDRESS (pantors[dask])")
    stu = sub.add_parser("study", help="the flagship studies; 'faults': where does adaptation "
                         "pay off? 'sampling': what sample rate, delay, precision and ADC does "
                         "each controller need as firmware? 'catenary': which controllers meet "
                         "EN 50367 on the FE catenary, at which speed, on how irregular wires? "
                         "'fe-control': which controllers, the paper's and ones designed for "
                         "the FE catenary, meet it with a realistic, faulty actuator, and what "
                         "limits them?")
    stu.add_argument("name", choices=["faults", "sampling", "catenary", "fe-control"])
    stu.add_argument("--out", type=Path, default=None, help="directory (default study-NAME)")
    stu.add_argument("--seeds", type=int, default=3, help="noise seeds per case (default 3)")
    stu.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    stu.add_argument("--quick", action="store_true",
                     help="a smoke run: faults, one design and two faults; sampling, three "
                     "rates, two delays, one seed; catenary, one speed, two controllers, "
                     "wires as designed and typical, one seed; fe-control, 360 km/h, the "
                     "design line, four controllers, one seed")
    stu.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    bat.add_argument("--plots", type=Path, default=None, metavar="DIR",
                     help="also write the study's figures (PNG) into DIR")
    bat.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    val = sub.add_parser("validate", help="the FE catenary model against a standard's "
                         "reference ranges; 'en50318': EN 50318:2002 at 250 and 300 km/h")
    _model_arguments(val)
    val.add_argument("--json", action="store_true", help="print JSON instead of the table")
    val.add_argument("--dt", type=float, default=None, metavar="S",
                     help="time step [s] (default: the run settings', 1e-4 s)")
    val.add_argument("--filter-phase", choices=["causal", "zero"], default="causal",
                     help="the 20 Hz filter: causal (default; about 21 ms lag) or zero-phase "
                     "(forward and back)")
    val.add_argument("--ground-spring", choices=["start", "static"], default="start",
                     help="where the pantograph's ground spring is relaxed: at its start height "
                     "(default) or at its mean static height over the analysed stretch")
    val.add_argument("--aero-uplift", type=float, default=0.0, metavar="C",
                     help="the pantograph's aerodynamic uplift coefficient [N s^2/m^2]: c v^2 "
                     "is added to its static force at each speed (default 0: none)")
    val.add_argument("--out", type=Path, default=None, metavar="DIR",
                     help="also write the table, the JSON and the figures (PNG) into DIR")
    val.add_argument("--sensitivity", action="store_true",
                     help="also run what each chosen or unverified value moves: each at its "
                     "bounds, one at a time, and the pairs of the three that move the std most "
                     "(pantors.fe.sensitivity; tornado charts into --out)")
    val.add_argument("--report-only", action="store_true",
                     help="exit 0 even when figures are out of range (default: exit 1 then)")
    cal = sub.add_parser("calibrate", help="fit at most four of the FE model's chosen values "
                         "at one speed towards a standard's range centres, and hold the other "
                         "speed out ('en50318': fitted at 250, held out at 300 km/h); not a "
                         "validation")
    _model_arguments(cal)
    cal.add_argument("--fit", default=None, metavar="PATHS",
                     help="comma-separated chosen values to fit, at most four (default: "
                     "pantors.fe.calibrate.DEFAULT_FIT: the static force, the steady arm's mass "
                     "and stiffness, the damping ratio)")
    cal.add_argument("--out", type=Path, default=None, metavar="DIR",
                     help="also write the report, calibration.md, into DIR")
    return parser


def _model_arguments(p: argparse.ArgumentParser) -> None:
    """The standard and the FE model a validation or a calibration runs: --catenary,
    --pantograph, --element-length."""
    p.add_argument("standard", choices=["en50318"])
    p.add_argument("--catenary", default="simple_55m", metavar="FILE",
                   help="catenary TOML file, or a bundled name (default simple_55m)")
    p.add_argument("--pantograph", default="en50318_2002", metavar="FILE",
                   help="pantograph TOML file, or a bundled name (default en50318_2002)")
    p.add_argument("--element-length", type=float, default=None, metavar="M",
                   help="largest element [m] (default: the catenary file's)")


def _run_calibrate(args: argparse.Namespace) -> int:
    from .. import fe
    from ..fe.calibrate import DEFAULT_FIT, calibrate

    fit = DEFAULT_FIT if args.fit is None else tuple(p.strip() for p in args.fit.split(","))
    cat = fe.catenary(args.catenary)
    if args.element_length is not None:
        cat = cat.replace(element_length=args.element_length, why="calibrate --element-length")
    print(f"pantors calibrate en50318: catenary {cat.name}, pantograph {args.pantograph}, "
          f"fitting {', '.join(fit)} at 250 km/h, holding 300 km/h out ...", file=sys.stderr,
          flush=True)
    result = calibrate(cat, args.pantograph, fit=fit)
    text = result.markdown()
    print(text)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "calibration.md").write_text(text)
        print(f"wrote {args.out / 'calibration.md'}", file=sys.stderr)
    return 0


def _run_validate(args: argparse.Namespace) -> int:
    from .. import fe
    from ..fe import en50318
    from ..reports import plots

    cat, panto = fe.catenary(args.catenary), fe.pantograph(args.pantograph)
    # With --json stdout holds the JSON alone; everything else goes to stderr.
    log = sys.stderr if args.json else sys.stdout
    print(f"pantors validate en50318: catenary {cat.name}, pantograph {panto.name}, 250 and "
          "300 km/h ...", file=sys.stderr, flush=True)
    val = en50318.validate(cat, panto, element_length=args.element_length, dt=args.dt,
                           filter_phase=args.filter_phase, aero_uplift=args.aero_uplift,
                           ground_spring=args.ground_spring, progress=True)
    print(val.to_json() if args.json else val.markdown())
    # The elasticity under the force the pantograph presses with at rest.
    el = fe.span_elasticity(val.catenary, float(val.pantograph.values["static_force"]))
    statics = el.summary(val.catenary)
    print(statics, file=log)
    if args.out is None:
        if args.sensitivity:
            _run_sensitivity(val, None, log)
        return _validation_status(val, args.report_only)
    args.out.mkdir(parents=True, exist_ok=True)
    files = [args.out / "en50318.md", args.out / "en50318.json",
             args.out / "contact_force.png", args.out / "elasticity.png"]
    files[0].write_text(val.markdown() + "\n\n" + statics + "\n")
    files[1].write_text(val.to_json() + "\n")
    plots.plt.close(plots.plot_en50318_contact_force(val, files[2]))
    plots.plt.close(plots.plot_elasticity(el, files[3]))
    if args.sensitivity:
        files += _run_sensitivity(val, args.out, log)
    print(f"wrote {', '.join(str(f) for f in files)}", file=log)
    return _validation_status(val, args.report_only)


def _run_sensitivity(val: Any, out: Path | None, log: Any) -> list[Path]:
    """`pantors validate --sensitivity`: the sensitivity study on the validation's model; its
    tables to `log` (and sensitivity.md in `out`), its tornado charts into `out`."""
    from ..fe import sensitivity

    print("pantors validate: sensitivity of each chosen or unverified value ...",
          file=sys.stderr, flush=True)
    result = sensitivity.run_sensitivity(val.catenary, val.pantograph,
                                         [s.speed_kmh for s in val.speeds.values()],
                                         run_settings=val.run_settings, progress=True)
    text = result.markdown()
    print(text, file=log)
    if out is None:
        return []
    (out / "sensitivity.md").write_text(text)
    return [out / "sensitivity.md", *sensitivity.plot_tornado(result, out)]


def _validation_status(val: Any, report_only: bool) -> int:
    """0 if every figure with a range lies in it (or with --report-only), else 1, said in a
    line on stderr."""
    verdicts = [ok for s in val.speeds.values() if (r := s.in_range) is not None
                for ok in r.values()]
    out = verdicts.count(False)
    if out == 0:
        return 0
    print(f"pantors validate: {out} of {len(verdicts)} figures out of range"
          + (" (--report-only: exit 0)" if report_only else " (exit 1; --report-only exits 0)"),
          file=sys.stderr)
    return 0 if report_only else EXIT_FAILED


def _run_one(args: argparse.Namespace) -> int:
    from .. import _checks as check
    from ..model.scenario import Scenario
    from ..model.simulate import simulate
    from ..reports import plots

    sc = _read("scenario", args.scenario, Scenario.from_toml)
    a, b = args.window if args.window else (max(0.0, sc.t_end - 5.0), sc.t_end)
    a, b = check.window(a, b, field="--window", t_end=sc.t_end, run="the scenario")
    res = simulate(sc)
    args.out.mkdir(parents=True, exist_ok=True)
    m = res.metrics(a, b)
    # The start-up from x0 (the paper's frame 1 m off by default) would set the figure's scale;
    # an FE passage starts at rest in the static state instead.
    t_min = FIGURE_START if sc.t_end > 2 * FIGURE_START and sc.catenary is None else 0.0
    trimmed = (f"; the first {t_min:g} s (start-up from x0 = "
               f"[{', '.join(f'{v:g}' for v in sc.x0)}]) not shown" if t_min else "")
    text = (f"# pantors run {args.scenario}\n\nmetrics over {a:g}-{b:g} s: {m}\n\n"
            + res.assess_en50367(a, b).markdown() + "\n\n"
            + f"Figure: contact_force.png{trimmed}.\n")
    (args.out / "metrics.md").write_text(text)
    fig = plots.plot_contact_force({str(args.scenario.name): res}, args.out / "contact_force.png",
                                   t_min=t_min,
                                   title=f"Contact force, {args.scenario.name}{trimmed}")
    plots.plt.close(fig)
    print(text)
    print(f"wrote {args.out / 'metrics.md'} and {args.out / 'contact_force.png'}")
    return 0


def _window_text(name: str, w: Any) -> str:
    """A study window as the batch command prints it: a time window [s] or a stretch [m]."""
    if isinstance(w, tuple):
        return f"{name} {w[0]:g}-{w[1]:g} s"
    return f"{name} {w.x_from:g}-{w.x_to:g} m"


def _run_batch(args: argparse.Namespace) -> int:
    from .. import _checks as check
    from ..model.files import study_from_toml
    from ..studies.study import batch_metrics

    # Everything that can be refused is refused before the study runs.
    out = args.out
    if out.suffix not in (".parquet", ".csv"):
        raise InputError("--out", str(out), f"--out must end in .parquet or .csv, got {out}")
    if out.suffix == ".parquet":
        try:
            with _interrupts_held():
                import pyarrow  # noqa: F401
        except ImportError:
            raise InputError("--out", str(out), f"--out {out}: writing Parquet needs pyarrow, "
                             "which is not installed (pip install 'pantors[parquet]'); or "
                             f"write CSV: --out {out.with_suffix('.csv')}") from None
    if out.is_dir():
        raise InputError("--out", str(out), f"--out {out} is a directory; give a file name")
    study = _read("study", args.study, study_from_toml)
    for name, w in study.windows.items():  # batch_metrics checks every scenario's t_end
        if isinstance(w, tuple):
            check.window(*w, field=f"windows.{name}", t_end=study.base.t_end,
                         run="the study's [scenario]")
    ckpt = out.with_name(out.name + ".ckpt")
    if ckpt.exists() and not args.resume:
        raise InputError("--resume", str(ckpt), f"{ckpt} holds the finished part of an "
                         f"earlier run that did not write {out}: pass --resume to go on from "
                         "it, or delete it")
    client = _dask_client(args.dask) if args.dask else None
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        print(f"pantors batch: {len(study.scenarios)} scenarios, windows "
              + ", ".join(_window_text(k, w) for k, w in study.windows.items()),
              flush=True)
        table = batch_metrics(study.scenarios, study.windows, workers=args.workers,
                              executor=None if client is None else client.get_executor(),
                              progress=not args.no_progress, checkpoint=ckpt)
    finally:
        if client is not None:
            client.close()
    try:
        if out.suffix == ".csv":
            table.to_pandas().to_csv(out, index=False)
        else:
            table.to_parquet(out)
    except (OSError, ImportError) as err:
        print(f"pantors: error: the study ran ({len(table)} scenarios) but its table could not "
              f"be written to {out}: {err}. Its rows are kept in {ckpt}: the same command with "
              "--resume writes the table without running the study again", file=sys.stderr)
        return EXIT_FAILED
    ckpt.unlink()
    print(f"wrote {len(table)} rows to {out}")
    plots_dir = args.plots or study.output.get("plots")
    if plots_dir:
        files = table.plot(plots_dir)
        print(f"wrote {len(files)} figures to {plots_dir}")
    return 0


def _dask_client(address: str) -> Any:
    """A client of the Dask scheduler at `address`, or a refusal within DASK_TIMEOUT s."""
    try:
        with _interrupts_held():
            import distributed
    except ImportError:
        raise InputError("--dask", address, "--dask needs distributed: pip install "
                         "'pantors[dask]'") from None
    try:
        return distributed.Client(address, timeout=DASK_TIMEOUT)
    except Exception as err:  # noqa: BLE001 - whatever the address gives back, it is no scheduler
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise InputError("--dask", address, f"--dask {address}: no Dask scheduler to use there "
                         f"({type(err).__name__}: {reason}; waited at most {DASK_TIMEOUT:g} s)"
                         ) from None


#: The fields the library refuses a reproduce variant by, and the option each comes from.
_VARIANT_OPTIONS = {"sampling.period": "--sample-rate", "sampling.delay": "--delay",
                    "bits": "--adc-bits", "start": "--start"}


@contextlib.contextmanager
def _as_reproduce_options(args: argparse.Namespace, dt: float, step: str) -> Iterator[None]:
    """The library's refusals of reproduce's variant (``_VARIANT_OPTIONS``) said by the option
    the user wrote; `dt` [s] is the step the sampling must fit, `step` says which it is."""
    try:
        yield
    except InputError as err:
        option = _VARIANT_OPTIONS.get(err.field)
        if option is None:
            raise
        reason = str(err)
        if option == "--sample-rate":
            rate = args.sample_rate
            given = f"{rate:g}"
            reason = _of_step(reason.replace(err.field, f"its period 1/{rate:g} s", 1), step)
            if "whole number" in reason:
                examples = ", ".join(f"{1.0 / (n * dt):g}" for n in (2, 4, 10, 20))
                reason += (f"; a rate must be {1.0 / dt:g} Hz divided by a whole number, e.g. "
                           f"{examples} or {1.0 / (40 * dt):g}")
        elif option == "--delay":
            given = f"{args.delay:g}"
            reason = _of_step(reason.replace(err.field, f"the delay {args.delay:g} ms", 1),
                              step)
            if "whole number" in reason:
                reason += f"; a delay must be a whole number of {1e3 * dt:g} ms"
        elif option == "--adc-bits":
            given = str(args.adc_bits)
            reason = reason.replace(err.field, "the ADC's bits", 1)
        else:
            given = str(args.start)
        raise InputError(option, err.value, f"{option} {given}: {reason}") from None


def _of_step(reason: str, step: str) -> str:
    """The core's "... steps dt = ..." said as `step`'s ("... the paper's steps dt = ...")."""
    return (reason.replace("steps dt", f"{step}s dt", 1) if "steps dt" in reason
            else f"{reason} ({step})")


def _reproduce_variant(args: argparse.Namespace) -> Any:
    """The ``RunVariant`` of reproduce's --sample-rate, --delay, --precision, --adc-bits and
    --start (None: the paper's runs), each refused naming its option."""
    import math

    from ..model.paper import PAPER_DT
    from ..model.sampling import Sampling, Sensors
    from ..reports.reproduce import RunVariant

    if args.catenary != "lumped" and args.start is not None:
        raise InputError("--start", args.start, f"--start does not apply to --catenary "
                         f"{args.catenary}: the FE passage starts pressing with the reference "
                         "force, it has no x0")
    sampling = None
    if args.sample_rate is None:
        for option, value in (("--delay", args.delay), ("--precision", args.precision),
                              ("--adc-bits", args.adc_bits)):
            if value is not None:
                raise InputError(option, value, f"{option} needs --sample-rate: without it "
                                 "the controllers run continuously, as the paper's")
    else:
        rate = args.sample_rate
        if not (math.isfinite(rate) and rate > 0.0):
            raise InputError("--sample-rate", rate, "--sample-rate must be a finite number "
                             f"> 0 [Hz], got {rate:g}")
        with _as_reproduce_options(args, PAPER_DT, "the paper's step"):
            sensors = Sensors() if args.adc_bits is None else Sensors.adc(args.adc_bits)
            sampling = Sampling(1.0 / rate, delay=1e-3 * (args.delay or 0.0),
                                precision=args.precision or "f64", sensors=sensors)
    with _as_reproduce_options(args, PAPER_DT, "the paper's step"):
        variant = RunVariant(sampling, start=args.start or "paper")
    return None if variant.is_paper else variant


def _run(args: argparse.Namespace) -> int:
    if args.command == "study":
        if args.name == "sampling":
            from ..studies.sampling import run_sampling_study as run_study
        elif args.name == "catenary":
            from ..studies.catenary import run_catenary_study as run_study
        elif args.name == "fe-control":
            from ..studies.fe_control import run_fe_control_study as run_study
        else:
            from ..studies.faultstudy import run_fault_study as run_study
        out = args.out if args.out is not None else Path(f"study-{args.name}")
        table, summary = run_study(out, seeds=args.seeds, workers=args.workers,
                                   progress=not args.no_progress, quick=args.quick)
        print(summary.read_text())
        print(f"wrote {len(table)} runs to {out / 'study.csv'}, {summary} and the figures")
        return 0
    if args.command == "run":
        return _run_one(args)
    if args.command == "validate":
        return _run_validate(args)
    if args.command == "calibrate":
        return _run_calibrate(args)
    if args.command == "batch":
        return _run_batch(args)
    if args.command == "montecarlo":
        from ..reports.reproduce import paper_runs
        from ..studies.montecarlo import run_monte_carlo, write_monte_carlo

        scenarios = paper_runs()
        base = next(iter(scenarios.values())).replace(t_end=args.t_end)
        window = (max(0.0, args.t_end - 5.0), args.t_end)
        t_fault = base.fault.fault_time
        if t_fault is not None and window[0] < t_fault < window[1]:
            print(f"pantors: warning: the metrics window {window[0]:g}-{window[1]:g} s "
                  f"straddles the fault at {t_fault:g} s, so it mixes the healthy and the "
                  f"faulty actuator; use --t-end >= {t_fault + 5.0:g} (or <= {t_fault:g})",
                  file=sys.stderr)
        result = run_monte_carlo(base, {k: v.controller for k, v in scenarios.items()},
                                 args.runs, window=window, seed=args.seed,
                                 params_spread=args.spread, workers=args.workers,
                                 progress=not args.no_progress)
        print(result.markdown())
        for f in write_monte_carlo(result, args.out):
            print(f"  wrote {f}")
        return 0

    variant = _reproduce_variant(args) if args.command == "reproduce" else None
    if args.command == "reproduce" and args.catenary != "lumped":
        from .. import fe
        from ..fe.reproduce import FE_FAULT_TIME, markdown_table, reproduce_fe
        from ..model.controllers import Passive
        from ..model.scenario import Scenario

        fe_dt = fe.run_settings("en50318").to_core()["dt"]  # reproduce_fe's run settings
        fe_step = _as_reproduce_options(args, fe_dt, "the FE run's step")
        if variant is not None:  # the FE run's rule, before any work: a scenario at its dt
            with fe_step:
                Scenario.paper(controller=Passive(100.0)).replace(dt=fe_dt,
                                                                  sampling=variant.sampling)
        print(f"pantors reproduce --catenary {args.catenary}: 4 passages of the FE catenary "
              "(adaptive FTC, "
              f"passive, fixed LMI gain, PI), the paper's fault from {FE_FAULT_TIME:g} s"
              + ("" if variant is None else f", {variant.sampling_label}") + " ...",
              flush=True)
        catenary = "simple_55m" if args.catenary == "fe" else args.catenary
        with _as_reproduce_options(args, fe_dt, "the FE run's step"):
            fe_out = reproduce_fe(args.out, seed=args.seed, progress=not args.no_progress,
                                  catenary=catenary, variant=variant)
        print(markdown_table(fe_out.rows))
        print(f"wrote {len(fe_out.files)} files to {args.out}/ in {fe_out.seconds:.1f} s:")
        for f in fe_out.files:
            print(f"  {f}")
        return 0

    if args.command == "reproduce":
        from ..reports.reproduce import reproduce

        print("pantors reproduce: LMI design and 8 runs of 20 s (adaptive FTC, passive, fixed "
              "LMI gain, PI; the paper's ideal actuator and a realistic one"
              + ("" if variant is None else f"; {variant.label}") + ") ...", flush=True)
        rep_out = reproduce(args.out, seed=args.seed, progress=not args.no_progress,
                            seeds=args.seeds, variant=variant)
        print((args.out / "metrics.md").read_text())
        print(f"\nwrote {len(rep_out.files)} files to {args.out}/ in {rep_out.seconds:.1f} s:")
        for f in rep_out.files:
            print(f"  {f}")
        return 0
    return 2  # pragma: no cover - argparse enforces the subcommand


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
