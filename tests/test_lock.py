"""requirements.lock pins every dependency that make run and make test install, and agrees with
pyproject.toml's ranges: a fresh clone installs the versions the report was made with."""

from __future__ import annotations

import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]


def lock() -> dict[str, Version]:
    out = {}
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            assert version, f"not an exact pin: {line!r}"
            out[canonicalize_name(name)] = Version(version)
    return out


def requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return [Requirement(r) for r in (*project["dependencies"], *project["optional-dependencies"]["dev"])]


def test_every_dependency_is_pinned_within_its_range():
    pins = lock()
    problems = []
    for r in requirements():
        got = pins.get(canonicalize_name(r.name))
        if got is None:
            problems.append(f"{r.name}: not in requirements.lock")
        elif not r.specifier.contains(got, prereleases=True):
            problems.append(f"{r.name}: locked {got} outside {r.specifier}")
    assert problems == []


def test_the_makefile_and_the_image_install_from_the_lock():
    assert "-c requirements.lock" in (ROOT / "Makefile").read_text()
    assert "-c requirements.lock" in (ROOT / "Dockerfile").read_text()


def test_a_pin_outside_a_range_is_found():
    r = Requirement("numpy>=2.4.6,<3")
    assert not r.specifier.contains(Version("3.0.0")) and r.specifier.contains(lock()["numpy"])
