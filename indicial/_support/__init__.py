"""Private helpers shared by every layer: input checks, output files, memory budgets,
BLAS threads, result summaries and lazy exports.

Nothing here imports another part of :mod:`indicial`; everything may import it.
"""
