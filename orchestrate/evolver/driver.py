"""One long-lived Surface Evolver process, fed through stdin.

Usage::

    with Evolver(datafile, log_path=run_dir / "evolver.log") as ev:
        out = ev.run("g 5; print total_area")

Every batch sent by :meth:`Evolver.run` ends with a marker that Evolver itself
prints (``printf "@@%s@@\\n", "<token>"``), so the driver knows the batch is
finished; the token is made at run time, so an echoed command never matches it.
Every wait has a timeout. ``ERROR``/``WARNING`` lines in Evolver's output raise
:class:`EvolverError` carrying the command, the output tail and the datafile. A
hung process is killed (:class:`EvolverTimeout`), a dead one reported
(:class:`EvolverDied`); leaving the ``with`` block (normally, on an exception or
on Ctrl-C) kills the process, and the full transcript is in the log file.

Evolver reads its input in chunks of 199 characters and a token cut at a chunk
boundary is mangled, so every line sent must be shorter than that:
:func:`pack_statements` joins short statements into safe lines.
"""

from __future__ import annotations

import atexit
import itertools
import logging
import os
import re
import secrets
import selectors
import signal
import subprocess
import time
import weakref
from pathlib import Path
from typing import IO, Iterable

log = logging.getLogger(__name__)

#: Longest input line Evolver reads without splitting it (its buffer is 200 bytes).
MAX_LINE = 190

#: Prompts at which Evolver waits for an answer we would never give (a datafile that
#: did not load, a paused listing): the batch has failed.
_STUCK_PROMPTS = ("Enter new datafile name", "Hit RETURN to continue")

#: Output lines that mean Evolver refused or failed a command.
_PROBLEM = re.compile(r"^\s*(ERROR|WARNING)\b|^syntax error|^Syntax error|^Cannot open")

_live: "weakref.WeakSet[Evolver]" = weakref.WeakSet()


@atexit.register
def _kill_leftovers() -> None:  # pragma: no cover - safety net at interpreter exit
    for ev in list(_live):
        ev.kill()


class EvolverError(RuntimeError):
    """Evolver reported an error or warning, or could not be driven.

    Attributes: ``command`` (the batch sent), ``tail`` (the last output lines),
    ``datafile`` (the surface being evolved), ``problems`` (the offending lines).
    """

    def __init__(self, message: str, command: str = "", tail: str = "",
                 datafile: Path | None = None, problems: list[str] | None = None):
        self.command = command
        self.tail = tail
        self.datafile = datafile
        self.problems = problems or []
        parts = [message]
        if datafile is not None:
            parts.append(f"datafile: {datafile}")
        if command:
            parts.append("command: " + _shorten(command, 600))
        if tail:
            parts.append("output tail:\n" + tail)
        super().__init__("\n".join(parts))


class EvolverTimeout(EvolverError):
    """A batch did not finish within its timeout; the process was killed."""


class EvolverDied(EvolverError):
    """The Evolver process exited while the driver was waiting for it."""


def _shorten(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit // 2] + " ... " + text[-limit // 2:]


def pack_statements(statements: Iterable[str], width: int = MAX_LINE - 10) -> str:
    """Join Evolver statements with ``;`` into lines no longer than ``width``.

    Each statement must itself be shorter than ``width`` (ValueError otherwise).
    """
    lines, current, used = [], [], -1  # used: the length of ";".join(current)
    for s in statements:
        if len(s) >= width:
            raise ValueError(f"Evolver statement of {len(s)} chars is too long: {s[:60]}...")
        if current and used + 1 + len(s) > width:
            lines.append(";".join(current))
            current, used = [], -1
        current.append(s)
        used += 1 + len(s)
    return "\n".join(lines + ([";".join(current)] if current else []))


class Evolver:
    """A running Surface Evolver with a datafile loaded.

    Parameters: ``datafile`` (the ``.fe`` to load), ``binary`` (defaults to
    :func:`orchestrate.paths.evolver_binary`), ``log_path`` (transcript, appended),
    ``timeout`` (default seconds per batch), ``allow_warnings`` (regexes of warning
    lines that are expected and must not raise).
    """

    def __init__(self, datafile: Path | str, binary: Path | str | None = None,
                 log_path: Path | str | None = None, timeout: float = 120.0,
                 allow_warnings: Iterable[str] = ()):
        from orchestrate.paths import evolver_binary

        self.datafile = Path(datafile)
        self.binary = Path(binary) if binary else evolver_binary()
        self.timeout = timeout
        self.allow_warnings = [re.compile(p) for p in allow_warnings]
        self._log: IO[str] | None = open(log_path, "a", encoding="utf-8") if log_path else None
        self._counter = itertools.count(1)
        self._salt = secrets.token_hex(4)
        self._buffer = ""
        self.banner = ""
        self.wait_s = 0.0  # wall seconds spent waiting for Evolver's answers
        self.batches = 0
        self.proc: subprocess.Popen[bytes] | None = None
        if not self.datafile.is_file():
            raise EvolverError(f"datafile not found: {self.datafile}", datafile=self.datafile)
        if not (self.binary.is_file() and os.access(self.binary, os.X_OK)):
            raise EvolverError(f"Evolver binary not found or not executable: {self.binary} (set "
                               "EVOLVER=/path/to/evolver, put it on the PATH, or `make evolver`)")
        self._start()

    # -- process lifetime ---------------------------------------------------------
    def _start(self) -> None:
        self._transcript(f"### start {self.binary} {self.datafile}\n", flush=True)
        # Own session: a Ctrl-C in the terminal reaches Python only; Python kills us.
        # And the kernel kills Evolver if Python dies without a chance to (SIGKILL):
        # left alone at end of input, Evolver spins re-prompting forever.
        self.proc = subprocess.Popen(
            [str(self.binary), self.datafile.name],  # relative to cwd, which is its folder
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            cwd=str(self.datafile.parent), start_new_session=True,
            preexec_fn=die_with_parent)
        _live.add(self)
        self._selector = selectors.DefaultSelector()
        self._selector.register(self.proc.stdout, selectors.EVENT_READ)
        try:
            self.banner = self.run("", timeout=self.timeout, what="loading the datafile")
        except EvolverError as exc:
            self.kill()
            if isinstance(exc, EvolverTimeout):  # not "could not load": it is still loading
                raise EvolverTimeout(f"Evolver did not finish loading {self.datafile} in "
                                     f"{self.timeout:g} s (an endless loop in its read section? "
                                     "limit: relax.timeout)", tail=exc.tail) from None
            where = re.search(r"Line (\d+):\s*\n\s*(.*)", exc.tail)
            detail = f": line {where.group(1)}: {where.group(2).strip()}" if where else \
                (f": {exc.problems[0].strip()}" if exc.problems else "")
            raise EvolverError(f"Evolver could not load {self.datafile}{detail}",
                               tail=exc.tail, datafile=self.datafile,
                               problems=exc.problems) from None

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc else None

    def cpu_seconds(self) -> float:
        """CPU time used by the Evolver process so far, in seconds (nanosecond
        resolution from /proc/<pid>/schedstat, else clock ticks from /proc/<pid>/stat)."""
        if not self.alive():
            return float("nan")
        try:
            return int(Path(f"/proc/{self.pid}/schedstat").read_text().split()[0]) * 1e-9
        except (OSError, IndexError, ValueError):
            pass
        try:
            fields = Path(f"/proc/{self.pid}/stat").read_text().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except (OSError, IndexError, ValueError):
            return float("nan")

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def kill(self) -> None:
        """Kill the process (and its process group) at once; safe to call twice."""
        proc, self.proc = self.proc, None
        if proc is None:
            return
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                proc.kill()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:  # pragma: no cover
            log.error("Evolver pid %s did not die", proc.pid)
        for stream in (proc.stdin, proc.stdout):
            try:
                if stream:
                    stream.close()
            except OSError:
                pass
        try:
            self._selector.close()
        except Exception:
            pass
        _live.discard(self)
        self._transcript(f"### killed/closed pid {proc.pid}\n", flush=True)

    def close(self) -> None:
        """Ask Evolver to quit; kill it if it does not within 5 s."""
        if self.alive():
            try:
                assert self.proc and self.proc.stdin
                self.proc.stdin.write(b"quit\nquit\n")
                self.proc.stdin.flush()
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()
        if self._log:
            self._log.close()
            self._log = None

    def __enter__(self) -> "Evolver":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- talking --------------------------------------------------------------------
    def _transcript(self, text: str, flush: bool = False) -> None:
        if self._log:
            self._log.write(text)
            if flush:
                self._log.flush()

    def run(self, commands: str, timeout: float | None = None, what: str = "",
            allow: Iterable[str] = ()) -> str:
        """Send ``commands`` (lines shorter than :data:`MAX_LINE`), wait for the marker.

        Returns Evolver's output for the batch with prompts removed. Raises
        :class:`EvolverError` if any output line is an error or a warning not matched
        by ``allow_warnings`` or by this call's ``allow`` (regexes).
        """
        if not self.alive():
            if self.proc is None:
                raise EvolverDied("Evolver is not running (it was stopped or killed before)",
                                  command=commands, datafile=self.datafile)
            out = self._drain(0.1)
            code = self._reap()
            raise EvolverDied(f"Evolver exited ({_exit_reason(code)}) between batches",
                              command=commands, tail=_tail(out), datafile=self.datafile)
        for line in commands.splitlines():
            if len(line) >= MAX_LINE:
                raise ValueError(f"line of {len(line)} chars would be split by Evolver "
                                 f"(limit {MAX_LINE}); use pack_statements: {line[:60]}...")
        token = f"M{self._salt}{next(self._counter)}"
        marker = f"@@{token}@@"
        payload = (commands.rstrip("\n") + "\n" if commands.strip() else "")
        payload += f'printf "@@%s@@\\n", "{token}"\n'
        self._transcript((f"### {what}\n" if what else "") + _elide_input(payload))
        assert self.proc and self.proc.stdin
        try:
            self.proc.stdin.write(payload.encode())
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            out = self._drain(0.5)
            code = self._reap()
            raise EvolverDied(f"Evolver exited ({_exit_reason(code)}) before the batch was sent",
                              command=commands, tail=_tail(out), datafile=self.datafile) from None
        t0 = time.monotonic()
        try:
            out = self._read_until(marker, commands,
                                   timeout if timeout is not None else self.timeout)
        finally:
            self.wait_s += time.monotonic() - t0
            self.batches += 1
        self._transcript(_elide_output(out) + marker + "\n", flush=True)
        text = out.replace("Enter command: ", "").replace("more> ", "")
        problems = []
        if "ERROR" in text or "WARNING" in text or "rror" in text or "Cannot" in text:
            allowed = self.allow_warnings + [re.compile(p) for p in allow]
            problems = [ln for ln in text.splitlines() if _PROBLEM.search(ln)
                        and not ("WARNING" in ln and any(p.search(ln) for p in allowed))]
        if problems:
            headline = next((p for p in problems if "ERROR" in p), problems[0]).strip()
            raise EvolverError(f"Evolver reported: {headline}", command=commands,
                               tail=_tail(text), datafile=self.datafile, problems=problems)
        return text

    def _read_until(self, marker: str, command: str, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        assert self.proc and self.proc.stdout
        fd = self.proc.stdout.fileno()
        searched = 0  # the marker cannot start before this offset
        while True:
            idx = self._buffer.find(marker, searched)
            if idx >= 0:
                out = self._buffer[:idx]
                rest = self._buffer[idx + len(marker):]
                self._buffer = rest[1:] if rest.startswith("\n") else rest
                return out
            for prompt in _STUCK_PROMPTS:
                if self._buffer.find(prompt, max(0, searched - len(prompt))) >= 0:
                    self._transcript(_elide_output(self._buffer), flush=True)
                    tail = _tail(self._buffer)
                    self.kill()
                    raise EvolverError(f"Evolver stopped at the prompt {prompt!r}",
                                       command=command, tail=tail, datafile=self.datafile,
                                       problems=[ln for ln in tail.splitlines()
                                                 if _PROBLEM.search(ln)])
            searched = max(0, len(self._buffer) - len(marker))
            left = deadline - time.monotonic()
            if left <= 0:
                self._transcript(_elide_output(self._buffer), flush=True)
                tail = _tail(self._buffer)
                pid = self.pid
                self.kill()
                raise EvolverTimeout(f"no answer within {timeout:g} s; killed Evolver pid {pid}",
                                     command=command, tail=tail, datafile=self.datafile)
            if self._selector.select(timeout=min(left, 1.0)):
                chunk = os.read(fd, 1 << 16)
                if not chunk:
                    self._transcript(_elide_output(self._buffer), flush=True)
                    tail = _tail(self._buffer)
                    code = self._reap()
                    raise EvolverDied(f"Evolver exited ({_exit_reason(code)}) during the batch",
                                      command=command, tail=tail, datafile=self.datafile)
                self._buffer += chunk.decode("utf-8", errors="replace")

    def _drain(self, wait: float) -> str:
        out = ""
        try:
            assert self.proc and self.proc.stdout
            while self._selector.select(timeout=wait):
                chunk = os.read(self.proc.stdout.fileno(), 1 << 16)
                if not chunk:
                    break
                out += chunk.decode("utf-8", errors="replace")
        except (OSError, ValueError, AssertionError):
            pass
        self._transcript(out)
        return self._buffer + out

    def _reap(self) -> int | None:
        proc = self.proc
        code = proc.wait(timeout=5) if proc else None
        self.kill()
        return code


_EXPORT = re.compile(r"@V (\d+)\n.*?@F (\d+)\n.*?@B (\d+)\n.*?@END\n", re.S)


def _elide_output(text: str) -> str:
    """The transcript keeps Evolver's messages but not the bulk mesh exports."""
    return _EXPORT.sub(lambda m: f"[export_film: {m.group(1)} vertices, {m.group(2)} facets, "
                                 f"{m.group(3)} border edges]\n", text)


def _elide_input(payload: str, keep: int = 6) -> str:
    """Long batches (vertex moves) are logged by their first lines and a count."""
    lines = payload.splitlines(keepends=True)
    if len(lines) <= 2 * keep:
        return payload
    return "".join(lines[:keep]) + f"[... {len(lines) - keep - 1} more lines ...]\n" + lines[-1]


def die_with_parent() -> None:  # pragma: no cover - runs in the child
    """In the child before exec: ask Linux for SIGKILL when the parent dies."""
    try:
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass  # not Linux: the atexit handler and the context manager remain


def _exit_reason(code: int | None) -> str:
    if code is None:
        return "exit code unknown"
    if code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _tail(text: str, lines: int = 25) -> str:
    return "\n".join(text.rstrip().splitlines()[-lines:])
