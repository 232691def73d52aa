"""The ``netsim`` command.

A Ctrl-C while the command's modules are still being imported (numpy, scipy, matplotlib:
the first tenths of a second) would otherwise end in a KeyboardInterrupt traceback, since
:func:`netsim.cli.main.main`'s handler is not yet in place.  When this package is imported
by the ``netsim`` command itself (the console script, or ``python -m netsim.cli.main``), an
early SIGINT handler says the one line and exits 1; nothing has been written by then.
:func:`netsim.cli.main.main` puts Python's default handler back first thing.  Imported as a
library (tests, notebooks), the process's handler is left alone.
"""

from __future__ import annotations

import os
import signal
import sys

INTERRUPTED = "netsim: interrupted (Ctrl-C); no file was left half-written\n"


def _interrupted_while_importing(signum, frame) -> None:  # pragma: no cover - timing
    os.write(2, INTERRUPTED.encode())
    os._exit(1)


def _is_the_command() -> bool:
    # ``python -m pkg.mod`` imports the parent packages while sys.argv[0] is still "-m".
    arg0 = sys.argv[0] if sys.argv else ""
    return arg0 == "-m" or os.path.basename(arg0) in ("netsim", "netsim.exe")


#: Whether this process is the ``netsim`` command (decided at import: under ``python -m``
#: sys.argv[0] later becomes the module's path).
IS_COMMAND = _is_the_command()

if IS_COMMAND and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    signal.signal(signal.SIGINT, _interrupted_while_importing)
