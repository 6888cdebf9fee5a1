"""Helpers shared by the studies: error metrics, timing, marked doc sections, the effects scene.
It imports nothing from the studies (bench/accuracy, bench/performance, ...), only core."""
