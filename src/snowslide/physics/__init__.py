"""The physics as small compiled laws, one equation each (STYLE §5)."""
