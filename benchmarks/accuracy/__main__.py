"""`python -m benchmarks.accuracy [args]` from the repository root: the same as benchmarks/accuracy/run.py."""

import sys

from benchmarks.accuracy.run import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
