"""Textures: texel-exact addressing, filters, modes, procedural kinds, sRGB, bad uploads, the cache."""
from __future__ import annotations

import base64
import io
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from support.exact import shade, unit
from support.texturing import (checker, fake_sphere, head_on_plane, lookup, near_integer, noise, pixel_uv, png_uri,
                       srgb_decode, srgb_encode, stripes, texel_index, to_byte)
from renderer.scene import Scene

pytestmark = pytest.mark.gl

RNG = np.random.default_rng(7)
# A non-power-of-two image, 5 columns × 3 rows of distinct colours; row 0 of TOP_DOWN is the top.
TOP_DOWN = RNG.integers(0, 256, size=(3, 5, 3), dtype=np.uint8)
BOTTOM_UP = TOP_DOWN[::-1]               # texel (c, r) = BOTTOM_UP[r, c]
W, H = 40, 24                            # 8 pixels per texel across, 8 down


def _replace(image, **tex):
    return {"image": image, "mode": "replace", "filter": "nearest", **tex}


def _expected_nearest(img_bottom_up, width, height, wrap, repeat=(1, 1), offset=(0, 0)):
    rows, cols = img_bottom_up.shape[:2]
    s, t = lookup(*pixel_uv(width, height), repeat, offset)
    return img_bottom_up[texel_index(t, rows, wrap), texel_index(s, cols, wrap)]


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_nearest_is_texel_exact_head_on(render, wrap):
    img = render(head_on_plane(W, H, _replace(png_uri(TOP_DOWN), wrap=wrap)))
    expected = _expected_nearest(BOTTOM_UP, W, H, wrap)
    assert np.array_equal(img, expected)
    # the image appears upright: the top-left pixel is the image's top-left texel,
    # the last column and the bottom row are there too
    assert np.array_equal(img[0, 0], TOP_DOWN[0, 0]) and np.array_equal(img[-1, -1], TOP_DOWN[-1, -1])


def test_repeat_two_shows_the_image_twice(render):
    img = render(head_on_plane(W * 2, H * 2, _replace(png_uri(TOP_DOWN), repeat=[2, 2])))
    assert np.array_equal(img[:H, :W], img[H:, W:]) and np.array_equal(img[:H, :W], img[:H, W:])
    assert np.array_equal(img[:H, :W], render(head_on_plane(W, H, _replace(png_uri(TOP_DOWN)))))
    assert np.array_equal(img, _expected_nearest(BOTTOM_UP, W * 2, H * 2, "repeat", (2, 2)))


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_outside_the_unit_square_follows_wrap(render, wrap):
    # (s, t) from −1 to 2: three copies under repeat, edges stretched under clamp, folded under mirror.
    tex = _replace(png_uri(TOP_DOWN), wrap=wrap, repeat=[3, 3], offset=[-1, -1])
    img = render(head_on_plane(W, H, tex))
    assert np.array_equal(img, _expected_nearest(BOTTOM_UP, W, H, wrap, (3, 3), (-1, -1)))


@pytest.mark.parametrize("wrap,texel", [("clamp", (4, 2)), ("mirror", (4, 2)), ("repeat", (0, 0))])
def test_s_t_exactly_one(render, wrap, texel):
    # repeat 0 and offset 1 put (s, t) = (1, 1) exactly at every pixel: clamp (and mirror's fold,
    # 1 − |1 − 1| = 1) read the last column and row; repeat wraps 1 to 0.
    img = render(head_on_plane(16, 16, _replace(png_uri(TOP_DOWN), wrap=wrap, repeat=[0, 0], offset=[1, 1])))
    c, r = texel
    assert (img == BOTTOM_UP[r, c]).all()


@pytest.mark.parametrize("filt", ["nearest", "linear", "mipmap"])
def test_one_by_one_image(render, filt):
    one = np.array([[[200, 30, 90]]], dtype=np.uint8)
    img = render(head_on_plane(16, 8, _replace(png_uri(one), filter=filt, repeat=[3, 2])))
    assert (img == one[0, 0]).all()


def test_linear_filter_interpolates_between_texel_centres(render):
    # 4×1 grey ramp, clamp: value(s) = lerp of the texels at centres (c + 0.5)/4.
    ramp = np.array([[[0] * 3, [80] * 3, [160] * 3, [240] * 3]], dtype=np.uint8)
    img = render(head_on_plane(64, 4, _replace(png_uri(ramp), filter="linear", wrap="clamp")))
    u, _ = pixel_uv(64, 4)
    x = np.clip(u[0] * 4 - 0.5, 0, 3)
    expected = np.interp(x, [0, 1, 2, 3], [0, 80, 160, 240])
    assert np.abs(img[2, :, 0].astype(float) - expected).max() <= 1.5


def test_mipmap_averages_when_minified(render):
    # A 1-texel checker of 64×64 texels drawn on 8×8 pixels: mip level 3 is uniform grey.
    fine = ((np.indices((64, 64)).sum(0) % 2) * 255).astype(np.uint8)
    fine = np.repeat(fine[..., None], 3, axis=-1)
    mip = render(head_on_plane(8, 8, _replace(png_uri(fine), filter="mipmap"))).astype(int)
    near = render(head_on_plane(8, 8, _replace(png_uri(fine), filter="nearest"))).astype(int)
    assert np.abs(mip - 127.5).max() <= 3
    assert set(np.unique(near)) <= {0, 255}


def test_mesh_keeps_its_own_uvs(render):
    # A two-triangle quad with inline uvs, seen head-on, is texel-exact like the plane.
    pw = 2.0 * W / H
    v = [[-pw / 2, -1, 0], [pw / 2, -1, 0], [pw / 2, 1, 0], [-pw / 2, 1, 0]]
    scene = head_on_plane(W, H)
    scene["objects"] = [{"shape": "mesh", "vertices": v, "faces": [[0, 1, 2], [0, 2, 3]],
                         "uvs": [[0, 0], [1, 0], [1, 1], [0, 1]], "texture": _replace(png_uri(TOP_DOWN))}]
    assert np.array_equal(render(scene), _expected_nearest(BOTTOM_UP, W, H, "repeat"))


@pytest.mark.parametrize("field", ["texture", "bump"])
def test_mesh_without_uvs_cannot_take_a_texture(client, field):
    source = {"procedural": {"kind": "checker"}}
    obj = {"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]],
           field: source if field == "texture" else {"height": source}}
    r = client.post("/render", json={"objects": [obj]})
    assert r.status_code == 422
    assert "texture coordinates" in r.text and "uvs" in r.text


# ---------------------------------------------------------------- modes

def _lit_plane_scene(mode, lights, material):
    red = np.zeros((1, 1, 3), dtype=np.uint8)
    red[..., 0] = 255
    return {"width": 96, "height": 96, "camera": {"position": [0, 0, 3]}, "lights": lights,
            "objects": [{"shape": "plane", "size": [3, 3], "transform": {"rotate": [90, 0, 0]},
                         "material": material, "texture": {"image": png_uri(red), "mode": mode}}]}


def test_modulate_keeps_a_white_highlight_on_a_red_texture(render):
    light = {"type": "point", "position": [0.3, 0.2, 1.5]}
    material = {"specular": 1.0, "shininess": 20, "diffuse": 0.7, "ambient": 0.3, "emission": [0, 0.05, 0]}
    scene = _lit_plane_scene("modulate", [light], material)
    img = render(scene).astype(int)
    peak = np.unravel_index(img.sum(-1).argmax(), img.shape[:2])
    assert (img[peak] >= 250).all(), img[peak]               # the highlight is the light's white
    assert img[5, 5, 1] == 0 and img[5, 5, 2] == 0 and img[5, 5, 0] > 40   # elsewhere red only
    # T ⊙ (emission + ambient + diffuse) + specular, in float64, at a few pixels
    from support.exact import camera_ray, hit_plane
    cam = scene["camera"]
    T = np.array([1.0, 0, 0])
    for col, row in [(48, 48), (20, 70), (70, 30), (peak[1], peak[0])]:
        o, d = camera_ray(cam, 96, 96, col, row)
        P = hit_plane(o, d, (0, 0, 0), (0, 0, 1))
        N, V = np.array([0, 0, 1.0]), unit(o - P)
        lit = shade(P, N, V, [light], (0.3,) * 3, (0.7,) * 3, (0, 0, 0), 20, (0.2,) * 3, emission=(0, 0.05, 0))
        spec = shade(P, N, V, [light], (0, 0, 0), (0, 0, 0), (1.0,) * 3, 20, (0, 0, 0))
        assert np.abs(img[row, col] - to_byte(T * lit + spec)).max() <= 1, (col, row)


def test_replace_ignores_every_light(render):
    tex = _replace(png_uri(TOP_DOWN))
    lights = [{"type": "point", "position": [0, 0, 2], "ambient": 0.5},
              {"type": "spot", "position": [1, 1, 3], "direction": [-1, -1, -3], "color": [0, 1, 0]},
              {"type": "directional", "direction": [0, 0, -1], "intensity": 3}]
    material = {"specular": 1, "emission": [0.5, 0.5, 0.5], "color": [0.2, 0.3, 0.4]}
    lit = render(head_on_plane(W, H, tex, lights=lights, material=material, ambient=0.7))
    dark = render(head_on_plane(W, H, tex, lights=[], ambient=0))
    assert np.array_equal(lit, dark)
    assert np.array_equal(lit, _expected_nearest(BOTTOM_UP, W, H, "repeat"))


def test_replace_layers(render):
    tex = {"procedural": {"kind": "checker", "scale": 2}, "mode": "replace"}
    lights = [{"type": "directional", "direction": [0, 0, -1]}]
    scene = head_on_plane(16, 16, tex, lights=lights, material={"specular": 1})
    combined = render(scene)
    for layer, want in [("ambient", combined), ("diffuse", 0), ("specular", 0)]:
        img = render({**scene, "output": {"layer": layer}})
        assert np.array_equal(img, np.broadcast_to(want, img.shape)), layer


# ---------------------------------------------------------------- procedural

PROC_W, PROC_H = 96, 64
REPEAT, OFFSET = (1.5, 2.0), (-0.75, 0.3)
C0, C1 = (0.3, 0.6, 0.9), (0.95, 0.2, 0.05)


def _procedural(render, kind, **params):
    proc = {"kind": kind, **params}
    tex = {"procedural": proc, "mode": "replace", "repeat": list(REPEAT), "offset": list(OFFSET)}
    img = render(head_on_plane(PROC_W, PROC_H, tex)).astype(int)
    s, t = lookup(*pixel_uv(PROC_W, PROC_H), REPEAT, OFFSET)
    return img, s, t


@pytest.mark.parametrize("kind", ["checker", "stripes"])
def test_checker_and_stripes_match_their_formula(render, kind):
    img, s, t = _procedural(render, kind, scale=5, colors=[C0, C1])
    fn = checker if kind == "checker" else stripes
    expected = to_byte(fn(s, t, 5, C0, C1))
    edge = near_integer(s * 5) | (near_integer(t * 5) if kind == "checker" else False)
    assert (~edge).sum() > 0.9 * edge.size
    assert np.abs(img - expected)[~edge].max() <= 1
    assert len(np.unique(img.reshape(-1, 3), axis=0)) == 2


def test_fake_sphere_matches_its_formula(render):
    img, s, t = _procedural(render, "fake_sphere")
    r = np.hypot(s - 0.5, t - 0.5)
    keep = np.abs(r - 0.3) > 1e-3
    assert np.abs(img - to_byte(fake_sphere(s, t)))[keep].max() <= 1
    assert (r < 0.3).sum() > 200                          # the disc is in view


@pytest.mark.parametrize("seed", [0, 12345, 2**31 - 1])
def test_noise_matches_the_hash_definition(render, seed):
    # OFFSET is negative: lattice indices below zero exercise the signed → unsigned conversion.
    img, s, t = _procedural(render, "noise", scale=7, colors=[C0, C1], seed=seed)
    assert (s < 0).any()
    expected = to_byte(noise(s, t, 7, C0, C1, seed))
    assert np.abs(img - expected).max() <= 1
    assert img.std() > 5


def test_noise_seeds_differ(render):
    a, _, _ = _procedural(render, "noise", seed=1)
    b, _, _ = _procedural(render, "noise", seed=2)
    assert not np.array_equal(a, b)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_texture_is_sampled_per_pixel_in_every_shading_mode(render, shading):
    tex = _replace(png_uri(TOP_DOWN))
    img = render(head_on_plane(W, H, tex, shading=shading))
    assert np.array_equal(img, _expected_nearest(BOTTOM_UP, W, H, "repeat"))


# ---------------------------------------------------------------- uv layer, sRGB

def test_uv_layer_shows_the_texture_lookup(render):
    tex = {"procedural": {"kind": "checker"}, "repeat": [2, 3], "offset": [0.1, 0.2]}
    img = render(head_on_plane(64, 64, tex, output={"layer": "uv"})).astype(int)
    s, t = lookup(*pixel_uv(64, 64), (2, 3), (0.1, 0.2))
    keep = ~(near_integer(s, 0.02) | near_integer(t, 0.02))
    assert np.abs(img[..., 0] - to_byte(s - np.floor(s)))[keep].max() <= 1
    assert np.abs(img[..., 1] - to_byte(t - np.floor(t)))[keep].max() <= 1
    plain = render(head_on_plane(64, 64, None, output={"layer": "uv"})).astype(int)
    u, v = pixel_uv(64, 64)
    assert np.abs(plain[..., 0] - to_byte(u)).max() <= 1 and np.abs(plain[..., 1] - to_byte(v)).max() <= 1


def test_srgb_decodes_colour_textures_before_lighting(render):
    grey = np.arange(0, 256, 4, dtype=np.uint8).reshape(8, 8)
    img = np.stack([grey, grey[::-1], grey.T], -1)
    tex = {"image": png_uri(img), "filter": "nearest"}
    # replace: encode(decode(v)) = v
    out = render(head_on_plane(64, 64, {**tex, "mode": "replace"}, output={"encoding": "srgb"})).astype(int)
    expected = _expected_nearest(img[::-1], 64, 64, "repeat").astype(int)
    assert np.abs(out - expected).max() <= 1
    # modulate by k_a = 0.5 (ambient 1, no lights): encode(0.5 · decode(v))
    half = render(head_on_plane(64, 64, tex, material={"ambient": 0.5}, output={"encoding": "srgb"})).astype(int)
    want = to_byte(srgb_encode(0.5 * srgb_decode(expected / 255.0)))
    assert np.abs(half - want).max() <= 1
    # linear output reads the stored values as they are
    lin = render(head_on_plane(64, 64, tex, material={"ambient": 0.5})).astype(int)
    assert np.abs(lin - to_byte(0.5 * expected / 255.0)).max() <= 1


# ---------------------------------------------------------------- bad uploads

def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _huge_png_header() -> bytes:
    ihdr = struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0)
    idat = zlib.compress(b"\x00" * 1024)
    return b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", ihdr) + _png_chunk(b"IDAT", idat) + _png_chunk(b"IEND", b"")


def _encoded(fmt: str, size=(8, 8)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, (10, 200, 30)).save(buf, format=fmt)
    return buf.getvalue()


def _b64(data: bytes, mime: str = "image/png") -> str:
    return f"data:{mime};base64," + base64.b64encode(data).decode()


BAD_IMAGES = {
    "truncated png": (_b64(_encoded("PNG", (64, 64))[:60]), "could not be decoded"),
    "100000×100000 png header": (_b64(_huge_png_header()), "100000"),
    "gif": (_b64(_encoded("GIF"), "image/gif"), "not supported"),
    "gif bytes as png": (_b64(_encoded("GIF")), "could not be decoded as PNG, JPEG or WebP"),
    "svg": (_b64(b'<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8"/>', "image/svg+xml"),
            "not supported"),
    "svg bytes as png": (_b64(b'<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8"/>'),
                         "could not be decoded"),
    "base64 garbage": ("data:image/png;base64,@@not*base64!!", "not valid base64"),
}


@pytest.mark.parametrize("name", list(BAD_IMAGES))
@pytest.mark.parametrize("field", ["texture", "bump"])
def test_bad_images_are_422_and_the_server_keeps_serving(client, name, field):
    data, message = BAD_IMAGES[name]
    source = {"image": data}
    obj = {"shape": "sphere", field: source if field == "texture" else {"height": source}}
    r = client.post("/render", json={"width": 16, "height": 16, "objects": [obj]})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert any(message in d["msg"] for d in detail), detail
    assert any(field in d["loc"] for d in detail), detail
    ok = client.post("/render", json={"width": 16, "height": 16, "objects": [
        {"shape": "sphere", "texture": {"image": png_uri(TOP_DOWN)}}]})
    assert ok.status_code == 200 and ok.headers["content-type"] == "image/png"


def test_webp_and_jpeg_textures_render(render):
    for fmt, mime in [("WEBP", "image/webp"), ("JPEG", "image/jpeg")]:
        img = render(head_on_plane(8, 8, {"image": _b64(_encoded(fmt), mime), "mode": "replace"}))
        assert np.abs(img.astype(int) - [10, 200, 30]).max() <= 6, fmt


# ---------------------------------------------------------------- the texture cache

def test_textures_upload_once_per_content():
    from renderer.pipeline import Renderer
    r = Renderer()
    try:
        tex = {"image": png_uri(TOP_DOWN)}
        scene = Scene.model_validate({"width": 16, "height": 16, "objects": [
            {"shape": "sphere", "texture": tex}, {"shape": "box", "texture": {**tex, "wrap": "clamp"}},
            {"shape": "plane", "bump": {"height": tex}}]})
        u0 = r.textures.uploads
        first = r.render(scene)
        assert r.textures.uploads - u0 == 1 and first.uploads >= 1
        second = r.render(scene)
        assert r.textures.uploads - u0 == 1 and second.uploads == 0 and second.compiles == 0
        # the same content under sRGB is a second GL texture (sRGB internal format); heights stay linear
        r.render(Scene.model_validate({**scene.model_dump(), "output": {"encoding": "srgb"}}))
        assert r.textures.uploads - u0 == 2 and len(r.textures) == 2
    finally:
        r.release()


def test_texture_cache_is_bounded_and_keeps_a_frames_textures():
    from renderer.pipeline import Renderer
    r = Renderer()
    try:
        r.textures.capacity = 2
        colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0)]
        objs = []
        for k, c in enumerate(colours):
            one = np.array([[c]], dtype=np.uint8)
            objs.append({"shape": "plane", "size": [0.5, 2], "transform": {"rotate": [90, 0, 0],
                         "translate": [-0.75 + 0.5 * k, 0, 0]},
                         "texture": {"image": png_uri(one), "mode": "replace"}})
        scene = Scene.model_validate({"width": 32, "height": 16, "lights": [], "objects": objs,
                                      "camera": {"projection": "orthographic", "height": 1}})
        img = r.render(scene).pixels
        # four textures in one frame although the cache holds two: each object still shows its own
        for k, c in enumerate(colours):
            assert np.array_equal(img[8, 4 + 8 * k], c)
        assert len(r.textures) == 2 and r.textures.evictions == 2
        assert r.render(scene).uploads == 4         # evicted ones come back
    finally:
        r.release()
