"""Start the samen_viz app: a viser server at http://127.0.0.1:8080 (``--host``, ``--port``),
on the case of ``--scenario FILE`` or ``--preset NAME`` and any scenario or tracking flag
(``samen-viz serve --help``)."""

from __future__ import annotations

import sys

from samen_viz.cli import main

if __name__ == "__main__":
    sys.exit(main(["serve", *sys.argv[1:]]))
