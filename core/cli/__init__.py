"""The command line, `python -m core render | distributed`.
May import: everything in core; only core/__main__.py imports it."""
