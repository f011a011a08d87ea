"""Errors of the Neo4j development server."""

from __future__ import annotations

from kg.errors import KGError


class Neo4jServerError(KGError, RuntimeError):
    """The Neo4j development server cannot be built, started, reached or stopped."""


class AlreadyRunningError(Neo4jServerError):
    """A server started from the same cache directory is still running."""


class BoltUnavailableError(Neo4jServerError):
    """Nothing answers Bolt at the address (no server, wrong port, still starting)."""


class BoltAuthError(Neo4jServerError):
    """A server answers Bolt but refuses the credentials."""
