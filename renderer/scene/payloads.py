"""Binary payloads inside a scene (texture images, mesh files): a data URI or plain base64.

A payload's size is known from its length before it is decoded (base64 holds
3 bytes in 4 characters), so size limits are checked first, and the scene's
budgets can be summed over its payloads without decoding any.
"""
from __future__ import annotations

import base64
import binascii
import re
from typing import Optional

# The media type is bounded (RFC 6838: 127 characters a side), so a message that names it stays short.
_DATA_URI = re.compile(
    r"^data:(?P<mime>[\w.+-]{1,127}/[\w.+-]{1,127})?(?P<params>(;[\w-]{1,127}=[^;,]{0,256})*)(?P<b64>;base64)?,",
    re.I)


def _split(data: str) -> tuple[Optional[re.Match], str]:
    m = _DATA_URI.match(data)
    return (m, data[m.end():]) if m else (None, data)


def payload_bytes(data: str) -> int:
    """The most bytes `data` can decode to: 3 for every 4 base64 characters (whitespace counted)."""
    return len(_split(data)[1]) * 3 // 4


def decode_base64_payload(data: str, what: str, max_bytes: int) -> tuple[bytes, Optional[str]]:
    """Decode a data URI or plain base64 string; returns (bytes, mime type or None).

    `what` names the field in the messages ("texture image", "mesh data").
    """
    m, body = _split(data)
    mime = None
    if m:
        mime = (m.group("mime") or "").lower() or None
        if not m.group("b64"):
            raise ValueError(f"{what} data URI must be base64-encoded (';base64,')")
    # base64 grows 4/3: refuse before decoding what cannot fit the limit.
    if len(body) * 3 // 4 > max_bytes + 3:
        raise ValueError(f"{what} is larger than the limit of {max_bytes} bytes")
    try:
        raw = base64.b64decode("".join(body.split()), validate=True)
    except (binascii.Error, ValueError):
        raise ValueError(f"{what} is not valid base64 (the standard alphabet A–Z a–z 0–9 + /, "
                         "padded with = to a multiple of 4 characters)") from None
    if not raw:
        raise ValueError(f"{what} is empty")
    if len(raw) > max_bytes:
        raise ValueError(f"{what} is larger than the limit of {max_bytes} bytes")
    return raw, mime
