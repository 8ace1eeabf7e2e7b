"""The driver's side of `stdio_worker`: start a contender process and talk to it."""
from __future__ import annotations

import json
import os
import subprocess
import time


class WorkerError(RuntimeError):
    pass


class Worker:
    def __init__(self, name: str, argv: list[str], env: dict | None = None, cwd: str | None = None):
        self.name = name
        full_env = dict(os.environ)
        full_env.update(env or {})
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env=full_env, cwd=cwd, bufsize=1)

    def call(self, msg: dict) -> dict:
        t0 = time.perf_counter()
        try:
            self.proc.stdin.write(json.dumps(msg) + "\n")
            self.proc.stdin.flush()
        except BrokenPipeError:
            raise WorkerError(f"{self.name} exited: {self.proc.stderr.read()[-3000:]}") from None
        line = self.proc.stdout.readline()
        if not line:
            raise WorkerError(f"{self.name} exited: {self.proc.stderr.read()[-3000:]}")
        reply = json.loads(line)
        reply["wall_ms"] = (time.perf_counter() - t0) * 1e3
        if not reply["ok"]:
            raise WorkerError(f"{self.name}: {reply['error']}\n{reply.get('trace', '')}")
        return reply

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write(json.dumps({"op": "quit"}) + "\n")
                self.proc.stdin.flush()
            except BrokenPipeError:
                pass
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
