"""Which code ran: the package's git commit, when it runs from a checkout.

A version number names a release; between releases (an editable install of
a git checkout, as ``make install`` makes) only the commit says which code
computed a result. :func:`source_revision` is recorded in every run's
``metadata.json`` and shown in the report's traceability table.
"""
from __future__ import annotations

import functools
import subprocess
from pathlib import Path


@functools.lru_cache(maxsize=1)
def source_revision() -> str:
    """The git commit of the checkout the package runs from, with
    " (modified)" when its ``coaster_exudyn/`` files differ from that
    commit (a new file not ignored included); "" when it does not run from a git checkout (an installed wheel)
    or git is not there. Asked once per process."""
    package = Path(__file__).resolve().parent
    root = package.parent
    if not (root / ".git").exists():
        return ""

    def git(*args):
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              timeout=10)
    try:
        head = git("rev-parse", "HEAD")
        if head.returncode != 0:
            return ""
        dirty = git("status", "--porcelain", "--", str(package))
    except (OSError, subprocess.SubprocessError):
        return ""
    modified = dirty.returncode == 0 and bool(dirty.stdout.strip())
    return head.stdout.strip() + (" (modified)" if modified else "")
