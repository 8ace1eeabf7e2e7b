"""Small float64 helpers for pixel tests: camera rays and the spec's equation.

Independent of the renderer: only the scene model's numbers are shared.
"""
from __future__ import annotations

import math

import numpy as np


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def camera_ray(cam: dict, width: int, height: int, col: float, row: float):
    """(origin, unit direction) through the centre of pixel (col, row), row 0 at the top."""
    eye = np.asarray(cam.get("position", (0, 0, 5)), dtype=np.float64)
    target = np.asarray(cam.get("target", (0, 0, 0)), dtype=np.float64)
    f = unit(target - eye)
    r = unit(np.cross(f, cam.get("up", (0, 1, 0))))
    u = np.cross(r, f)
    x = 2.0 * (col + 0.5) / width - 1.0
    y = 1.0 - 2.0 * (row + 0.5) / height
    aspect = width / height
    if cam.get("projection", "perspective") == "orthographic":
        h = cam.get("height", 2.0)
        return eye + (x * aspect * r + y * u) * h / 2.0, f
    t = math.tan(math.radians(cam.get("fov", 45.0)) / 2.0)
    return eye, unit(f + x * t * aspect * r + y * t * u)


def pixel_of(cam: dict, width: int, height: int, p) -> tuple[float, float]:
    """(col, row) in pixel units (continuous) of world point p, row 0 at the top."""
    eye = np.asarray(cam.get("position", (0, 0, 5)), dtype=np.float64)
    target = np.asarray(cam.get("target", (0, 0, 0)), dtype=np.float64)
    f = unit(target - eye)
    r = unit(np.cross(f, cam.get("up", (0, 1, 0))))
    u = np.cross(r, f)
    d = np.asarray(p, dtype=np.float64) - eye
    z = d @ f
    t = math.tan(math.radians(cam.get("fov", 45.0)) / 2.0)
    aspect = width / height
    x = (d @ r) / (z * t * aspect)
    y = (d @ u) / (z * t)
    return (x + 1.0) * width / 2.0 - 0.5, (1.0 - y) * height / 2.0 - 0.5


def hit_sphere(o, d, centre, radius):
    oc = o - np.asarray(centre, dtype=np.float64)
    b = oc @ d
    c = oc @ oc - radius * radius
    disc = b * b - c
    if disc < 0:
        return None
    t = -b - math.sqrt(disc)
    return o + t * d


def hit_plane(o, d, point, normal):
    n = unit(normal)
    denom = d @ n
    t = ((np.asarray(point, dtype=np.float64) - o) @ n) / denom
    return o + t * d


def shade(P, N, V, lights, ka, kd, ks, shininess, ambient, model="phong", emission=(0, 0, 0)):
    """The spec's equation, float64, unclamped. lights: list of dicts in the scene's form."""
    ka, kd, ks = (np.asarray(x, dtype=np.float64) for x in (ka, kd, ks))
    total_amb = np.asarray(ambient, dtype=np.float64) + sum(
        (np.asarray(l.get("ambient", (0, 0, 0)), dtype=np.float64) for l in lights), np.zeros(3))
    I = np.asarray(emission, dtype=np.float64) + ka * total_amb
    for l in lights:
        col = np.asarray(l.get("color", (1, 1, 1)), dtype=np.float64) * l.get("intensity", 1.0)
        spc = np.asarray(l.get("specular") or l.get("color", (1, 1, 1)), dtype=np.float64) * l.get("intensity", 1.0)
        att = 1.0
        fspot = 1.0
        if l["type"] == "directional":
            L = -unit(l["direction"])
        else:
            to = np.asarray(l["position"], dtype=np.float64) - P
            dist = np.linalg.norm(to)
            L = to / dist
            c, li, q = l.get("attenuation", (1, 0, 0))
            att = 1.0 / (c + li * dist + q * dist * dist)
            if l["type"] == "spot":
                D = unit(l["direction"])
                cosb = D @ (-L)
                cut = math.radians(l.get("cutoff", 30))
                if cosb >= math.cos(cut):
                    fspot = cosb ** l.get("exponent", 0) if l.get("exponent", 0) else 1.0
                    p = l.get("penumbra", 0)
                    if p > 0:
                        e0, e1 = math.cos(cut), math.cos(cut * (1 - p))
                        tt = min(max((cosb - e0) / (e1 - e0), 0), 1)
                        fspot *= tt * tt * (3 - 2 * tt)
                else:
                    fspot = 0.0
        ndl = N @ L
        if ndl <= 0:
            continue
        if model == "phong":
            R = 2 * ndl * N - L
            c = max(R @ V, 0.0)
        else:
            c = max(N @ unit(L + V), 0.0)
        spec = 1.0 if shininess == 0 else c ** shininess
        I = I + att * fspot * (kd * col * ndl + ks * spc * spec)
    return I


def to_byte(I) -> np.ndarray:
    return np.round(np.clip(np.asarray(I, dtype=np.float64), 0, 1) * 255.0)
