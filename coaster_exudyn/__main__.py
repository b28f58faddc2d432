import sys

from .cli import main

if __name__ == "__main__":   # not when a spawned process (app.drawing) imports it again
    sys.exit(main())
