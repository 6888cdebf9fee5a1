"""Whitted against other renderers: POV-Ray 3.7 on the bundled scenes (peers.py), and the
scene translation it renders (povray.py)."""
