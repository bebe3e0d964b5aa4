"""tinyos-main's ``tinyos.tossim`` package: ``TossimApp`` (``NescApp`` and its variable and enum tables)."""

__all__ = ["TossimApp"]
