"""Print the metrics of every paper preset as a markdown table (docs/verification.md).

    python bench/paper_claims_table.py [--start steady|rest|both] [NAME ...]

Metrics are over t >= 10 s (t >= 60 s for runs of 100 s or more), sampled at 500 Hz.
"""

from __future__ import annotations

import argparse

from drill_sim_ros.analysis.metrics import drilling_summary
from drill_sim_ros.model.run import simulate
from drill_sim_ros.scenarios import list_scenarios

COLUMNS = ("start", "SSI", "stick", "bounce", "ROP/V0", "contact", "Q I/II/III/IV", "bwd whirl",
           "net rev", "max|psi'|/theta")


def row(name: str, start: str, params, duration: float) -> str:
    trace = simulate(params.replace(initial_state=start), duration, 2e-3)
    skip = 60.0 if duration >= 100 else min(10.0, duration / 4)
    m = drilling_summary(trace.series(skip), params.whirl_speed_min)
    rop = f"{m['mean_rop'] / params.v0:.3f}" if params.v0 else "-"
    quads = "/".join(f"{100 * m[f'quadrant_{q}']:.0f}" for q in ("I", "II", "III", "IV"))
    lateral = params.lateral and not params.lumped
    cells = [name, start, f"{m['ssi']:.2f}", f"{100 * m['stick_fraction']:.0f} %",
             f"{100 * m['bounce_fraction']:.0f} %", rop,
             f"{100 * m['contact_fraction']:.0f} %" if lateral else "-",
             quads if lateral else "-",
             f"{100 * m['whirl_backward_share']:.0f} %" if lateral else "-",
             f"{m['whirl_net_revolutions']:.1f}" if lateral else "-",
             f"{m['whirl_max_ratio']:.2f}" if lateral else "-"]
    if not trace.result.ok:
        cells[0] += f" (stopped: {trace.result.message[:40]})"
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start", choices=("steady", "rest", "both"), default="both")
    parser.add_argument("names", nargs="*")
    args = parser.parse_args()
    starts = ("steady", "rest") if args.start == "both" else (args.start,)
    print("| preset | " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * (len(COLUMNS) + 1))
    for s in list_scenarios():
        if args.names and s.name not in args.names:
            continue
        for start in starts:
            print(row(s.name, start, s.params, s.duration), flush=True)


if __name__ == "__main__":
    main()
