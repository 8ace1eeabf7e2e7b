"""Plain HTTP against a test server: its /metrics text, and a POST sent on a socket that is not read."""
from __future__ import annotations

import json
import socket
import urllib.request


def scrape(url: str) -> str:
    """The server's /metrics text."""
    with urllib.request.urlopen(url + "/metrics", timeout=30) as r:
        return r.read().decode()


def open_post(url: str, path: str, body: dict) -> socket.socket:
    """A socket that has sent a whole POST of `body` as JSON and reads nothing yet (close it to leave)."""
    host, port = url.removeprefix("http://").split(":")
    data = json.dumps(body).encode()
    s = socket.create_connection((host, int(port)), timeout=30)
    s.sendall(f"POST {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
              f"Content-Length: {len(data)}\r\n\r\n".encode() + data)
    return s
