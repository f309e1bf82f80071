"""Plots of a judged crossing and of a fleet's top parameter sets (matplotlib, the ``plot`` extra).

matplotlib is imported when a plot is drawn, not when this module (or ``vdamp``) is imported. The functions
build a ``matplotlib.figure.Figure`` without pyplot, so they use no global state and work with any backend:
save it with ``fig.savefig("crossing.png")``, or show it in a notebook.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

from vdamp._vdamp import CheckResult, Log, check

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["crossing", "fleet"]

_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")
_NAMES = ("front excitation", "front oscillation", "rear excitation", "rear oscillation")


def _figure(width: float, height: float) -> Figure:
    try:
        from matplotlib.figure import Figure
    except ImportError as e:
        raise ImportError("vdamp.plot needs matplotlib: pip install 'vdamp[plot]'") from e
    return Figure(figsize=(width, height), layout="constrained")


def crossing(result_or_log: Union[CheckResult, Log], *, title: Optional[str] = None) -> Figure:
    """The pitch rate with the four ranges shaded, and the four ranges' ESDs with their maxima marked (what
    ``vdamp check --plot`` draws). A ``Log`` is judged first; a refused crossing raises its exception."""
    result = result_or_log if isinstance(result_or_log, CheckResult) else check(result_or_log)
    if result.error is not None:
        raise result.error
    instants, front, rear = result.instants, result.front, result.rear
    t, pitch, spectra, freqs = result.t, result.pitch_rate, result.spectra, result.frequencies
    if instants is None or front is None or rear is None or t is None or pitch is None:
        raise ValueError("the result holds no judged crossing")
    if spectra is None or freqs is None:
        raise ValueError("the result holds no spectra")
    fig = _figure(10.0, 8.0)
    top, bottom = fig.subplots(2, 1, height_ratios=[1.1, 1.0])
    for (start, end), colour, name in zip(instants.ranges, _COLOURS, _NAMES):
        top.axvspan(start, end, color=colour, alpha=0.15, label=name)
    top.plot(t, pitch, color="black", linewidth=1.0)
    label = title if title is not None else (result.file or "crossing")
    corners = result.corners or {}
    partner = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}
    named = [k.upper() for k, c in corners.items() if c["state"] == "fail" and corners[partner[k]]["state"] == "partner"]
    worn = f"; worn: {', '.join(named)}" if named else ""
    top.set_title(f"{label}: {result.verdict} at {result.speed_kmh or 0.0:.1f} km/h{worn}")
    top.set_xlabel("time (s)")
    top.set_ylabel("pitch rate (rad/s)")
    top.legend(loc="upper right", fontsize="small")
    shown = freqs <= 6.0
    maxima = [
        (front.excitation_peak_hz, front.excitation_esd_max),
        (front.oscillation_peak_hz, front.oscillation_esd_max),
        (rear.excitation_peak_hz, rear.excitation_esd_max),
        (rear.oscillation_peak_hz, rear.oscillation_esd_max),
    ]
    for spectrum, (f, e), colour, name in zip(spectra, maxima, _COLOURS, _NAMES):
        bottom.plot(freqs[shown], spectrum[shown], color=colour, linewidth=2.0, label=name)
        bottom.plot([f], [e], "o", color=colour)
    bottom.set_title("energy spectral density |Δt·X(f)|² of the four ranges (maxima up to 5 Hz marked)")
    bottom.set_xlabel("frequency (Hz)")
    bottom.set_ylabel("ESD ((rad/s)²·s²)")
    bottom.legend(loc="upper right", fontsize="small")
    return fig


def fleet(records: Sequence[Mapping[str, Any]]) -> Figure:
    """The parameter sets of ``vdamp.fleet()``: mass against wheelbase (marker area by vehicle count, colour by
    front axle load share), and each set's share of the fleet with the cumulative share."""
    if not records:
        raise ValueError("no records to plot")
    fig = _figure(12.0, 5.0)
    left, right = fig.subplots(1, 2)
    counts = [float(r["vehicle_count"]) for r in records]
    largest = max(counts) or 1.0
    points = left.scatter(
        [r["mass_kg"] for r in records],
        [r["wheelbase_m"] for r in records],
        s=[20.0 + 400.0 * c / largest for c in counts],
        c=[r["front_axle_load_share"] for r in records],
        alpha=0.7,
    )
    fig.colorbar(points, ax=left, label="front axle load share")
    left.set_title(f"top {len(records)} parameter sets (area: vehicles)")
    left.set_xlabel("unladen mass (kg)")
    left.set_ylabel("wheelbase (m)")
    ranks = [int(r["rank"]) for r in records]
    right.bar(ranks, [100.0 * r["share"] for r in records], color="#1f77b4", label="share")
    right.set_xlabel("rank")
    right.set_ylabel("share of the fleet (%)")
    cumulative = right.twinx()
    cumulative.plot(ranks, [100.0 * r["cumulative_share"] for r in records], color="#d62728")
    cumulative.set_ylabel("cumulative share (%)", color="#d62728")
    right.set_title("share per set and cumulative")
    return fig
