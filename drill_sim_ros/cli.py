"""`drill-sim`: run the paper's scenarios offline, list presets and parameters, play back and
analyse recordings, benchmark.

    drill-sim run --scenario fig10a --out fig10a.npz
    drill-sim analyze fig10a.npz --paper-figure
    drill-sim scenarios
    drill-sim params
    drill-sim sweep case3_theta_w0 --out maps/case3
    drill-sim bench
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from .analysis.lyapunov import largest_lyapunov, run_and_keep
from .analysis.motion import MotionContext, judge_motion
from .analysis.run_report import run_header, run_report
from .analysis.tracefile import check_output_path, save_trace, trace_path
from .model import layout as L
from .model.fields import FieldSpec
from .model.params import FIELD_SPECS, SimParams, parse_assignment
from .progress import ProgressBar
from .rig.settings import RIG_SPECS, RigSettings
from .scenarios import Scenario, ScenarioError, list_scenarios, load_scenario
from .sweep.command import add_sweep_parser

DEFAULT_SCENARIO = RigSettings().scenario      # the node's default: one that reproduces
MAX_STEPS = 10 ** 12                           # about a day of stepping at 100 ns/step
TWIN_DEFAULT = 0.2                             # share of the run for an automatic twin run
MIN_SAMPLES = 10                               # to judge a motion


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drill-sim", description="Virtual horizontal-well drilling rig: offline runs of "
        "the 6-DOF drill-string model (Sec. 2-5 of the paper) and its presets.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="simulate a scenario and print drilling metrics",
                         description="Simulate a preset (or YAML file), print metrics, wall "
                         "time and real-time factor, and optionally save the time series.")
    run.add_argument("--scenario", default=DEFAULT_SCENARIO,
                     help=f"preset name (see 'drill-sim scenarios') or a YAML file "
                     f"(default {DEFAULT_SCENARIO})")
    run.add_argument("--duration", type=float, help="simulated seconds (default: the "
                     "scenario's)")
    run.add_argument("--set", dest="assignments", action="append", default=[],
                     metavar="KEY=VALUE", help="override a parameter, e.g. mu_r=0.3 or "
                     "theta=5*pi/3 (repeatable; see 'drill-sim params')")
    run.add_argument("--sample-rate", type=float, default=1000.0,
                     help="samples per simulated second kept in the time series (default "
                     "1000; at most 1/dt)")
    run.add_argument("--skip", type=float, help="seconds of start-up excluded from the "
                     "metrics (default: until the motion has settled)")
    run.add_argument("--lyapunov", type=float, metavar="SECONDS",
                     help="continue the run and a twin for SECONDS to estimate the largest "
                     "Lyapunov exponent (the chaos test; default: a fifth of the run, at "
                     "least 30 s, when the motion does not repeat; 0: never)")
    run.add_argument("--out", type=Path, help="save the time series to this .npz file")
    run.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    add_units_option(run)
    sub.add_parser("scenarios", help="list the presets, one line each",
                   description="List the scenario presets: name, figure, case, duration, "
                   "whether the model reproduces the paper's claim, and the claim.")
    sub.add_parser("params", help="list every model parameter with unit, default and range",
                   description="Every parameter usable with --set, in YAML overrides and (for "
                   "the node) as ROS parameters, with its unit, default and valid range.")
    play = sub.add_parser("play", help="republish an MCAP recording on ROS 2",
                          description="Republish the recorded topics with their recorded QoS, "
                          "publishing /clock from the log times. Plays sim_node's recordings "
                          "and ROS 2 MCAP files of other writers; a damaged file plays up to "
                          "the damage.")
    play.add_argument("file", type=Path, help="the .mcap file")
    play.add_argument("--rate", type=float, default=1.0,
                      help="playback speed, 1.0 real time; 0 as fast as possible")
    play.add_argument("--loop", action="store_true", help="start over at the end")
    play.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics")
    play.add_argument("--start", type=float, default=0.0,
                      help="skip the first seconds of the recording (s)")
    play.add_argument("--end", type=float, help="stop at this many seconds into the recording")
    play.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    play.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="SECONDS",
                      help="before playing, wait up to SECONDS until every played topic has "
                      "a subscriber")
    play.add_argument("--delay", type=float, default=0.5,
                      help="seconds to wait after creating the publishers, so that "
                      "subscribers discover them (default 0.5)")
    analyze = sub.add_parser("analyze", help="metrics and plots of a recording or a run",
                             description="Load an MCAP recording of sim_node or the .npz of "
                             "'drill-sim run --out', judge the settled motion (settling, "
                             "SSI per window, stick fraction, ROP, whirl, contact, "
                             "periodicity) and write PNG plots with a summary page.")
    analyze.add_argument("file", type=Path, help="the .mcap or .npz file")
    analyze.add_argument("--out", type=Path, help="output folder (default: FILE without "
                         "its suffix, plus _analysis)")
    analyze.add_argument("--window", type=float, default=20.0,
                         help="SSI window length in seconds (default 20)")
    analyze.add_argument("--skip", type=float,
                         help="seconds of start-up left out of the metrics (default: until "
                         "the motion has settled)")
    analyze.add_argument("--end", type=float,
                         help="analyse only the first END seconds (metrics and plots)")
    analyze.add_argument("--paper-figure", action="store_true",
                         help="also draw the preset's figure panels in the paper's layout")
    analyze.add_argument("--quiet", action="store_true", help="no progress bar")
    add_units_option(analyze)
    recover = sub.add_parser("recover", help="rewrite a damaged recording as a whole file",
                             description="Copy every readable message of a truncated or "
                             "killed recording into a new, indexed MCAP file.")
    recover.add_argument("file", type=Path, help="the damaged .mcap file")
    recover.add_argument("--out", type=Path, help="the new file (default: FILE.recovered.mcap)")
    add_sweep_parser(sub)
    bench = sub.add_parser("bench", help="benchmark the kernel (ns/step, RTF, start-up, memory)",
                           description="Print a table: ns/step of the full model (Sec. 5, "
                           "dt = 1e-5) compiled and with JIT disabled, steps/s, real-time "
                           "factor, warm start time and memory over a long run.")
    bench.add_argument("--memory-hours", type=float, default=1.0,
                       help="simulated hours for the memory check (default 1; 0 skips it)")
    bench.add_argument("--steps", type=int, default=2_000_000,
                       help="steps per timing repeat (default 2e6)")
    bench.add_argument("--node", action="store_true",
                       help="benchmark sim_node instead: real-time factor, CPU, tick lateness, "
                       "free run, start-up, command flood, and the live views (scene, "
                       "Foxglove WebSocket with its latency) (about 3.5 min)")
    bench.add_argument("--recording", action="store_true",
                       help="benchmark MCAP recording: write throughput, CPU overhead in the "
                       "node, playback at --rate 0 (about 1 min)")
    bench.add_argument("--seconds", type=float, default=60.0,
                       help="with --node: length of the real-time measurement (default 60)")
    bench.add_argument("--sweep", action="store_true",
                       help="benchmark drill-sim sweep: ensemble speed-up, Dask overhead, a "
                       "map of --sweep-points 60 s points, memory of 60 s and 600 s points "
                       "(about 8 min on 2 cores)")
    bench.add_argument("--sweep-points", type=int, default=1000,
                       help="with --sweep: points of the timed map (default 1000; 0 skips it)")
    return parser


def add_units_option(parser: argparse.ArgumentParser) -> None:
    """--units, from the rig's `units` setting (one declaration for node and CLI)."""
    spec = RIG_SPECS["units"]
    parser.add_argument("--units", choices=spec.choices, default=spec.default,
                        help=f"{spec.doc} (default {spec.default})")


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "run":
            return command_run(args)
        if args.command == "scenarios":
            return command_scenarios()
        if args.command == "params":
            return command_params()
        if args.command == "play":
            from .ros.play import play_main
            return play_main(args)
        if args.command == "analyze":
            return command_analyze(args)
        if args.command == "recover":
            return command_recover(args)
        if args.command == "sweep":
            from .sweep.command import command_sweep
            return command_sweep(args)
        return command_bench(args)
    except BrokenPipeError:             # output piped into head or less and closed early
        sys.stderr.close()
        return 0
    except (ScenarioError, ValueError, FileExistsError, OSError, MemoryError) as exc:
        print(f"drill-sim: error: {exc}", file=sys.stderr)
        return 2


def positive(name: str, value: float, unit: str = "s") -> float:
    """`value` if it is a positive finite number, else ValueError naming the option."""
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a positive number of {unit}, got {value}")
    return value


def non_negative(name: str, value: float, unit: str = "s") -> float:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a non-negative number of {unit}, got {value}")
    return value


def available_memory() -> int:
    """Bytes of memory available now (Linux), or 8 GiB where that cannot be read."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 8 << 30


def check_run_size(params: SimParams, duration: float, sample_rate: float) -> float:
    """The sample interval for `--sample-rate`, after refusing runs that cannot be done: more
    than one sample per step, fewer than two samples, more than MAX_STEPS steps, or a trace
    (kept in memory whole) larger than half the memory available."""
    positive("--sample-rate", sample_rate, "samples per second")
    if sample_rate > 1.0 / params.dt * (1 + 1e-9):
        raise ValueError(f"--sample-rate {sample_rate:g} Hz is more than one sample per step "
                         f"(at most 1/dt = {1.0 / params.dt:g} Hz)")
    if sample_rate * duration < 2:
        raise ValueError(f"--sample-rate {sample_rate:g} Hz keeps fewer than 2 samples over "
                         f"{duration:g} s (at least {2 / duration:g} Hz)")
    steps = duration / params.dt
    if steps > MAX_STEPS:
        raise ValueError(f"--duration {duration:g} s at dt = {params.dt:g} s is {steps:.3g} "
                         f"steps, more than {MAX_STEPS:.0e} (about a day of computing at "
                         "100 ns/step); shorten the run or raise dt")
    need = (duration * sample_rate + 1) * L.N_SAMPLE * 8
    limit = available_memory() // 2
    if need > limit:
        raise ValueError(f"--duration {duration:g} s at --sample-rate {sample_rate:g} Hz keeps "
                         f"{duration * sample_rate:.3g} samples: {need / 2**30:.3g} GiB in "
                         f"memory, more than half the {2 * limit / 2**30:.1f} GiB available; "
                         "lower --sample-rate or --duration")
    return max(1.0 / sample_rate, params.dt)


def command_run(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    overrides = dict(parse_assignment(a) for a in args.assignments)
    params = scenario.params.replace(**overrides) if overrides else scenario.params
    duration = positive("--duration", args.duration if args.duration is not None
                        else scenario.duration)
    sample_dt = check_run_size(params, duration, args.sample_rate)
    if args.skip is not None and non_negative("--skip", args.skip) >= duration:
        raise ValueError(f"--skip {args.skip:g} s leaves nothing of the {duration:g} s run")
    if args.lyapunov is not None:
        non_negative("--lyapunov", args.lyapunov)
    out = check_output_path(trace_path(check_output_path(args.out, args.force)),
                            args.force) if args.out else None
    print_scenario(scenario)
    if overrides:
        print("overrides: " + ", ".join(f"{k}={v}" for k, v in overrides.items()))
    bar = ProgressBar(duration, enabled=not args.quiet)
    trace, sim = run_and_keep(params, duration, sample_dt, bar.update)
    bar.close()
    if len(trace.data) < MIN_SAMPLES:
        print("\n".join(run_header(trace) + [f"only {len(trace.data)} samples: too few to "
                                              "judge the motion"]))
        return 0 if trace.result.ok else 1
    context = MotionContext.of(params)
    motion = judge_motion(trace.series(), context, args.skip)
    twin = twin_seconds(args.lyapunov, duration, motion.kind, trace.result.ok)
    if twin:
        print(f"chaos test: twin run of {twin:g} s beyond the end of the run ...", flush=True)
        motion = judge_motion(trace.series(), context, args.skip, largest_lyapunov(sim, twin))
    print("\n".join(run_report(trace, motion, args.units)))
    if out:
        meta = {"scenario": scenario.name, "figure": scenario.figure, "claim": scenario.claim,
                "verdict": scenario.verdict, "motion": motion.kind,
                "settling_time": motion.metrics["settling_time"]}
        if motion.lyapunov:
            meta["lyapunov"] = [motion.lyapunov.exponent, motion.lyapunov.low,
                                motion.lyapunov.high]
        path = save_trace(out, trace, meta, overwrite=args.force)
        print(f"time series ({len(trace.data)} samples) saved to {path}")
    return 0 if trace.result.ok else 1


def twin_seconds(asked: float | None, duration: float, kind: str, ok: bool) -> float:
    """Seconds of twin run: as asked (at least 10 s); by default a fifth of the run (at
    least 30 s) when
    the motion neither rests nor repeats; none after a failed run."""
    if not ok:
        return 0.0
    if asked is not None:
        return max(asked, 10.0) if asked > 0 else 0.0
    return max(30.0, TWIN_DEFAULT * duration) if kind in ("aperiodic", "too short") else 0.0


def print_scenario(s: Scenario) -> None:
    """The preset, its claim and whether the model reproduces it."""
    what = f"scenario {s.name} (Fig. {s.figure}, case {s.case})" if s.figure else \
        f"scenario {s.name} (case {s.case})"
    print(f"{what}: {s.claim or 'no claim given'}")
    if s.verdict:
        print(f"claim {s.mark}" + (f": {s.finding}" if s.finding else ""))


def command_analyze(args: argparse.Namespace) -> int:
    from .analysis.report import analyze
    out = args.out or args.file.with_name(args.file.stem + "_analysis")
    result = analyze(args.file, out, window=args.window, progress=not args.quiet,
                     skip=args.skip, end=args.end, paper_figure=args.paper_figure,
                     units=args.units)
    print(result.text())
    return 0 if result.complete else 1


def command_bench(args: argparse.Namespace) -> int:
    if args.steps < 1:
        raise ValueError(f"--steps must be a positive number of steps, got {args.steps}")
    non_negative("--memory-hours", args.memory_hours, "hours")
    positive("--seconds", args.seconds)
    if args.sweep:
        if args.sweep_points < 0:
            raise ValueError(f"--sweep-points must be 0 or more, got {args.sweep_points}")
        from .sweep.bench import run_sweep_benchmarks
        return run_sweep_benchmarks(map_points=args.sweep_points)
    if args.recording:
        from .ros.benchmark import run_recording_benchmarks
        return run_recording_benchmarks(seconds=min(args.seconds, 20.0))
    if args.node:
        from .ros.benchmark import run_node_benchmarks
        return run_node_benchmarks(seconds=args.seconds)
    from .benchmark import run_benchmarks
    return run_benchmarks(memory_hours=args.memory_hours, steps=args.steps)


def command_recover(args: argparse.Namespace) -> int:
    from .recording.reader import recover
    out = args.out or args.file.with_suffix(".recovered.mcap")
    if out.is_dir():
        raise ValueError(f"--out {out} is a folder; name the new file")
    if out.exists() or out.is_symlink():
        raise ValueError(f"{out} exists; recover never replaces a file (choose --out)")
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: no such folder {out.parent}")
    report = recover(args.file, out)
    print(report.describe(args.file))
    print(f"wrote {report.messages} messages to {out}")
    return 0


def command_scenarios() -> int:
    presets = list_scenarios()
    width = max(len(s.mark) for s in presets)
    for s in presets:
        print(f"{s.name:<7} Fig. {s.figure:<4} case {s.case:<10} {s.duration:>4.0f} s  "
              f"{s.mark:<{width}}  {s.claim}")
    return 0


def command_params() -> int:
    for spec in FIELD_SPECS.values():
        unit = f" [{spec.unit}]" if spec.unit and spec.unit != "1" else ""
        runtime = " (runtime)" if spec.runtime else ""
        print(f"{spec.name:<26} = {spec.default!s:<14}{unit:<11} {valid_values(spec):<28}"
              f"{runtime} {spec.doc}")
    return 0


def valid_values(spec: FieldSpec) -> str:
    """'range [0, 2]', 'range (0, 0.01]', 'one of euler, semi_implicit', 'true or false'."""
    if spec.kind is bool:
        return "true or false"
    if spec.choices:
        return "one of " + ", ".join(spec.choices)
    if spec.kind is str:
        return "text"
    lo = "(" if spec.open_lo else "["
    low = "-inf" if spec.minimum is None else f"{spec.minimum:g}"
    high = "inf" if spec.maximum is None else f"{spec.maximum:g}"
    return f"range {lo}{low}, {high}]"


if __name__ == "__main__":
    sys.exit(main())
