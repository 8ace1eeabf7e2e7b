"""`camera.fit`: the camera placed so that the scene's objects (or the ones named) fill the view.

Resolved once, while the scene validates, into an ordinary camera (position,
target and, orthographic, height), so that the GL path, the reference and
the probe all see the camera that was used, and the response can state it.

The points fitted are what is drawn: a mesh's vertices under its
transform, a box's or plane's corners, a curved primitive's tessellation
(past `TESSELLATED_FIT_OBJECTS` objects, its bounding box's corners).
The view direction is the one from `position` to `target` when the client
wrote either, else a three-quarter view from above the front right
(`THREE_QUARTER`). The target is the centre of the points' bounds; the
distance is the least at which every point lies inside the frustum shrunk
by `margin`, and the target then moves across the view until the projected
bounds are centred (the fraction of the half-frame left empty on each side):

    d = max_i max(|x_i| / (t_x (1 − m)), |y_i| / (t_y (1 − m))) − z_i

with x, y, z a point's coordinates about the target along the camera's
right, up and forward, and t_x, t_y the tangents of the half fields of
view. Orthographic: `height` = max(2 max|y_i|, 2 max|x_i| / aspect) / (1 − m),
the eye beyond the nearest point. All of it is float64 about the target, so
any scale from 10⁻⁶ to 10⁶ and any offset fit alike; near and far follow
automatically as for any camera without them.
"""
from __future__ import annotations

import math

import numpy as np

THREE_QUARTER = (math.sin(math.radians(35)) * math.cos(math.radians(25)), math.sin(math.radians(25)),
                 math.cos(math.radians(35)) * math.cos(math.radians(25)))


# Past this many objects, curved primitives are framed by their boxes' corners, not their tessellations.
TESSELLATED_FIT_OBJECTS = 256


def fitted_points(objs: list) -> np.ndarray:
    """World points (k, 3) that bound what `objs` draw: mesh vertices, boxes' and planes' corners, the
    vertices of curved primitives' tessellations (their boxes' corners when there are many objects)."""
    from ..geometry import box_corners, build_surface, shape_bounds

    out = []
    few = len(objs) <= TESSELLATED_FIT_OBJECTS
    for o in objs:
        m = o.transform.to_matrix()
        if o.shape == "mesh" or (few and o.shape not in ("box", "plane")):
            v = o.arrays[0] if o.shape == "mesh" else build_surface(o).positions
            out.append(v @ m[:3, :3].T + m[:3, 3])
        else:
            out.append(box_corners(shape_bounds(o), m))
    return np.concatenate(out) if out else np.zeros((0, 3))


def fit_camera(camera, objs: list, width: int, height: int, given: set) -> dict:
    """The fitted camera's fields (position, target, height) for `objs`; given: the camera fields the
    client wrote. Raises ValueError when there is nothing to frame."""
    from .camera import Camera, camera_basis

    pts = fitted_points(objs)
    if len(pts) == 0:
        raise ValueError("camera.fit has no object to frame")
    lo, hi = pts.min(0), pts.max(0)
    centre = 0.5 * (lo + hi)
    if given & {"position", "target"}:
        direction = np.asarray(camera.target, dtype=np.float64) - np.asarray(camera.position, dtype=np.float64)
    else:
        direction = -np.asarray(THREE_QUARTER)
    probe = Camera.model_construct(position=(0.0, 0.0, 0.0), target=tuple(direction), up=camera.up)
    forward, rotation = camera_basis(probe)
    keep = 1.0 - camera.margin
    aspect = width / height
    extent = float(max(np.abs(hi - lo).max(), 1e-300))
    # A few rounds of centring: the target moves across the view until the projected bounds are
    # symmetric (exact at once for orthographic; perspective converges in two or three).
    for _ in range(4):
        rel = pts - centre
        x, y, z = rel @ rotation[0], rel @ rotation[1], rel @ forward
        if camera.projection == "perspective":
            ty = math.tan(math.radians(camera.fov) / 2.0)
            tx = ty * aspect
            d = float(np.max(np.maximum(np.abs(x) / (tx * keep), np.abs(y) / (ty * keep)) - z))
            # In front of every point, by a sliver of the extent: a flat object seen edge-on has d = 0.
            d = max(d, float(np.max(-z)) + 1e-3 * extent, 1e-3 * extent)
            u, v = x / (z + d), y / (z + d)
            shift = d * (0.5 * (u.max() + u.min()) * rotation[0] + 0.5 * (v.max() + v.min()) * rotation[1])
        else:
            shift = 0.5 * (x.max() + x.min()) * rotation[0] + 0.5 * (y.max() + y.min()) * rotation[1]
        if not np.abs(shift).max() > 1e-9 * extent:
            break
        centre = centre + shift
    rel = pts - centre
    x, y, z = rel @ rotation[0], rel @ rotation[1], rel @ forward
    if camera.projection == "perspective":
        view = {}
    else:
        h = max(2.0 * float(np.abs(y).max()), 2.0 * float(np.abs(x).max()) / aspect, 1e-3 * extent) / keep
        d = float(np.max(-z)) + extent
        view = {"height": h}
    eye = centre - d * forward
    return {"position": tuple(float(c) for c in eye), "target": tuple(float(c) for c in centre), **view}
