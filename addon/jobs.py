# SPDX-License-Identifier: GPL-3.0-or-later
"""Long computations off Blender's main thread: a :class:`Job` runs one core call in a Python thread.

The thread only calls ``core`` (arrays in, arrays out; the propagations themselves run in core's
worker processes), never ``bpy``: Blender data is read before the job starts and written on the main
thread after it finished. Cancelling sets a flag that the core ``progress`` callback checks; it then
raises :class:`Cancelled` inside core, so the call stops at its next progress step with nothing
returned (core marks its worker pool for replacement when a pooled run is interrupted).
"""

import threading


class Cancelled(Exception):
    """Raised inside core by the progress callback of a cancelled job."""


class Job:
    """``work(progress)`` run in a thread: ``start``, then poll ``done``; ``result`` or ``error`` after.

    ``fraction`` is the last progress the work reported (0 to 1); ``cancel()`` asks it to stop.
    """

    def __init__(self, work):
        self.work = work
        self.fraction = 0.0
        self.result = None
        self.error = None  # the exception the work raised (Cancelled when cancelled)
        self.cancelled = False
        self._thread = threading.Thread(target=self._run, name="surface-coords-job", daemon=True)

    def progress(self, fraction) -> None:
        if self.cancelled:
            raise Cancelled("cancelled")
        self.fraction = min(max(float(fraction), 0.0), 1.0)

    def _run(self):
        try:
            self.result = self.work(self.progress)
        except BaseException as ex:  # handed to the main thread, which reports it
            self.error = ex

    def start(self) -> "Job":
        self._thread.start()
        return self

    def cancel(self) -> None:
        self.cancelled = True

    @property
    def done(self) -> bool:
        return not self._thread.is_alive()

    def wait(self, timeout=None) -> bool:
        self._thread.join(timeout)
        return self.done


def drive(steps, progress, context):
    """Run an operator's ``steps`` generator synchronously: every work it yields is called here with
    ``progress``; what it returns is sent back as ``(result, context)``. Returns the generator's value."""
    try:
        work = next(steps)
        while True:
            work = steps.send((work(progress), context))
    except StopIteration as stop:
        return stop.value
