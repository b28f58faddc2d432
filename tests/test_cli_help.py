"""The command line's --help texts read as plain text (no Sphinx markup)."""
from __future__ import annotations

import argparse
import re

from coaster_exudyn.cli import build_parser
from coaster_exudyn.commands import plain

MARKUP = re.compile(r"``|:[a-z]+:`")


def test_every_help_text_is_plain():
    parser = build_parser()
    texts = {"coaster-exudyn": parser.format_help()}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            texts.update({name: sub.format_help() for name, sub in action.choices.items()})
    assert {"run", "study", "report", "replay", "ideal", "track"} <= set(texts)
    for name, text in texts.items():
        assert not MARKUP.search(text), f"{name} --help:\n{text}"
    assert "see coaster_exudyn.app.study):" in " ".join(texts["study"].split())
    assert "--workers 1 runs them in this process" in " ".join(texts["study"].split())


def test_plain_drops_roles_and_literals():
    assert plain(":mod:`a.b` and :func:`~c.d` with ``--x 1``") == "a.b and c.d with --x 1"
