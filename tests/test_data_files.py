"""The real logs the repository carries (``tests/data``): listed with their source, and the shared ones."""

from __future__ import annotations

import hashlib
from pathlib import Path

from bag_helpers import DATA, realdata

NOT_LOGS = {"SOURCES.md", "NOTICE", "LICENSE.Apache-2.0", "LICENSE.MPL-2.0", "LICENSE.upstream"}
LOGS = sorted(p for p in DATA.rglob("*") if p.is_file() and p.name not in NOT_LOGS)


def _blob(path: Path) -> str:
    """What ``git hash-object`` gives for the file, cut to the 12 digits SOURCES.md shows."""
    data = path.read_bytes()
    return hashlib.sha1(b"blob %d\0" % len(data) + data).hexdigest()[:12]


def test_each_log_is_listed_with_its_blob() -> None:
    sources = (DATA / "SOURCES.md").read_text(encoding="utf-8")
    assert LOGS
    for path in LOGS:
        folder = path.parent.relative_to(DATA).as_posix()
        assert folder in sources and path.name in sources and _blob(path) in sources, path


def test_each_log_is_the_shared_one() -> None:
    shared = realdata()
    for path in LOGS:
        assert path.read_bytes() == (shared / path.relative_to(DATA)).read_bytes(), path
