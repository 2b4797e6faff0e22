"""Write the camera-shaped end-effector mesh to ``camera.glb`` beside this file (trimesh).

Run ``python -m samen_viz.app.assets.make_camera`` after changing
``samen_viz.app.meshes.camera_mesh``; the app loads the file (package data) at start.
"""

from __future__ import annotations

from pathlib import Path

from samen_viz.app.meshes import camera_mesh


def main() -> None:
    """Write camera.glb beside this script."""
    out = Path(__file__).with_name("camera.glb")
    camera_mesh().export(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
