"""Error metrics of a render against the reference, and the masks they use.

All errors are on the 0–1 scale of the stored (encoded) values, over every
channel of the image (alpha included when present):

* ``rmse``: root-mean-square error; ``psnr``: 20·log10(1 / rmse) dB, capped
  at 100 for identical images; ``max``: the largest absolute error;
* ``over_1`` / ``over_8``: the share of pixels off by more than 1/255 /
  8/255 in any channel.

They are given on all pixels and on the *interior*: all pixels minus the
masked ones, which are pixels on a silhouette or object boundary of the
reference (and their 4-neighbours), pixels on a shadow edge of the
reference, pixels whose centre lies within 0.05 pixel of a jump of a
discontinuous texture (nearest-filtered image, checker, stripes,
fake_sphere), and pixels that one image covers and the other does not
(covered = alpha > 0 with `output.alpha`, else a value other than the
background's). ``masked_share`` is the share of pixels masked.
``shadow_state_wrong``: among pixels the reference covers, the share
whose lit/shadowed state (mean visibility of the casting lights < ½)
differs from the render's `shadow` layer.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

PSNR_CAP = 100.0


@dataclasses.dataclass(frozen=True)
class Metrics:
    rmse: float
    psnr: float
    max: float
    over_1: float
    over_8: float

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _as_unit(img: np.ndarray) -> np.ndarray:
    img = np.asarray(img)
    return img.astype(np.float64) / 255.0 if img.dtype == np.uint8 else img.astype(np.float64)


def image_metrics(a: np.ndarray, b: np.ndarray, mask: np.ndarray | None = None) -> Metrics:
    """Metrics of a against b, both (h, w, c) uint8 (or floats on 0–1); mask (h, w): pixels to use."""
    d = np.abs(_as_unit(a) - _as_unit(b))
    if mask is not None:
        d = d[mask]
    else:
        d = d.reshape(-1, d.shape[-1])
    if d.size == 0:
        return Metrics(0.0, PSNR_CAP, 0.0, 0.0, 0.0)
    rmse = float(np.sqrt(np.mean(d * d)))
    psnr = PSNR_CAP if rmse == 0 else min(PSNR_CAP, 20.0 * math.log10(1.0 / rmse))
    worst = d.max(axis=-1)
    # 1/255 in 8-bit steps: a difference of one code value is not "more than 1/255".
    tol = 1e-9
    return Metrics(rmse, psnr, float(worst.max()), float(np.mean(worst > 1 / 255 + tol)),
                   float(np.mean(worst > 8 / 255 + tol)))


def dilate(mask: np.ndarray, r: int = 1) -> np.ndarray:
    out = mask.copy()
    for _ in range(r):
        m = out.copy()
        m[1:] |= out[:-1]
        m[:-1] |= out[1:]
        m[:, 1:] |= out[:, :-1]
        m[:, :-1] |= out[:, 1:]
        out = m
    return out


def coverage(pixels: np.ndarray, background: np.ndarray) -> np.ndarray:
    """Pixels an image covers: alpha > 0 (4 channels) or a value other than the background's."""
    if pixels.shape[-1] == 4:
        return pixels[..., 3] > 0
    return (pixels[..., :3] != background[None, None, :3]).any(-1)


def interior_mask(ref, pixels: np.ndarray) -> np.ndarray:
    """Pixels compared as interior: see the module docstring. ref: a ReferenceImage."""
    covered_ref = ref.ids >= 0
    bg = ref.pixels[~covered_ref][0] if (~covered_ref).any() else None
    masked = dilate(ref.edges, 1) | dilate(ref.shadow_edges, 1) | ref.texture_edges
    if bg is not None:
        masked |= covered_ref != coverage(pixels, bg)
    return ~masked


@dataclasses.dataclass(frozen=True)
class Comparison:
    all: Metrics
    interior: Metrics
    masked_share: float
    shadow_state_wrong: float | None
    max_error: float

    def as_dict(self) -> dict:
        return {"all": self.all.as_dict(), "interior": self.interior.as_dict(),
                "masked_share": self.masked_share, "shadow_state_wrong": self.shadow_state_wrong}


def shadow_state_wrong(ref, shadow_layer: np.ndarray) -> float | None:
    """Among pixels the reference covers, the share whose lit/shadowed state (mean visibility of
    the casting lights < ½) differs from the render's `shadow` layer (uint8 (h, w, ≥1));
    None when no light casts shadows."""
    if not ref.casting_lights:
        return None
    covered = ref.ids >= 0
    ref_dark = ref.visibility[..., ref.casting_lights].mean(-1) < 0.5
    gl_dark = shadow_layer[..., 0].astype(np.float64) / 255.0 < 0.5
    return float(np.mean((ref_dark != gl_dark)[covered])) if covered.any() else 0.0


def compare(pixels: np.ndarray, ref, shadow_layer: np.ndarray | None = None) -> Comparison:
    """Compare a render (uint8 (h, w, c)) with a ReferenceImage.

    shadow_layer: the render's `shadow` layer (uint8 (h, w, ≥1)) when a light casts shadows.
    """
    interior = interior_mask(ref, pixels)
    m_all = image_metrics(pixels, ref.pixels)
    m_int = image_metrics(pixels, ref.pixels, interior)
    wrong = None if shadow_layer is None else shadow_state_wrong(ref, shadow_layer)
    return Comparison(m_all, m_int, float(1.0 - interior.mean()), wrong, m_all.max)
