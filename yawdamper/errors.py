"""Exceptions raised by yawdamper.

Every input error names the file, the key, the offending value and what was expected,
so that a user can fix a data file without reading the code.
"""

from __future__ import annotations

from typing import Any


class YawdamperError(Exception):
    """Base class of every error yawdamper raises on purpose."""


class InputError(YawdamperError, ValueError):
    """A data file or an argument is malformed, out of range or inconsistent.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    file : str, optional
        The file the value came from.
    key : str, optional
        Dotted key of the value inside the file (``tanks[0].fill``).
    value : object, optional
        The offending value.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 value: Any = None) -> None:
        self.file = file
        self.key = key
        self.value = value
        self.reason = message
        where = []
        if file:
            where.append(str(file))
        if key:
            where.append(f"key '{key}'")
        prefix = ": ".join([", ".join(where)]) if where else ""
        shown = f" (got {value!r})" if value is not None else ""
        super().__init__(f"{prefix}: {message}{shown}" if prefix else f"{message}{shown}")


class TrimError(YawdamperError, ValueError):
    """No trim (steady flight) exists for the requested flight condition."""


class InconclusiveError(YawdamperError):
    """A numerical certificate could not be established (never treated as a pass)."""
