"""The committed reproduction report says what it was made from, and a report made from other
code or data than the tree's fails here, naming the parts that moved."""

import subprocess
from pathlib import Path

from sim.tools import digest

REPORT = digest.ROOT / "docs" / "reproduction.md"


def test_the_committed_report_was_made_from_this_trees_code_and_data():
    recorded = digest.parse_digest(REPORT.read_text(encoding="utf-8"))
    assert recorded is not None, ("docs/reproduction.md carries no code digest in its header: regenerate it "
                                  "with `python -m sim reproduce`")
    total, parts = digest.report_digest()
    moved = digest.moved(recorded[1], parts)
    assert recorded[0] == total and not moved, (
        f"docs/reproduction.md was made from other code or data (its digest {recorded[0]}, the tree's {total}); "
        f"moved since: {', '.join(moved)}. Regenerate it with `python -m sim reproduce --fig7-6 ...` "
        "(docs/reproduction.md says how).")


def _tree(tmp_path: Path) -> Path:
    (tmp_path / "sim" / "joints").mkdir(parents=True)
    (tmp_path / "sim" / "data").mkdir()
    (tmp_path / "sim" / "__init__.py").write_text("")
    (tmp_path / "sim" / "joints" / "mtu.py").write_text("K = 1\n")
    (tmp_path / "sim" / "data" / "t.json").write_text("{}")
    (tmp_path / "requirements.lock").write_text("numpy==1\n")
    return tmp_path


def test_the_manifest_names_the_part_whose_content_changed_and_ignores_caches(tmp_path):
    root = _tree(tmp_path)
    total, before = digest.report_digest(root)
    assert set(before) == {"sim", "sim/joints", "sim/data", "lock"}
    cache = root / "sim" / "joints" / "__pycache__"
    cache.mkdir()
    (cache / "mtu.cpython-311.pyc").write_bytes(b"\0")
    assert digest.report_digest(root) == (total, before)  # a cache is not code
    (root / "sim" / "data" / "t.json").write_text('{"a": 1}')
    after_total, after = digest.report_digest(root)
    assert after_total != total and digest.moved(before, after) == ["sim/data"]
    (root / "requirements.lock").write_text("numpy==2\n")
    assert digest.moved(before, digest.report_digest(root)[1]) == ["lock", "sim/data"]


def test_untracked_files_and_mtimes_do_not_count_in_a_git_tree(tmp_path):
    root = _tree(tmp_path)
    run = lambda *a: subprocess.run(["git", *a], cwd=root, check=True, capture_output=True)  # noqa: E731
    run("init", "-q")
    run("add", ".")
    total = digest.report_digest(root)
    (root / "sim" / "joints" / "scratch.py").write_text("x = 2\n")  # untracked
    (root / "sim" / "joints" / "mtu.py").touch()
    assert digest.report_digest(root) == total


def test_a_header_field_round_trips():
    field = digest.digest_field()
    assert digest.parse_digest(f"(sim 0.1.0; {field}: more)") == digest.report_digest()
