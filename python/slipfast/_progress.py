"""Progress bars for long batch calls (tqdm, optional)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from slipfast._validate import progress_flag

# Below this many points a call takes well under a second: no bar by default.
AUTO_THRESHOLD = 2_000_000


def progress_callback(
    progress: Any, total: int, weight: float = 1.0, unit: str = "pt"
) -> Callable[[int], None] | None:
    """A callback ``f(done)`` that advances a tqdm bar to ``done`` of ``total``, or None.

    ``progress=None`` shows a bar only when ``total * weight`` (the work in units of one map
    evaluation) is at least ``AUTO_THRESHOLD``, and only when tqdm is installed; ``True``
    requires tqdm; ``False`` never shows one. Anything else raises ``TypeError``: a
    ``progress="no"`` must not draw a bar.
    """
    progress = progress_flag(progress)
    if progress is False or (progress is None and total * weight < AUTO_THRESHOLD):
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise ImportError(
                "progress=True needs tqdm: pip install 'slipfast[progress]'"
            ) from None
        return None
    bar: Any = tqdm(total=total, unit=unit, unit_scale=True, leave=False)

    def update(done: int) -> None:
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    return update
