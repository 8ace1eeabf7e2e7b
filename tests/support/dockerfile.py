"""The Dockerfile read as instructions, stage by stage, for the tests that hold other files to it."""
from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Stage:
    name: str
    base: str
    instructions: tuple[tuple[str, str], ...]   # (INSTRUCTION, arguments), continuation lines joined

    def args(self, op: str) -> list[str]:
        return [arg for o, arg in self.instructions if o == op]

    def env(self) -> dict[str, str]:
        out: dict[str, str] = {}
        for arg in self.args("ENV"):
            for word in shlex.split(arg):
                key, _, value = word.partition("=")
                out[key] = value
        return out


def stages(path: Path = ROOT / "Dockerfile") -> list[Stage]:
    text = re.sub(r"\\\n", " ", path.read_text())
    found: list[Stage] = []
    for line in text.splitlines():
        m = re.match(r"^\s*([A-Za-z]+)\s+(.*)$", line)
        if not m or line.lstrip().startswith("#"):
            continue
        op, arg = m.group(1).upper(), m.group(2).strip()
        if op == "FROM":
            words = arg.split()
            name = words[2] if len(words) == 3 and words[1].upper() == "AS" else str(len(found))
            found.append(Stage(name, words[0], ()))
        else:
            last = found[-1]
            found[-1] = Stage(last.name, last.base, last.instructions + ((op, arg),))
    return found


def runtime() -> Stage:
    """The last stage: the image that runs."""
    return stages()[-1]


def image_env() -> dict[str, str]:
    """The ENV of the image: the runtime stage's own over those of the stages it is built FROM."""
    by_name = {s.name: s for s in stages()}
    chain, stage = [], runtime()
    while stage is not None:
        chain.append(stage)
        stage = by_name.get(stage.base)
    out: dict[str, str] = {}
    for s in reversed(chain):
        out.update(s.env())
    return out
