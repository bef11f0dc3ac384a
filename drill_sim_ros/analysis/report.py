"""`drill-sim analyze`: metrics, plots and a summary page of one MCAP recording.

    result = analyze("recordings/drill.mcap", "drill_analysis", window=20.0)
    print(result.text())            # metrics with units, and where the page is

Every metric comes from metrics.py over all samples of /mwd/state (never thinned); the plots
are plots.py's. The page is `index.html` with the same content in `summary.md`.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..model.params import FIELD_SPECS, SimParams
from ..progress import ProgressBar
from . import metrics as M
from . import plots as P
from .recording import STATE_TOPIC, Recording, load

REQUIRED = ("phi1_dot", "phi2_dot", "phi2", "phi_t", "theta", "w0", "W_b", "T_b", "mode",
            "z2", "x1", "y1", "psi", "psi_dot", "penetration", "surface_torque")
RPM = P.RPM_PER_RAD_S
# metric key -> (label, unit shown, factor from SI, format)
METRIC_ROWS: dict[str, tuple[str, str, float, str]] = {
    "duration": ("recorded span", "s", 1.0, ".2f"),
    "samples": ("/mwd/state samples", "", 1.0, ".0f"),
    "ssi": ("stick-slip severity SSI, (max - min) / (2 mean) bit speed", "", 1.0, ".3f"),
    "stick_fraction": ("stick fraction (mode 5)", "%", 100.0, ".1f"),
    **{f"mode_{k}": (f"mode {k} {name}", "%", 100.0, ".1f") for k, name in P.MODE_NAMES.items()},
    "bit_speed_min": ("bit speed min", "rad/s", 1.0, ".3f"),
    "bit_speed_max": ("bit speed max", "rad/s", 1.0, ".3f"),
    "mean_rop": ("mean rate of penetration", "mm/s", 1e3, ".3f"),
    "contact_fraction": ("wall contact fraction", "%", 100.0, ".1f"),
    **{f"quadrant_{q}": (f"pipe centre in quadrant {q}", "%", 100.0, ".1f")
       for q in ("I", "II", "III", "IV")},
    "whirl_forward_share": ("forward whirl, share of whirling time", "%", 100.0, ".1f"),
    "whirl_backward_share": ("backward whirl, share of whirling time", "%", 100.0, ".1f"),
    "whirl_backward_speed_share": ("backward whirl, by |whirl speed|", "%", 100.0, ".1f"),
    "whirl_net_revolutions": ("net whirl revolutions (counter-clockwise +)", "", 1.0, ".1f"),
    "whirl_max_abs_psi_dot": ("max |whirl speed|", "rad/s", 1.0, ".1f"),
    "whirl_max_ratio": ("max |whirl speed| / mean top-drive speed", "", 1.0, ".2f"),
    "whirl_max_ratio_in_contact": ("max |whirl speed| in wall contact / mean top-drive speed",
                                   "", 1.0, ".2f"),
}
TERMINAL_KEYS = ("duration", "ssi", "stick_fraction", "mode_4", "bit_speed_min",
                 "bit_speed_max", "mean_rop", "contact_fraction", "whirl_forward_share",
                 "whirl_backward_share", "whirl_max_ratio_in_contact")


@dataclass
class AnalysisResult:
    """What `analyze` computed and wrote. `metrics` are SI (s, rad/s, m/s; shares 0-1) except
    `mean_rop_m_per_h`; `ssi_windows` rows are (window start s, SSI)."""

    metrics: dict[str, float]
    ssi_windows: np.ndarray
    plots: list[Path]
    page: Path
    complete: bool
    source: Path = Path()
    notes: list[str] = field(default_factory=list)

    def text(self) -> str:
        """A short plain-text summary for the terminal: metrics with units, the page."""
        lines = [f"analysis of {self.source}"] + [f"  {n}" for n in self.notes]
        width = max(len(METRIC_ROWS[k][0].split(",")[0]) for k in TERMINAL_KEYS)
        for key in TERMINAL_KEYS:
            label = METRIC_ROWS[key][0].split(",")[0]
            lines.append(f"  {label:<{width}}  {format_metric(key, self.metrics[key])}")
        if len(self.ssi_windows):
            ssi = self.ssi_windows[:, 1]
            lines.append(f"  SSI per window ({len(ssi)} windows): min {np.nanmin(ssi):.3f}, "
                         f"max {np.nanmax(ssi):.3f}, last {ssi[-1]:.3f}")
        lines.append(f"page: {self.page} ({len(self.plots)} plots)")
        return "\n".join(lines)


def format_metric(key: str, value: float) -> str:
    """'12.3 %', '5.900 mm/s', '1.165'; 'n/a' for nan."""
    _, unit, factor, fmt = METRIC_ROWS[key]
    if not math.isfinite(value):
        return "n/a"
    text = format(value * factor, fmt)
    if key in ("bit_speed_min", "bit_speed_max"):
        return f"{text} rad/s ({value * RPM:.1f} rpm)"
    if key == "mean_rop":
        return f"{text} mm/s ({value * 3600:.2f} m/h)"
    return f"{text} {unit}".rstrip()


def analyze(path: str | Path, out_dir: str | Path, window: float = 20.0,
            progress: bool = True, skip: float = 0.0) -> AnalysisResult:
    """Load `path`, compute the metrics over every /mwd/state sample, write the plots,
    index.html and summary.md into `out_dir` (created; files of the same names replaced).

    window: SSI window length (s); skip: seconds of start-up left out of the metrics (the
    plots show everything). Raises ValueError when the file has no usable /mwd/state
    and OSError when it cannot be read at all. A truncated file is analysed up to the
    damage and marked `complete=False`.
    """
    path, out_dir = Path(path), Path(out_dir)
    if not (window > 0 and math.isfinite(window)):
        raise ValueError(f"--window must be a positive number of seconds, got {window}")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such recording")
    if not (skip >= 0 and math.isfinite(skip)):
        raise ValueError(f"--skip must be a non-negative number of seconds, got {skip}")
    rec = _load(path, progress)
    full = _checked_state(rec)
    state = {k: v[full["t"] >= full["t"][0] + skip] for k, v in full.items()}
    if len(state["t"]) < 2:
        raise ValueError(f"--skip {skip} s leaves no samples: the recording spans "
                         f"{full['t'][-1] - full['t'][0]:.2f} s")
    model = rec.metadata.get("model") if isinstance(rec.metadata.get("model"), dict) else {}
    whirl_min = float(model.get("whirl_speed_min", SimParams().whirl_speed_min))
    metrics = M.drilling_summary(state, whirl_min)
    metrics.update({f"mode_{k}": v for k, v in M.mode_shares(state["mode"]).items()})
    metrics.update(duration=float(state["t"][-1] - state["t"][0]),
                   samples=float(len(state["t"])), mean_rop_m_per_h=metrics["mean_rop"] * 3600)
    windows = M.ssi_per_window(state["t"], state["phi2_dot"], window)
    notes = _notes(rec, full, model)
    out_dir.mkdir(parents=True, exist_ok=True)
    plots = _plots(full, out_dir, rec, model)
    if skip:
        notes.append(f"metrics over t >= {skip:g} s (the first {skip:g} s are start-up)")
    result = AnalysisResult(metrics, windows, plots, out_dir / "index.html",
                            rec.report.complete, path, notes)
    write_pages(out_dir, f"Drilling analysis of {path.name}", _sections(result, rec, window))
    return result


def _load(path: Path, progress: bool) -> Recording:
    """`load` of /mwd/state only, with a progress bar over the file's megabytes."""
    bar = ProgressBar(path.stat().st_size / 1e6, enabled=progress, unit="MB")
    try:
        return load(path, {STATE_TOPIC}, lambda done, total: bar.update(done / 1e6))
    finally:
        bar.close()


def _checked_state(rec: Recording) -> dict[str, np.ndarray]:
    where = rec.path
    if rec.report.messages == 0 and rec.report.error and not rec.report.channels:
        raise ValueError(f"{where}: not a readable MCAP recording ({rec.report.error})")
    state = rec.state()
    if not state:
        topics = sorted({c.topic for c in rec.report.channels.values()})
        found = ", ".join(topics) if topics else "no topics at all"
        damage = "" if rec.report.complete else f"; the file is damaged ({rec.report.error})"
        raise ValueError(f"{where}: no {STATE_TOPIC} messages, which the analysis needs "
                         f"(record it with sim_node's record.topics); found {found}{damage}")
    missing = [k for k in REQUIRED if k not in state]
    if missing:
        raise ValueError(f"{where}: {STATE_TOPIC} lacks the fields {', '.join(missing)}")
    if len(state["t"]) < 2:
        raise ValueError(f"{where}: only {len(state['t'])} {STATE_TOPIC} sample(s)")
    return state


def _notes(rec: Recording, state: dict[str, np.ndarray], model: dict[str, Any]) -> list[str]:
    """Plain-language caveats: damage, lumped or non-lateral cases, resets, gaps."""
    notes = []
    if not rec.report.complete:
        notes.append(f"WARNING: the recording is truncated or damaged ({rec.report.error}); "
                     f"analysed the readable part, {len(state['t'])} samples over "
                     f"{state['t'][-1] - state['t'][0]:.2f} s.")
    if model.get("lumped"):
        notes.append("lumped string (Cases I, III): bit and pipe are one body; no pipe speed.")
    if model and not model.get("lateral", True):
        notes.append("no lateral motion in this model case: contact, quadrants and whirl "
                     "are zero by construction.")
    series = rec.topics[STATE_TOPIC]
    labels = str(series.fields["layout.dim.0.label"][0]).split(",")
    if "t" in labels:
        model_t = np.asarray(series.fields["data"], dtype=float)[:, labels.index("t")]
        resets = int(np.sum(np.diff(model_t) < 0))
        if resets:
            notes.append(f"the simulation was reset {resets} time(s) during the recording; "
                         "metrics span the resets.")
    dt = np.diff(state["t"])
    gaps = int(np.sum(dt > 1.5 * np.median(dt)))
    if gaps:
        notes.append(f"{gaps} gap(s) in {STATE_TOPIC} (longest {dt.max():.3f} s): samples "
                     "were dropped or the node was paused; shares count samples.")
    return notes


def _plots(state: dict[str, np.ndarray], out: Path, rec: Recording, model: dict[str, Any]
           ) -> list[Path]:
    d = SimParams()
    clearance = (float(model.get("D_b", d.D_b)) - float(model.get("D_p1", d.D_p1))) / 2.0
    whirl_min = float(model.get("whirl_speed_min", d.whirl_speed_min))
    lumped, name = bool(model.get("lumped")), str(rec.metadata.get("scenario") or rec.path.stem)
    return [
        P.plot_speeds(state, out / "speeds.png", name, lumped),
        P.plot_bit_loads(state, out / "bit_loads.png", name, lumped),
        P.plot_phase_portraits(state, out / "phase_portraits.png", name, lumped),
        P.plot_cross_section(state, out / "cross_section.png", clearance, whirl_min, name),
        P.plot_whirl_speed(state, out / "whirl_speed.png", name),
    ]


def _sections(result: AnalysisResult, rec: Recording, window: float) -> list[Section]:
    r = rec.report
    topics = sorted({c.topic for c in r.channels.values()})
    source = [("file", str(rec.path)), ("size", f"{rec.path.stat().st_size / 1e6:.2f} MB"),
              ("topics", f"{len(topics)}: {', '.join(topics)}"),
              (f"{STATE_TOPIC} messages read", f"{r.messages}"),
              ("file state", "complete" if r.complete else f"truncated or damaged: {r.error}")]
    if rec.metadata.get("scenario"):
        source.append(("scenario", _scenario_text(str(rec.metadata["scenario"]))))
    sections = [Section("Recording", notes=result.notes, table=(("item", "value"), source))]
    rows = [(label, format_metric(k, result.metrics[k])) for k, (label, *_) in
            METRIC_ROWS.items() if k in result.metrics]
    sections.append(Section("Metrics", table=(("metric", "value"), rows),
                            notes=["over every recorded sample, start-up included"]))
    ssi_rows = [(f"{s:.1f} - {s + window:.1f}", f"{v:.3f}") for s, v in result.ssi_windows]
    short = [] if ssi_rows else ["the recording is shorter than half a window"]
    sections += [Section(f"SSI per {window:g} s window", short, (("window (s)", "SSI"), ssi_rows)),
                 Section("Plots", images=[p.name for p in result.plots])]
    for key, title in (("model", "Model parameters"), ("rig", "Rig settings")):
        values = rec.metadata.get(key)
        if isinstance(values, dict):
            rows = [(k, f"{v}", FIELD_SPECS[k].unit if k in FIELD_SPECS and key == "model"
                     else "") for k, v in values.items()]
            sections.append(Section(title, table=(("name", "value", "unit"), rows),
                                    collapsed=True))
    return sections


def _scenario_text(name: str) -> str:
    from ..scenarios import load_scenario
    try:
        s = load_scenario(name)
    except (ValueError, OSError):
        return name
    return f"{name} (Fig. {s.figure}, case {s.case}): {s.claim}"


@dataclass
class Section:
    """One part of the summary page: notes, an optional table (header, rows), images."""

    title: str
    notes: list[str] = field(default_factory=list)
    table: tuple[tuple[str, ...], list[tuple[str, ...]]] | None = None
    images: list[str] = field(default_factory=list)
    collapsed: bool = False


def write_pages(out: Path, title: str, sections: list[Section]) -> None:
    """index.html and summary.md with the same content (images referenced by file name)."""
    e = html.escape
    page = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(title)}</title>"
            + f"<style>{CSS}</style></head><body><h1>{e(title)}</h1>"]
    md = [f"# {title}", ""]
    for s in sections:
        page.append(f"<details><summary><h2>{e(s.title)}</h2></summary>" if s.collapsed
                    else f"<h2>{e(s.title)}</h2>")
        md += [f"## {s.title}", ""]
        for note in s.notes:
            page.append(f"<p class='{'warn' if note.startswith('WARNING') else 'note'}'>"
                        f"{e(note)}</p>")
            md += [f"> {note}", ""]
        if s.table is not None:
            head, rows = s.table
            page.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in head) + "</tr>")
            page += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>"
                     for row in rows]
            page.append("</table>")
            md += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            md += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |"
                   for row in rows]
            md.append("")
        for name in s.images:
            page.append(f"<figure><a href='{e(name)}'><img src='{e(name)}' alt='{e(name)}'>"
                        f"</a><figcaption><a href='{e(name)}'>{e(name)}</a></figcaption>"
                        "</figure>")
            md += [f"[![{name}]({name})]({name})", ""]
        page.append("</details>" if s.collapsed else "")
    page.append("</body></html>")
    (out / "index.html").write_text("\n".join(page) + "\n", encoding="utf-8")
    (out / "summary.md").write_text("\n".join(md) + "\n", encoding="utf-8")


CSS = ("body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em}"
       "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;"
       "padding:2px 8px;text-align:left}img{max-width:100%}summary h2{display:inline}"
       ".warn{background:#fde2dc;border-left:4px solid #c0392b;padding:6px}"
       ".note{color:#444}")
