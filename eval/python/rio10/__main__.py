"""`python3 -m rio10 ...` is `python3 -m rio10.plot ...` (the figures of docs/PYTHON.md)."""
import sys

from rio10.plot import main

sys.exit(main())
