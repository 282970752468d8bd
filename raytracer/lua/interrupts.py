"""Ctrl-C while a scene script runs. Python runs its signal handlers only between its own
bytecodes, and a script can spend minutes in Lua (a loop of a million gr calls, or one
that never ends). A hook at every Lua instruction would notice, at half the script's speed.

Instead the C-level signal handler writes the signal to a pipe (signal.set_wakeup_fd)
whatever the main thread is doing, and a watcher thread reading it stops the script: lupa
releases the GIL while Lua runs, and the core installs, from this thread, a Lua hook that
raises 'interrupted' at every instruction (_core.lua_interrupt), the way Lua's own
interpreter handles Ctrl-C. Every frame fails at its next instruction, so a pcall that
catches the error or a coroutine cannot keep the script alive (scripts get no __gc
finalizers, which Lua runs with hooks off: see prelude.lua). A long C call, such as a
pathological string.find, never reaches a hook: a second Ctrl-C, or GRACE_SECONDS after
the first without the script unwinding, ends the process at once with exit 130. Nothing is
lost by that: while a script runs, no image has been written yet."""
from __future__ import annotations

import os
import select
import signal
import threading

from raytracer import _core

EXIT_INTERRUPTED = 130
GRACE_SECONDS = 3.0


class Interrupts:
    """Installed for one script run in the main thread; close() when the script is out."""

    def __init__(self, run, state: str, library: str):
        self.run, self.state, self.library = run, int(state, 16), library
        self.r, self.w = os.pipe()
        os.set_blocking(self.w, False)
        self.previous_handler = signal.signal(signal.SIGINT, run._on_sigint)
        self.previous_fd = signal.set_wakeup_fd(self.w, warn_on_full_buffer=False)
        self.hooked = False
        self.thread = threading.Thread(target=self._watch, name="rt-interrupts", daemon=True)
        self.thread.start()

    def _watch(self) -> None:
        seen = 0
        while True:
            ready, _, _ = select.select([self.r], [], [], GRACE_SECONDS if seen else None)
            if not ready:   # interrupted, and still in the script: stuck in one C call
                self._exit()
            data = os.read(self.r, 64)
            if not data:
                return   # close(): the script is out
            for signum in data:
                if signum != signal.SIGINT:
                    continue
                seen += 1
                if seen > 1:
                    self._exit()
                self.run.interrupted = True
                _core.lua_interrupt(self.state, self.library, True)
                self.hooked = True

    @staticmethod
    def _exit() -> None:
        os.write(2, b"rt: interrupted\n")
        os._exit(EXIT_INTERRUPTED)

    def close(self) -> None:
        signal.set_wakeup_fd(self.previous_fd)
        signal.signal(signal.SIGINT, self.previous_handler)
        os.close(self.w)
        self.thread.join()
        os.close(self.r)
        if self.hooked:   # the state stays usable: Python still reads the DAG
            _core.lua_interrupt(self.state, self.library, False)
