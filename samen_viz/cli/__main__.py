"""``python -m samen_viz.cli`` is the ``samen-viz`` command (as ``python -m samen_viz`` is)."""

from __future__ import annotations

import sys

from samen_viz.cli import main

if __name__ == "__main__":
    sys.exit(main())
