"""Test helpers: bit-level views of the ``uint64`` word tables of the workspace method, one
key at a time (bit j of word w is key 64 w + j), as an independent reading of the tables."""

from __future__ import annotations

import numpy as np

__all__ = ["pairs_bits", "table_bits"]


def pairs_bits(words: np.ndarray, bits: np.ndarray, size: int) -> np.ndarray:
    """(size * 64,) booleans of (word ids, uint64 bitmasks) pairs, bit by bit."""
    out = np.zeros(size * 64, dtype=bool)
    for w, mask in zip(words.tolist(), bits.tolist(), strict=True):
        for j in range(64):
            if (int(mask) >> j) & 1:
                out[64 * int(w) + j] = True
    return out


def table_bits(table: np.ndarray) -> np.ndarray:
    """(size * 64,) booleans of a dense ``uint64`` table, bit by bit."""
    return np.array([(int(x) >> j) & 1 for x in table.tolist() for j in range(64)], dtype=bool)
