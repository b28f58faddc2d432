"""Subcommands of the ``coaster-exudyn`` command line (one module each)."""
from __future__ import annotations

import re


def plain(text: str) -> str:
    """A docstring paragraph as plain text for ``--help``: Sphinx roles
    (``:mod:`x```, ``:func:`~a.b```) and inline literals (````x````) lose their
    markup."""
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", text)
    return re.sub(r"``([^`]+)``", r"\1", text)
