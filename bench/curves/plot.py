"""One log-log plot per axis: each series' cost, its stages, the raw floor and the fitted line (matplotlib)."""
from __future__ import annotations

from pathlib import Path

STAGE_STYLE = {"geometry": "#8c6d31", "shadow": "#6b6ecf", "draw": "#e6550d", "readback": "#31a354"}
SERIES_COLOURS = ("#1f4e79", "#b5367a", "#2a8c82")


def compact(v: float, _pos=None) -> str:
    """A tick as a reader writes it: 300, 3k, 1M, 0.5."""
    for div, suffix in ((1e6, "M"), (1e3, "k")):
        if v >= div:
            return f"{v / div:g}{suffix}"
    return f"{v:g}"


def plot_axis(path: Path, title: str, unit: str, curves: dict, floor: dict | None, machine_line: str) -> None:
    """curves: series name → {"x": [...], "ms": [...], "stages": {stage: [...]}, "fit": Fit};
    floor: the same keys for the raw loop, or None. Writes a PNG to `path`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.6, 4.4), dpi=100)
    single = len(curves) == 1
    for colour, (name, c) in zip(SERIES_COLOURS, curves.items()):
        f = c["fit"]
        ax.plot(c["x"], c["ms"], "o-", color=colour, lw=2, ms=5,
                label=f"{name}: ∝ $x^{{{f.exponent:.2f}}}$ at the top, {f.floor_ms:.2f} ms at the bottom")
        xs = [f.x_from, f.x_to]
        ax.plot(xs, [f.at(x) for x in xs], ":", color="black", lw=1.2)
        if single:
            for stage, style in STAGE_STYLE.items():
                ys = c["stages"].get(stage)
                if ys and max(ys) > 0:
                    ax.plot(c["x"], [max(y, 1e-3) for y in ys], ".-", color=style, lw=0.9, alpha=0.75,
                            label=f"  {stage}")
    if floor is not None:
        f = floor["fit"]
        ax.plot(floor["x"], floor["ms"], "s--", color="#555555", lw=1.6, ms=4,
                label=f"raw floor: ∝ $x^{{{f.exponent:.2f}}}$ at the top, {f.floor_ms:.2f} ms at the bottom")
        xs = [f.x_from, f.x_to]
        ax.plot(xs, [f.at(x) for x in xs], ":", color="black", lw=1.2)
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import FuncFormatter, LogLocator
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(FuncFormatter(compact))
        axis.set_minor_formatter(FuncFormatter(lambda v, p: ""))
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    if max(max(c["x"]) for c in curves.values()) / min(min(c["x"]) for c in curves.values()) < 30:
        xs = sorted({x for c in curves.values() for x in c["x"]})
        ax.set_xticks(xs)
    ax.set_xlabel(unit)
    ax.set_ylabel("ms per frame (median)")
    ax.set_title(title, fontsize=11)
    ax.grid(True, which="major", alpha=0.35)
    ax.grid(True, which="minor", alpha=0.12)
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.text(0.99, 0.01, machine_line + "; dotted: the fitted power law", fontsize=6, ha="right", va="bottom",
             color="#666666")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
