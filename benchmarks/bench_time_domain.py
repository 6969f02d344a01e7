"""History (the paper's full-history convolution) against the recursive engine.

A thin wrapper around :mod:`indicial.cli.bench`, the code behind ``indicial bench``; it
takes the same options. One run measures per length the median times, the
``tracemalloc`` peaks, the largest difference, the fitted growth exponents, the
comparison with ``control.forced_response`` on 10^6 steps, a streamed 10^7-step run
and the dt-convergence table.

Usage: ``python benchmarks/bench_time_domain.py [--lengths 1000,...] [--json] [--out DIR]``
"""

from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    from indicial.cli import bench  # imports no NumPy: --blas-threads can still act

    parser = argparse.ArgumentParser(prog="bench_time_domain", description=__doc__.splitlines()[0])
    bench.add_arguments(parser)
    return bench.run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
