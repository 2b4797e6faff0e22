"""``python -m samen_viz`` is the ``samen-viz`` command."""

from __future__ import annotations

import sys

from samen_viz.cli import main

if __name__ == "__main__":
    sys.exit(main())
