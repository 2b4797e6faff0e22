"""Package data of the app: the camera mesh (``camera.glb``) and the script that makes it."""
