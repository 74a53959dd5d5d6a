"""What a generated report was made from: a digest of the code and data (every git-tracked file
under ``sim/``) and of ``requirements.lock``, with a manifest per part, so that a test can tell
that the committed report is stale and name what moved since it was made.

The digest hashes file contents (not modification times): a fresh clone gives the same one.
Files are those ``git ls-files`` lists when git and a repository are there (untracked files do
not count), else every file under ``sim/`` but ``__pycache__`` and compiled files.
"""

from __future__ import annotations

import hashlib
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: The parts the manifest names: a top-level subpackage of sim (its directory), the files
#: directly under sim/ ("sim"), and the lock file ("lock").
LOCK = "requirements.lock"
#: Characters of the sha256 hex digests written into the report (64 bits: no collision by chance).
DIGEST_CHARS = 12
#: The report header's digest field: "digest <total> (part <d>, ...)".
_FIELD = re.compile(r"code digest (?P<total>[0-9a-f]+) \((?P<parts>[^)]*)\)")


def tracked_files(root: Path = ROOT) -> list[str]:
    """Paths (relative, posix) of the files the digest covers: git's tracked files under sim/
    and the lock file, or, without git, every file there but caches."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--", "sim", LOCK], cwd=root, capture_output=True,
                             check=True, timeout=30).stdout.decode()
        files = [f for f in out.split("\0") if f]
        if files:
            return sorted(f for f in files if (root / f).is_file())
    except (OSError, subprocess.SubprocessError):
        pass
    walked = [p.relative_to(root).as_posix() for p in (root / "sim").rglob("*")
              if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo")]
    return sorted(walked + ([LOCK] if (root / LOCK).is_file() else []))


def part_of(path: str) -> str:
    """The manifest part of a covered file: ``lock``, ``sim`` for files directly under sim/,
    else ``sim/<subpackage>``."""
    if path == LOCK:
        return "lock"
    bits = path.split("/")
    return "sim" if len(bits) == 2 else "/".join(bits[:2])


def manifest(root: Path = ROOT) -> dict[str, str]:
    """Per part, the short sha256 of its files' paths and contents, in path order."""
    hashes: dict = {}
    for f in tracked_files(root):
        h = hashes.setdefault(part_of(f), hashlib.sha256())
        h.update(f.encode() + b"\0" + (root / f).read_bytes() + b"\0")
    return {k: hashes[k].hexdigest()[:DIGEST_CHARS] for k in sorted(hashes)}


def report_digest(root: Path = ROOT) -> tuple[str, dict[str, str]]:
    """(the whole digest, the manifest): the whole one hashes the parts' digests in order."""
    parts = manifest(root)
    total = hashlib.sha256("".join(f"{k}={v};" for k, v in parts.items()).encode()).hexdigest()[:DIGEST_CHARS]
    return total, parts


def digest_field(root: Path = ROOT) -> str:
    """The header's field: ``code digest <total> (sim/analysis <d>, ..., lock <d>)``."""
    total, parts = report_digest(root)
    return f"code digest {total} (" + ", ".join(f"{k} {v}" for k, v in parts.items()) + ")"


def parse_digest(text: str) -> tuple[str, dict[str, str]] | None:
    """The digest and manifest a report's text carries (None: it carries none)."""
    m = _FIELD.search(text)
    if m is None:
        return None
    parts = dict(p.rsplit(" ", 1) for p in m["parts"].split(", ") if p)
    return m["total"], parts


def moved(recorded: dict[str, str], now: dict[str, str]) -> list[str]:
    """The parts whose digest differs between a report's manifest and the tree's (added and
    removed parts included)."""
    return sorted(k for k in set(recorded) | set(now) if recorded.get(k) != now.get(k))
