"""Object names that the reasoner, the filter and a reviewer can tell apart."""

from __future__ import annotations

from collections.abc import Sequence

UNNAMED = "object"
"""The label of an object no labeller named; such objects become object_1, object_2, ..."""


def unique_names(names: Sequence[str]) -> tuple[list[str], list[str]]:
    """Names made unique by numbering every repeated one (``balloon_1``, ``balloon_2``), and a
    warning per repeated name; a number already taken is skipped. An unnamed object (empty,
    or ``UNNAMED``) is always numbered."""
    cleaned = [n.strip() or UNNAMED for n in names]
    counts: dict[str, int] = {}
    for n in cleaned:
        counts[n] = counts.get(n, 0) + 1
    taken = {n for n in cleaned if counts[n] == 1 and n != UNNAMED}
    out, next_number = [], dict.fromkeys(counts, 1)
    for n in cleaned:
        if counts[n] == 1 and n != UNNAMED:
            out.append(n)
            continue
        while f"{n}_{next_number[n]}" in taken:
            next_number[n] += 1
        new = f"{n}_{next_number[n]}"
        next_number[n] += 1
        taken.add(new)
        out.append(new)
    warnings = [
        f"{counts[n]} objects are called {n!r}: named "
        + ", ".join(new for old, new in zip(cleaned, out, strict=True) if old == n)
        for n in counts
        if counts[n] > 1 and n != UNNAMED
    ]
    return out, warnings
