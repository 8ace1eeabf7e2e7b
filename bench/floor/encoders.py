"""Raw encoder times on a rendered bench frame: the encode half of the floor.

    python -m bench.floor.encoders [SCENE] [--frames 30]

The frame is the bench scene from the floor loop (so the picture has the
bench scene's content and entropy). Every PNG encoder's output is decoded
with Pillow and compared with the source pixels: a lossless encoder that
changes a pixel is reported as such, never timed as a winner. Encoders from
packages that are not installed are listed as missing, with the package.
"""
from __future__ import annotations

import argparse
import io
import struct
import sys
import time
import zlib


import numpy as np
from PIL import Image

from bench.common import git_revision, load_scene, machine, markdown_table, median, scene_argument, spun, variant


def pillow(fmt: str, **kw):
    def enc(px: np.ndarray) -> bytes:
        buf = io.BytesIO()
        Image.fromarray(px).save(buf, format=fmt, **kw)
        return buf.getvalue()
    return enc


def png_chunks(px: np.ndarray, compress) -> bytes:
    """A PNG from rows with filter type 0, the IDAT made by `compress(bytes) -> zlib stream`."""
    h, w, c = px.shape
    rows = np.empty((h, 1 + w * c), dtype=np.uint8)
    rows[:, 0] = 0
    rows[:, 1:] = px.reshape(h, -1)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6 if c == 4 else 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", compress(rows.tobytes())) + chunk(b"IEND", b"")


def candidates() -> dict[str, object]:
    """name → encoder, or the reason it is missing. Lossless ones first."""
    out: dict[str, object] = {
        "Pillow PNG level 1": pillow("PNG", compress_level=1),
        "Pillow PNG level 6": pillow("PNG", compress_level=6),
        "Pillow PNG level 9": pillow("PNG", compress_level=9),
    }
    try:
        import fpng
        out["fpng"] = lambda px: fpng.from_bytes(px.tobytes(), px.shape[1], px.shape[0], px.shape[2])
    except ImportError:
        out["fpng"] = "pip install fpng"
    try:
        import imagecodecs
        out["imagecodecs PNG level 1"] = lambda px: imagecodecs.png_encode(px, level=1)
        out["imagecodecs spng level 1"] = lambda px: imagecodecs.spng_encode(px, level=1)
    except ImportError:
        out["imagecodecs PNG level 1"] = "pip install imagecodecs"
    try:
        from zlib_ng import zlib_ng
        out["zlib-ng level 1, filter none"] = lambda px: png_chunks(px, lambda b: zlib_ng.compress(b, 1))
    except ImportError:
        out["zlib-ng level 1, filter none"] = "pip install zlib-ng"
    try:
        from isal import isal_zlib
        out["ISA-L level 1, filter none"] = lambda px: png_chunks(px, lambda b: isal_zlib.compress(b, 1))
    except ImportError:
        out["ISA-L level 1, filter none"] = "pip install isal"
    out["Pillow JPEG q90"] = pillow("JPEG", quality=90)
    out["Pillow WebP q90 method 0"] = pillow("WEBP", quality=90, method=0)
    out["Pillow WebP q90 method 6"] = pillow("WEBP", quality=90, method=6)
    try:
        import renderer.encode as shaded_encode
        from renderer.scene import Output
        fast = Output(compression="fast")
        out["shaded `compression: fast`"] = lambda px: shaded_encode.encode_image(px, fast)

        def one_stripe(px: np.ndarray) -> bytes:
            # The same writer with its stripes off: what the parallel deflate saves on large frames.
            kept, shaded_encode.STRIPES = shaded_encode.STRIPES, 1
            try:
                return shaded_encode.encode_image(px, fast)
            finally:
                shaded_encode.STRIPES = kept
        out["shaded `compression: fast`, one stripe"] = one_stripe
    except ImportError:
        out["shaded `compression: fast`"] = "shaded is not importable"
    return out


def frames_of(scene: dict, n: int) -> list[np.ndarray]:
    from bench.floor.gl_loop import FloorLoop
    loop = FloorLoop(scene)
    out = [np.ascontiguousarray(loop.render(spun(scene, i))[::-1]) for i in range(n)]
    loop.release()
    return out


def measure(scene: dict, frames: int, rounds: int = 3) -> list[list[str]]:
    pics = frames_of(scene, frames)
    encs = candidates()
    times: dict[str, list[float]] = {n: [] for n, e in encs.items() if callable(e)}
    sizes: dict[str, int] = {}
    exact: dict[str, str] = {}
    for _ in range(rounds):
        for px in pics:          # alternate encoders frame by frame
            for name in times:
                t0 = time.perf_counter()
                data = encs[name](px)
                times[name].append((time.perf_counter() - t0) * 1e3)
                sizes[name] = len(data)
    for name in times:
        if "JPEG" in name or "WebP" in name:
            exact[name] = "lossy"
            continue
        data = encs[name](pics[-1])
        back = np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))
        exact[name] = "identical" if np.array_equal(back, pics[-1]) else "DIFFERENT"
    base = median(times["Pillow PNG level 1"])
    rows = [[n, f"{median(t):.2f}", f"{median(t) / base:.2f}×", f"{sizes[n] / 1024:.0f}", exact[n]]
            for n, t in times.items()]
    rows += [[n, "–", "–", "–", f"not installed ({e})"] for n, e in encs.items() if not callable(e)]
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--variants", default="bench,1024")
    args = ap.parse_args()
    base = load_scene(args.scene)
    print(f"# bench/floor encoders — {machine()}, commit {git_revision()}, medians of {3 * args.frames} encodes\n")
    for name in args.variants.split(","):
        s = variant(base, name)
        print(f"**{name}** ({s['width']}×{s['height']})\n")
        print(markdown_table(["encoder", "ms", "vs Pillow level 1", "KiB", "pixels"], measure(s, args.frames)) + "\n",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
