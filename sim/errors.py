"""Errors of the simulated things (kept here: sim/ never imports app/)."""

from __future__ import annotations


class SimInputError(ValueError):
    """Bad user input to a simulation (a world file, a pose): exit code 2 at the CLI."""
