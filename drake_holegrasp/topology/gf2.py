"""Linear algebra over GF(2) with vectors stored as Python integers (bit sets).

Python's arbitrary-precision XOR runs in C, so a bit set of a few thousand bits
costs about as much to add as a machine word does in a Python loop.
"""

from __future__ import annotations

import numpy as np


class XorBasis:
    """An incrementally built row-echelon basis of a subspace of GF(2)^n.

    Each stored vector has a distinct pivot: its highest set bit.
    """

    def __init__(self) -> None:
        self.pivots: dict[int, int] = {}

    def __len__(self) -> int:
        return len(self.pivots)

    def reduce(self, v: int) -> int:
        """The remainder of ``v`` after eliminating every pivot bit it meets."""
        pivots = self.pivots
        while v:
            p = v.bit_length() - 1
            b = pivots.get(p)
            if b is None:
                return v
            v ^= b
        return 0

    def insert(self, v: int) -> int:
        """Add ``v``; return its remainder (0 if it was already in the span)."""
        r = self.reduce(v)
        if r:
            self.pivots[r.bit_length() - 1] = r
        return r

    def contains(self, v: int) -> bool:
        return self.reduce(v) == 0


def ints_to_words(values: list[int], num_bits: int) -> np.ndarray:
    """Pack Python-int bit sets into a (len(values), W) uint64 array, W = ceil(bits/64)."""
    words = max(1, (num_bits + 63) // 64)
    out = np.zeros((len(values), words), dtype=np.uint64)
    mask = (1 << 64) - 1
    for i, v in enumerate(values):
        for w in range(words):
            out[i, w] = (v >> (64 * w)) & mask
    return out


def words_to_int(row: np.ndarray) -> int:
    """Inverse of :func:`ints_to_words` for one row."""
    v = 0
    for w in range(len(row) - 1, -1, -1):
        v = (v << 64) | int(row[w])
    return v


def words_to_ints(words: np.ndarray) -> list[int]:
    """Each row of an (n, W) uint64 array as one Python int (inverse of ints_to_words)."""
    columns = [words[:, w].tolist() for w in range(words.shape[1])]
    out = columns[-1]
    for w in range(words.shape[1] - 2, -1, -1):
        out = [(hi << 64) | lo for hi, lo in zip(out, columns[w])]
    return out


def rank_gf2(matrix: np.ndarray) -> int:
    """Rank over GF(2) of a dense 0/1 matrix (rows are vectors).

    Independent of :class:`XorBasis` (plain Gaussian elimination on a numpy
    array) so tests can use it as an oracle.
    """
    m = (np.asarray(matrix) % 2).astype(np.uint8).copy()
    rank = 0
    rows, cols = m.shape
    for c in range(cols):
        pivot_rows = np.flatnonzero(m[rank:, c]) + rank
        if len(pivot_rows) == 0:
            continue
        p = pivot_rows[0]
        if p != rank:
            m[[rank, p]] = m[[p, rank]]
        others = np.flatnonzero(m[:, c])
        others = others[others != rank]
        m[others] ^= m[rank]
        rank += 1
        if rank == rows:
            break
    return rank
