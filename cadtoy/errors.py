"""Errors that the command line turns into exit statuses."""

from __future__ import annotations


class SpecError(Exception):
    """A spec breaks TOYSPEC.md: every problem, one line each (``file: field.path: message``).

    Exit status 2.
    """

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class InfeasibleError(Exception):
    """No feasible (collision-free, IK-feasible) design was found. Exit status 3."""
