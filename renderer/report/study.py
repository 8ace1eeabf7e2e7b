"""The convergence study: error against run time for every quality knob.

For each scene of the suite and each setting of each knob, the GPU render
is timed (median of repeated warm renders: the sum of its geometry, draw
and readback stages, after one unmeasured render) and compared with the
exact reference. Errors are measured against the reference's unrounded
float values, so an exact 8-bit render shows only its rounding,
RMSE = 1/(255·√12) ≈ 0.00113; fitted convergence slopes use the error in
excess of that rounding, √(RMSE² − q²), on the settings whose RMSE is at
least twice q (below that the rounding dominates and a slope means nothing).
"""
from __future__ import annotations

import csv
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..reference import render_reference
from ..reference.metrics import image_metrics, interior_mask, shadow_state_wrong
from ..scene import Scene
from .suite import PROBES, ReportScene, build_suite

Q_RMS = 1.0 / (255.0 * math.sqrt(12.0))


@dataclasses.dataclass
class Row:
    scene: str
    knob: str
    setting: str
    value: float | None
    median_ms: float
    rmse: float
    psnr: float
    max: float
    over_1: float
    over_8: float
    region: str
    masked_share: float
    shadow_state_wrong: float | None = None
    metric: str = "rmse"

    @property
    def error(self) -> float:
        """The error the knob is judged on (its `metric`)."""
        return self.shadow_state_wrong if self.metric == "shadow_state" else self.rmse


@dataclasses.dataclass
class Slope:
    scene: str
    knob: str
    slope: float
    points: int
    theory: float | None
    metric: str = "rmse"


class Progress:
    def __init__(self, total: int, stream=None, width: int = 30):
        # Streams are looked up when used, not when this module is imported (they may be replaced).
        self.total, self.done, self.stream, self.width = max(total, 1), 0, stream or sys.stderr, width
        self.t0 = time.perf_counter()

    def step(self, label: str) -> None:
        self.done += 1
        filled = int(self.width * self.done / self.total)
        el = time.perf_counter() - self.t0
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} "
                          f"{el:5.1f}s {label[:40]:<40}")
        if self.done >= self.total:
            self.stream.write("\n")
        self.stream.flush()


def _sized(scene: dict, size: int) -> dict:
    return {**scene, "width": size, "height": size}


def time_gpu(scene: Scene, repeats: int):
    """(median ms, pixels of the last render)."""
    from .. import render_frame
    frame = render_frame(scene)
    times = []
    for _ in range(repeats):
        frame = render_frame(scene)
        times.append(sum(frame.timings.values()))
    return float(np.median(times)), frame.pixels


def shadow_layer(scene: Scene) -> np.ndarray:
    """The render's `shadow` layer (untimed), for the lit/shadowed state."""
    from .. import render
    out = scene.output.model_copy(update={"layer": "shadow", "samples": 1, "alpha": False})
    return render(scene.model_copy(update={"output": out}))


def measure(pixels: np.ndarray, ref, region: str):
    """(Metrics against the reference's float colours, masked share of the covered pixels).

    "interior": the covered pixels of the reference minus the masked ones (background
    pixels, trivially equal, would only dilute the error); "covered": every covered
    pixel (for knobs whose error lies on texture jumps, which "interior" masks);
    "all": every pixel.
    """
    if region == "all":
        return image_metrics(pixels, ref.color), 0.0
    covered = ref.ids >= 0
    if region == "covered":
        return image_metrics(pixels, ref.color, covered), 0.0
    mask = interior_mask(ref, pixels) & covered
    return image_metrics(pixels, ref.color, mask), float(1.0 - mask.sum() / max(covered.sum(), 1))


def probe(need: str) -> bool:
    """Whether the GPU path renders `need` yet: its probe scene agrees with the reference."""
    from .. import render
    scene = Scene.model_validate(PROBES[need])
    ref = render_reference(scene)
    m, _ = measure(render(scene), ref, "interior")
    return m.rmse <= 8 / 255


def fit_slope(rows: list[Row], low: float = 0.0, high: float = math.inf) -> tuple[float, int] | None:
    """Least-squares slope of log error against log setting (None under two usable points).

    RMSE: the excess over 8-bit rounding, on settings at least twice above it;
    shadow state: the share itself, on settings where it is not zero.
    """
    rows = [r for r in rows if r.value is not None and low <= r.value <= high]
    pts = [(r.value, r.shadow_state_wrong) for r in rows
           if r.metric == "shadow_state" and r.value is not None and r.shadow_state_wrong]
    pts += [(r.value, math.sqrt(max(r.rmse ** 2 - Q_RMS ** 2, 0.0))) for r in rows
            if r.metric == "rmse" and r.value is not None and r.rmse >= 2 * Q_RMS]
    if len(pts) < 2:
        return None
    x = np.log([p[0] for p in pts])
    y = np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0]), len(pts)


def run_study(quick: bool = False, size: int | None = None, repeats: int | None = None,
              only: list[str] | None = None, stream=None, progress_stream=None):
    """Run the suite; returns (rows, slopes, skipped: {scene: reason})."""
    from ..worker import default_thread
    size = size or (96 if quick else 256)
    repeats = repeats or (3 if quick else 7)
    max_samples = max(default_thread().renderer.device.max_samples, 1)
    suite = [s for s in build_suite(quick, max_samples) if only is None or s.name in only]
    supported: dict[str, bool] = {}
    skipped: dict[str, str] = {}
    runnable: list[ReportScene] = []
    for s in suite:
        missing = [n for n in s.needs if not supported.setdefault(n, probe(n))]
        if missing:
            skipped[s.name] = f"the GPU path does not render {', '.join(missing)} yet"
        else:
            runnable.append(s)
    total = sum(len(k.settings) for s in runnable for k in s.knobs)
    bar = Progress(total, progress_stream)
    rows: list[Row] = []
    for s in runnable:
        base = _sized(s.scene, size)
        for knob in s.knobs:
            shared = None
            for label, value, patch in knob.settings:
                scene = Scene.model_validate(patch(base))
                if knob.reference == "each" or shared is None:
                    # A shared reference is the base scene's exact answer: knob settings change only
                    # the approximation, never what is approximated.
                    ref_scene = scene if knob.reference == "each" else Scene.model_validate(base)
                    ref = render_reference(ref_scene, supersample=knob.supersample)
                    if knob.reference == "shared":
                        shared = ref
                ms, pixels = time_gpu(scene, repeats)
                m, masked = measure(pixels, ref, knob.region)
                wrong = shadow_state_wrong(ref, shadow_layer(scene)) if ref.casting_lights else None
                rows.append(Row(s.name, knob.name, label, value, ms, m.rmse, m.psnr, m.max, m.over_1, m.over_8,
                                knob.region, masked, wrong, knob.metric))
                bar.step(f"{s.name} {label}")
    slopes = []
    for s in runnable:
        for knob in s.knobs:
            kr = [r for r in rows if r.scene == s.name and r.knob == knob.name]
            for low, high, theory in knob.fits or ((0.0, math.inf, knob.theory),):
                fit = fit_slope(kr, low, high)
                if fit is not None:
                    name = knob.name if not knob.fits else f"{knob.name} {low:g}–{high:g}"
                    slopes.append(Slope(s.name, name, fit[0], fit[1], theory, knob.metric))
    return rows, slopes, skipped


def format_tables(rows: list[Row], slopes: list[Slope], skipped: dict[str, str]) -> str:
    out = []
    scenes = list(dict.fromkeys(r.scene for r in rows))
    for name in scenes:
        out.append(f"\n{name}")
        rs = [r for r in rows if r.scene == name]
        shadows = any(r.shadow_state_wrong is not None for r in rs)
        extra = " state wrong |" if shadows else ""
        out.append(f"| setting | median ms | RMSE | PSNR dB | max | > 1/255 | pixels |{extra}")
        out.append("| --- | ---: | ---: | ---: | ---: | ---: | --- |" + (" ---: |" if shadows else ""))
        for r in rs:
            cell = "" if not shadows else (" – |" if r.shadow_state_wrong is None else f" {r.shadow_state_wrong:.5f} |")
            out.append(f"| {r.setting} | {r.median_ms:.2f} | {r.rmse:.5f} | {r.psnr:.1f} | {r.max:.4f} | "
                       f"{r.over_1:.4f} | {r.region} |{cell}")
    if slopes:
        out.append("\nfitted convergence slopes (log error against log setting)")
        for s in slopes:
            theory = "" if s.theory is None else f" (theory {s.theory:+.1f})"
            what = " (lit/shadowed state wrong)" if s.metric == "shadow_state" else ""
            out.append(f"  {s.scene} / {s.knob}{what}: {s.slope:+.2f} over {s.points} settings{theory}")
    for name, why in skipped.items():
        out.append(f"\n{name}: skipped, {why}")
    return "\n".join(out)


def write_csv(rows: list[Row], path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([f.name for f in dataclasses.fields(Row)])
        for r in rows:
            w.writerow([getattr(r, f.name) for f in dataclasses.fields(Row)])


def pareto(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both time and error, by increasing time."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def plot(rows: list[Row], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    scenes = list(dict.fromkeys(r.scene for r in rows))
    cols = min(3, len(scenes))
    nrows = math.ceil(len(scenes) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(5 * cols, 4 * nrows), squeeze=False)
    for ax, name in zip(axes.ravel(), scenes):
        rs = [r for r in rows if r.scene == name]
        state = all(r.metric == "shadow_state" for r in rs)
        # A share of zero (no pixel wrong) is drawn at the floor of the axis.
        floor = min([r.error for r in rs if r.error] or [1e-6]) / 3
        for knob in dict.fromkeys(r.knob for r in rs):
            kr = [r for r in rs if r.knob == knob]
            ax.plot([r.median_ms for r in kr], [max(r.error, floor) for r in kr], "o-", label=knob, alpha=0.8)
            for r in kr:
                ax.annotate(r.setting.split("=")[-1] + ("" if r.error else " (0)"), (r.median_ms, max(r.error, floor)),
                            fontsize=6, xytext=(3, 3), textcoords="offset points")
        pts = [(r.median_ms, max(r.error, floor)) for r in rs]
        front = pareto(pts)
        ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "k--", lw=1, label="Pareto front")
        ax.scatter([pts[i][0] for i in front], [pts[i][1] for i in front], s=60, facecolors="none",
                   edgecolors="k")
        if not state:
            ax.axhline(Q_RMS, color="grey", lw=0.8, ls=":", label="8-bit rounding")
        ax.set_xscale("log")
        ax.set_yscale("log")
        # At least a decade on each axis: a knob that barely changes the time (or the error)
        # shows as a vertical (horizontal) cluster instead of a stretched, unlabelled axis.
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts] + ([] if state else [Q_RMS])
        for vals, setter in ((xs, ax.set_xlim), (ys, ax.set_ylim)):
            lo, hi = min(vals), max(vals)
            if hi < 10 * lo:
                mid = math.sqrt(lo * hi)
                setter(mid / 10 ** 0.5 / 1.2, mid * 10 ** 0.5 * 1.2)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_title(name)
        ax.set_xlabel("median GPU time (ms)")
        ax.set_ylabel("share of pixels lit/shadowed wrongly" if state else "RMSE against the reference")
        ax.legend(fontsize=7)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes.ravel()[len(scenes):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(quick: bool, out_dir: Path, size=None, repeats=None, only=None, stream=None) -> dict:
    """Run, print the tables and slopes, write report.csv and report.png under out_dir."""
    t0 = time.perf_counter()
    rows, slopes, skipped = run_study(quick, size, repeats, only)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out_dir / "report.csv")
    plot(rows, out_dir / "report.png")
    from ..worker import default_thread
    dev = default_thread().renderer.device
    text = (f"shaded report{' --quick' if quick else ''}: {len(rows)} settings in "
            f"{time.perf_counter() - t0:.1f} s on {dev.renderer}\n{format_tables(rows, slopes, skipped)}")
    # The same text beside the CSV and the plot: the documentation includes it (docs/accuracy.md).
    (out_dir / "report.md").write_text(text + "\n", encoding="utf-8")
    print(text, file=stream)
    print(f"\nwrote {out_dir / 'report.csv'}, {out_dir / 'report.md'} and {out_dir / 'report.png'}", file=stream)
    return {"rows": rows, "slopes": slopes, "skipped": skipped}
