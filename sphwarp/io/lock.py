"""An exclusive lock on a folder: one writer at a time, whoever else tries is told who holds it.

The lock is a file in the folder (``run.lock`` for a run folder) holding the holder's pid, host,
start time and command line as JSON. Where the file system supports it, ``fcntl.flock`` on that file
is the lock itself: the kernel releases it when the holder dies however it dies (``kill -9``, a lost
node), so a lock file left behind by a dead run is recognised as stale and taken over, with a warning
naming the run that left it. Where ``flock`` is not available (some network or FUSE file systems)
the file alone is the lock: a holder on this host whose pid is no longer alive is stale and taken
over; a holder on another host cannot be checked from here and is refused, the message saying to
delete the lock file if that run is gone.

The file is removed when the lock is released. A waiter that opened the file just before it was
removed notices that its open file is no longer the one at the path (``st_ino``) and tries again,
so two writers can never both hold it.
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import json
import os
import socket
import sys
from dataclasses import dataclass
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: the file alone is the lock
    fcntl = None

#: errno values of a file system without flock (the lock then falls back to the file and its pid)
_NO_FLOCK = {errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL, getattr(errno, "ENOTSUP", errno.EOPNOTSUPP)}


class FolderLocked(RuntimeError):
    """The folder is held by another live writer (one-line message naming it: pid, host, since when)."""


@dataclass(frozen=True)
class LockHolder:
    """Who holds (or held) a lock: process id, host name, start time (ISO 8601, local time), command."""

    pid: int
    host: str
    since: str
    command: str = ""

    def describe(self) -> str:
        return f"pid {self.pid} on {self.host} since {self.since}" + (f" ({self.command})" if self.command else "")

    @classmethod
    def this_process(cls) -> LockHolder:
        since = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
        return cls(os.getpid(), socket.gethostname(), since, " ".join(sys.argv)[:300])

    @classmethod
    def parse(cls, text: str) -> LockHolder | None:
        """The holder written in a lock file, or None if the text is empty or not ours."""
        try:
            d = json.loads(text)
            return cls(int(d["pid"]), str(d["host"]), str(d["since"]), str(d.get("command", "")))
        except (ValueError, KeyError, TypeError):
            return None

    def process_alive(self) -> bool | None:
        """Whether the holder's process still runs: True/False on this host, None on another (unknown)."""
        if self.host != socket.gethostname():
            return None
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # alive, another user's
            return True
        return True


def _read_fd(fd: int) -> str:
    os.lseek(fd, 0, os.SEEK_SET)
    chunks = []
    while chunk := os.read(fd, 65536):
        chunks.append(chunk)
    return b"".join(chunks).decode("utf-8", "replace")


def _try_flock(fd: int, shared: bool = False) -> bool | None:
    """True: locked; False: held by another; None: this file system has no flock."""
    if fcntl is None:
        return None
    try:
        fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False
    except OSError as exc:
        if exc.errno in (errno.EAGAIN, errno.EACCES):
            return False
        if exc.errno in _NO_FLOCK:
            return None
        raise


def lock_status(path: str | os.PathLike) -> tuple[LockHolder | None, bool | None]:
    """(holder written in the lock file, whether it is live) without taking the lock: live True when a
    process holds it, False when the file is stale (its holder died) or absent, None when it cannot be
    told (no flock here and the holder on another host)."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return None, False
    try:
        holder = LockHolder.parse(_read_fd(fd))
        got = _try_flock(fd, shared=True)
        if got is not None:
            return holder, not got  # a shared lock granted: no one holds the exclusive one
        return holder, holder.process_alive() if holder is not None else False
    finally:
        os.close(fd)


class FolderLock:
    """The exclusive lock of one folder (the lock file `name` in it); see the module docstring.

    :meth:`acquire` returns a warning (str) when it took over a stale lock, else None, and raises
    :class:`FolderLocked` when a live writer holds the folder; :meth:`release` (or leaving a ``with``
    block) gives it back and removes the file."""

    def __init__(self, folder: str | os.PathLike, name: str = "run.lock"):
        self.path = Path(folder) / name
        self.fd: int | None = None

    @property
    def held(self) -> bool:
        return self.fd is not None

    def acquire(self) -> str | None:
        if self.fd is not None:
            return None
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                got = _try_flock(fd)
                previous = LockHolder.parse(_read_fd(fd))
                if got is False:
                    raise FolderLocked(self._busy(previous))
                if got is True and not self._still_at_path(fd):
                    os.close(fd)  # released (and removed) between our open and our flock: try again
                    continue
                if got is None and previous is not None:
                    alive = previous.process_alive()
                    if alive is None:
                        raise FolderLocked(self._busy(previous, unknown=True))
                    if alive:
                        raise FolderLocked(self._busy(previous))
                me = LockHolder.this_process()
                os.ftruncate(fd, 0)
                os.pwrite(fd, json.dumps(vars(me)).encode(), 0)
                os.fsync(fd)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.close(fd)
                raise
            self.fd = fd
            if previous is None:
                return None
            return (f"{self.path}: took over the lock left by {previous.describe()}, which is no longer running "
                    "(it was killed or crashed); its files in the folder are as it left them")

    def _still_at_path(self, fd: int) -> bool:
        try:
            return os.stat(self.path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            return False

    def _busy(self, holder: LockHolder | None, unknown: bool = False) -> str:
        folder = self.path.parent
        who = holder.describe() if holder is not None else "another process (it has not written its pid yet)"
        if unknown:
            return (f"{folder} is in use by {who}; this file system has no flock, so whether that run is still "
                    f"alive cannot be told from this host: wait for it, choose another --out, or, if that run is "
                    f"gone, delete {self.path}")
        return (f"{folder} is in use by {who}: one run writes into a folder at a time; wait for it to end (or "
                "stop it), or choose another --out")

    def release(self) -> None:
        if self.fd is None:
            return
        fd, self.fd = self.fd, None
        try:
            if self._still_at_path(fd):
                self.path.unlink()  # before the close, while still held: see the module docstring
        except OSError:
            pass
        finally:
            os.close(fd)

    def __del__(self) -> None:  # a lock object dropped without release must not hold the folder forever
        with contextlib.suppress(Exception):
            self.release()

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc_info) -> None:
        self.release()
