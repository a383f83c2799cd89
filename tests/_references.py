"""Test helper (not a test module): the pattern of references users must not see.

"SPEC" was a private working note; "seed" means only a random seed. User-facing text cites
``docs/theory.md`` or "the dissertation" instead.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["PRIVATE_REFERENCE", "private_references"]

PRIVATE_REFERENCE = re.compile(
    r"\bSPEC\b|\bseed(?:'s|\s+(?:dissertation|chapter|ch\.|tables?|figures?|figs?\.))"
    r"|\bthe seed\b(?!\s*[=)])",
    re.IGNORECASE,
)


def private_references(path: Path) -> list[str]:
    """``file:line: text`` of every line of ``path`` that matches :data:`PRIVATE_REFERENCE`."""
    return [
        f"{path.name}:{k}: {line.strip()}"
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if PRIVATE_REFERENCE.search(line)
    ]
