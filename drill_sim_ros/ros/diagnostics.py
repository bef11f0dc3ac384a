"""The /diagnostics message of sim_node: pacing, commands and integrator health."""

from __future__ import annotations

from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from builtin_interfaces.msg import Time

from ..rig.commands import CommandGate
from ..rig.pacing import PacerStats


@dataclass(frozen=True)
class RateWindow:
    """Simulated and wall seconds covered since the previous diagnostics message."""

    sim_seconds: float
    wall_seconds: float

    @property
    def real_time_factor(self) -> float:
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else 0.0


def diagnostics_message(stamp: Time, window: RateWindow, target_rtf: float, pacer: PacerStats,
                        gate: CommandGate, integrator_ok: bool, integrator_message: str,
                        paused: bool, sim_time: float, recorder=None) -> DiagnosticArray:
    status = DiagnosticStatus(name="drill_sim_ros: simulator", hardware_id="sim_node")
    rejected = sum(gate.rejected.values())
    late_p50, late_p99 = pacer.lateness_percentiles()
    if not integrator_ok:
        status.level, status.message = DiagnosticStatus.ERROR, integrator_message
    elif gate.watchdog_tripped:
        status.level, status.message = DiagnosticStatus.WARN, "watchdog: no command, safe state"
    elif paused:
        status.level, status.message = DiagnosticStatus.OK, "paused"
    else:
        status.level, status.message = DiagnosticStatus.OK, "running"
    values = {
        "sim_time_s": f"{sim_time:.6f}",
        "achieved_real_time_factor": f"{window.real_time_factor:.4f}",
        "target_real_time_factor": f"{target_rtf:g}" if target_rtf > 0 else "free run",
        "ticks": str(pacer.ticks), "overruns": str(pacer.overruns),
        "tick_lateness_p50_ms": f"{1e3 * late_p50:.3f}",
        "tick_lateness_p99_ms": f"{1e3 * late_p99:.3f}",
        "backlog_drops": str(pacer.backlog_drops),
        "dropped_sim_time_s": f"{pacer.dropped_sim_time:.6f}",
        "commands_accepted": str(gate.accepted), "commands_rejected": str(rejected),
        "watchdog_trips": str(gate.watchdog_trips),
        "integrator_status": "ok" if integrator_ok else integrator_message,
    }
    values.update({f"rejected: {field}": str(n) for field, n in sorted(gate.rejected.items())})
    if recorder is not None:
        r = recorder.stats
        values.update({"recording": str(recorder.path), "recorded_messages": str(r.written),
                       "recording_dropped": str(r.dropped), "recorded_bytes": str(r.bytes),
                       "recording_error": r.error or "none"})
        if r.dropped and status.level == DiagnosticStatus.OK:
            status.level, status.message = DiagnosticStatus.WARN, "recording drops messages"
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [status]
    return msg
