"""Command line: python -m core render scene.json -o out.png [options] (core/cli/)."""
import sys

from .cli.main import main

if __name__ == "__main__":
    sys.exit(main())
