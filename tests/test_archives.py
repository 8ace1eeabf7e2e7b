"""Zip archives of a model and its companions: bounded before decompression, names kept inside, entries read
only when asked for. No GL."""
from __future__ import annotations

import io
import pathlib
import posixpath
import struct
import zipfile

import pytest

from renderer.limits import Limits
from renderer.scene import archives
from renderer.scene.archives import ARCHIVE_MAX_ENTRIES, read_zip
from renderer.scene.model_file import Companions
from renderer.scene.obj_file import read_obj

LIMITS = Limits()
DATA = pathlib.Path(__file__).parent / "data" / "models"
TRIANGLE = b"mtllib m.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def make_zip(entries: dict[str, bytes], method=zipfile.ZIP_DEFLATED) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=method) as z:
        for name, data in entries.items():
            if name.endswith("/"):
                z.writestr(zipfile.ZipInfo(name), b"")
            else:
                z.writestr(name, data)
    return out.getvalue()


def central_records(raw: bytes) -> list[int]:
    at, found = 0, []
    while (at := raw.find(b"PK\x01\x02", at)) >= 0:
        found.append(at)
        at += 4
    return found


def patch(raw: bytes, at: int, fmt: str, value) -> bytes:
    return raw[:at] + struct.pack(fmt, value) + raw[at + struct.calcsize(fmt):]


def test_main_entry_and_lazy_companions():
    raw = make_zip({"model/a.obj": TRIANGLE, "model/m.mtl": b"newmtl red\nKd 1 0 0\n", "model/tex/x.png": b"x",
                    "model/": b"", "__MACOSX/model/._a.obj": b"junk", "model/.DS_Store": b"junk"})
    main, data, files = read_zip(raw, LIMITS, None)
    assert main == "model/a.obj" and data == TRIANGLE
    assert sorted(files) == ["model/m.mtl", "model/tex/x.png"]
    companions = Companions(files, base=posixpath.dirname(main))
    part, = read_obj(data, companions, LIMITS).parts
    assert part.material.diffuse == (1, 0, 0) and companions.used == {"model/m.mtl"}


def test_unused_entries_are_never_decompressed(monkeypatch):
    raw = make_zip({"a.obj": TRIANGLE, "m.mtl": b"newmtl red\n", "big.png": b"\x89PNG" + bytes(5000)})
    opened = []
    real = zipfile.ZipFile.open

    def spy(self, name, *args, **kwargs):
        opened.append(name.filename if isinstance(name, zipfile.ZipInfo) else name)
        return real(self, name, *args, **kwargs)

    monkeypatch.setattr(zipfile.ZipFile, "open", spy)
    _, _, files = read_zip(raw, LIMITS, None)
    assert opened == ["a.obj"]
    assert files["m.mtl"]() == b"newmtl red\n" and files["m.mtl"]() == b"newmtl red\n"
    assert opened == ["a.obj", "m.mtl"]          # read once, then kept


def test_a_damaged_entry_fails_only_when_read():
    raw = bytearray(make_zip({"a.obj": TRIANGLE, "bad.png": b"A" * 400}, method=zipfile.ZIP_STORED))
    at = raw.find(b"A" * 400)
    raw[at] = ord("B")                           # its CRC no longer matches
    _, data, files = read_zip(bytes(raw), LIMITS, None)
    assert data == TRIANGLE
    with pytest.raises(ValueError, match="the archive's entry 'bad.png' could not be read: its checksum"):
        files["bad.png"]()


def test_an_entry_that_holds_more_than_it_declares():
    raw = make_zip({"a.obj": TRIANGLE, "b.png": b"B" * 1000}, method=zipfile.ZIP_STORED)
    for at in central_records(raw):              # declare 500 bytes of b.png's 1000 (compressed and not)
        if raw[at + 46:at + 51] == b"b.png":
            raw = patch(patch(raw, at + 20, "<I", 500), at + 24, "<I", 500)
    _, _, files = read_zip(raw, LIMITS, None)
    with pytest.raises(ValueError, match="the archive's entry 'b.png'"):
        files["b.png"]()


def test_zip_bomb_is_refused_before_reading(monkeypatch):
    bomb = make_zip({"a.obj": TRIANGLE, "zeros.png": bytes(20 << 20)})
    monkeypatch.setattr(zipfile.ZipFile, "open", lambda *a, **k: pytest.fail("read before checking"))
    with pytest.raises(ValueError, match="'zeros.png' would expand .* more than 200 times: it is refused as "
                                         "a zip bomb"):
        read_zip(bomb, LIMITS, None)


def test_declared_sizes_are_bounded():
    raw = make_zip({"a.obj": TRIANGLE, "b.png": bytes(3000), "c.png": bytes(3000)}, method=zipfile.ZIP_STORED)
    with pytest.raises(ValueError, match="'b.png' holds 3000 bytes uncompressed, over the limit of 2000"):
        read_zip(raw, Limits(max_mesh_bytes=2000), None)
    with pytest.raises(ValueError, match="the archive's files hold 6\\d+ bytes uncompressed, over the limit of 5000"):
        read_zip(raw, Limits(max_mesh_bytes=5000), None)


@pytest.mark.parametrize("name", ["../x.png", "/etc/passwd", "a/../../x.png", "C:/x.png", "c:x.png",
                                  "..\\x.png", "a/b/../../../x.png"])
def test_names_that_leave_the_archive(name):
    raw = make_zip({"a.obj": TRIANGLE, name: b"x"})
    with pytest.raises(ValueError) as err:
        read_zip(raw, LIMITS, None)
    assert str(err.value).startswith("the archive's entry ") and str(err.value).endswith("would leave the archive")


def test_a_nul_in_a_name():
    raw = make_zip({"a.obj": TRIANGLE, "aXb.png": b"x"}).replace(b"aXb.png", b"a\0b.png")
    with pytest.raises(ValueError, match="the archive's entry 'a\\\\x00b.png' would leave the archive"):
        read_zip(raw, LIMITS, None)


def test_too_many_entries():
    entries = {"a.obj": TRIANGLE, **{f"t{i}.png": b"x" for i in range(ARCHIVE_MAX_ENTRIES)}}
    with pytest.raises(ValueError, match=f"has {ARCHIVE_MAX_ENTRIES + 1} entries, over the limit of 256"):
        read_zip(make_zip(entries), LIMITS, None)
    # The count of the end record is not trusted: the directory's records are counted too.
    raw = make_zip(entries)
    end = raw.rfind(b"PK\x05\x06")
    lying = patch(patch(raw, end + 8, "<H", 1), end + 10, "<H", 1)
    with pytest.raises(ValueError, match="over the limit of 256"):
        read_zip(lying, LIMITS, None)


def test_the_main_entry():
    both = make_zip({"a.obj": TRIANGLE, "b.PLY": b"ply", "sub/c.glb": b"x"})
    with pytest.raises(ValueError) as err:
        read_zip(both, LIMITS, None)
    assert str(err.value) == ("the archive holds several model files ('a.obj', 'b.PLY'): set the mesh's `entry` "
                              "to the one to draw")
    assert read_zip(both, LIMITS, "b.PLY")[:2] == ("b.PLY", b"ply")
    assert read_zip(both, LIMITS, "./sub/c.glb")[0] == "sub/c.glb"
    with pytest.raises(ValueError, match="the mesh's `entry` 'd.obj' is not a file of the archive"):
        read_zip(both, LIMITS, "d.obj")
    deeper = make_zip({"readme.txt": b"", "x/y/deep.stl": b"s", "x/top.gltf": b"{}"})
    assert read_zip(deeper, LIMITS, None)[0] == "x/top.gltf"
    with pytest.raises(ValueError, match="the archive holds no model file \\(.gltf, .glb, .obj, .ply or .stl\\)"):
        read_zip(make_zip({"a.txt": b"", "__MACOSX/x.obj": b""}), LIMITS, None)


def test_encrypted_and_unsupported_entries():
    raw = make_zip({"a.obj": TRIANGLE, "b.png": b"x"})
    at = central_records(raw)[1]
    with pytest.raises(ValueError, match="the archive's entry 'b.png' is encrypted"):
        read_zip(patch(raw, at + 8, "<H", 1), LIMITS, None)
    with pytest.raises(ValueError, match="'b.png' is compressed with method 14: only stored and deflated"):
        read_zip(patch(raw, at + 10, "<H", 14), LIMITS, None)


@pytest.mark.parametrize("raw", [b"", b"not a zip at all", b"PK\x03\x04" + bytes(40), b"PK\x05\x06" + bytes(18)])
def test_not_a_zip(raw):
    with pytest.raises(ValueError, match="mesh data is not a zip archive|holds no model file"):
        read_zip(raw, LIMITS, None)


def test_a_public_sample_zipped():
    folder = DATA / "obj"
    raw = make_zip({f"fuze/{n}": (folder / n).read_bytes() for n in ("fuze.obj", "fuze.obj.mtl", "fuze uv.jpg")})
    main, data, files = read_zip(raw, LIMITS, None)
    part, = read_obj(data, Companions(files, base=posixpath.dirname(main)), LIMITS).parts
    assert main == "fuze/fuze.obj" and part.material.texture.image.raw == (folder / "fuze uv.jpg").read_bytes()


def test_module_constants():
    assert archives.ARCHIVE_MAX_ENTRIES == 256 and archives.ARCHIVE_MAX_RATIO == 200
