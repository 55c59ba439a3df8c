"""`cablewec paper` (not yet implemented)."""

from __future__ import annotations

from .app import app  # noqa: F401
