"""``python -m netsim``: the ``netsim`` command (the same as the console script), for
running a checkout's netsim without installing it, or a particular interpreter's."""

import sys

from netsim.cli.main import main

if __name__ == "__main__":
    sys.exit(main())
