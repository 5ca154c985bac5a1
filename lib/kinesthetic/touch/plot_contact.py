"""Plot helper for notebook 07's figures of contact tasks: the spans of a log in contact.

Dissertation: Fig. 6.11, 6.12, 6.14, 7.8, 7.9.
"""

from __future__ import annotations

__all__ = ["shade"]


def shade(ax, x, where, **kw) -> None:
    """Shade the spans of ``x`` where ``where`` holds over the full height of ``ax`` (contact
    truth, a block); ``kw`` go to ``fill_between`` (color, label, alpha, zorder)."""
    ax.fill_between(x, 0, 1, where=where, transform=ax.get_xaxis_transform(), **kw)
