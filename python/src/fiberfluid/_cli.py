"""The ``fiberfluid`` command that pip installs: it runs the command line program (cli/).

The wheel ships the program as ``fiberfluid/bin/fiberfluid`` (its run path finds the bundled
library); an editable install runs the checkout's ``build/fiberfluid`` (``make cli``).
"""

import os
import sys
from pathlib import Path
from typing import List, Optional

from ._lib import _checkout_build


def program() -> Optional[Path]:
    """The program's path, or None."""
    bundled = Path(__file__).resolve().parent / "bin" / "fiberfluid"
    if bundled.is_file():
        return bundled
    build = _checkout_build()
    if build is not None and (build / "fiberfluid").is_file():
        return build / "fiberfluid"
    return None


def main(argv: Optional[List[str]] = None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    prog = program()
    if prog is None:
        sys.stderr.write("fiberfluid: the command line program is not in this installation "
                         "(a package built without the C sources, or an editable install "
                         "before `make` in the checkout)\n")
        return 127
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(str(prog), [str(prog)] + args)  # replaces this process: exit code, signals, tty
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
