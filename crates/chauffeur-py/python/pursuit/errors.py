"""The exception raised for bad input."""

from __future__ import annotations

from typing import Optional

__all__ = ["ScenarioError"]


class ScenarioError(ValueError):
    """A scenario, study or game that the library refuses.

    The message is the library's own (the program ``chauffeur`` prints the same one). Where the
    library names the offending value, the attributes say which:

    * ``key`` -- the dotted scenario key (``"surface.mu"``), or ``None``;
    * ``value`` -- the value given, as text, or ``None``;
    * ``allowed`` -- what is allowed, as text, or ``None``.
    """

    def __init__(
        self,
        message: str,
        key: Optional[str] = None,
        value: Optional[str] = None,
        allowed: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.key = key
        self.value = value
        self.allowed = allowed
