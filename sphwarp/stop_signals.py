"""SIGINT and SIGTERM during a run: the run stops at a whole step, with its checkpoint and summary written."""

from __future__ import annotations

import signal
import threading

STOP_SIGNALS = {signal.SIGINT: "stopped by the user (Ctrl-C)",
                signal.SIGTERM: "stopped by SIGTERM (a kill, or the batch system ending the job)"}


class Stopped(KeyboardInterrupt):
    """SIGINT or SIGTERM received during a run (`signum`); a KeyboardInterrupt, as Ctrl-C always was."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class StopSignals:
    """SIGINT and SIGTERM during a run, handled alike: between chunks of steps they raise :class:`Stopped`;
    while `deferred` (inside a chunk, so that the run stops at a whole step a checkpoint can hold, and
    while the final checkpoint and summary are written) they are only recorded in `received`. Only in the
    main thread (a signal handler cannot be set elsewhere; there signals keep their default action)."""

    def __init__(self):
        self.deferred, self.received, self._old = False, None, {}

    def _handler(self, signum, frame):
        self.received = self.received or signum
        if not self.deferred:
            raise Stopped(signum)

    def raise_if_received(self) -> None:
        if self.received is not None:
            raise Stopped(self.received)

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            self._old = {s: signal.signal(s, self._handler) for s in STOP_SIGNALS}
        return self

    def __exit__(self, *exc_info) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)
