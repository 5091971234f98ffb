"""The physics as small compiled laws, one equation each (STYLE §5)."""

from snowslide import _jitcache  # noqa: F401  (before any @njit)
