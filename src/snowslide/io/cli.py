"""``snowslide export`` and ``snowslide plot``, registered by snowslide.cli."""

from __future__ import annotations

import argparse
from collections.abc import Callable


def register(
    sub: argparse._SubParsersAction,
) -> dict[str, Callable[[argparse.Namespace], int]]:
    return {}
