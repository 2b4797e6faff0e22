"""Start the samen_viz app (the viser server). The app is built in a later issue."""

from __future__ import annotations

import sys


def main() -> int:
    """Say that the app is not built yet; the core works from ``samen-viz plan``."""
    print(
        "The samen_viz app is not built yet. Plan from the command line meanwhile:\n"
        "  samen-viz plan            # Table 1 for the paper preset\n"
        "  samen-viz plan --json     # every number and trajectory as JSON"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
