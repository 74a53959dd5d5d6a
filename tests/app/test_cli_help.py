"""``python -m app --help`` lists every setting: its IJL_ variable, its default and what it does."""

import os
import subprocess
import sys

from pydantic_core import PydanticUndefined

from app.local_server import REPO_ROOT
from app.settings import Settings


def _help() -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("IJL_")}
    out = subprocess.run([sys.executable, "-m", "app", "--help"], cwd=REPO_ROOT, env=env, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_help_lists_every_setting_with_its_variable_and_default():
    text = _help()
    lines = {line.split()[0]: line for line in text.splitlines() if line.strip().startswith("IJL_")}
    for name, f in Settings.model_fields.items():
        var = f"IJL_{name.upper()}"
        assert var in lines, f"{var} missing from --help"
        default = f.default_factory() if f.default is PydanticUndefined else f.default
        shown = "(empty)" if default == [] else str(default).lower() if isinstance(default, bool) else str(default)
        assert f"default {shown}" in lines[var], lines[var]
        if f.description:
            assert f.description.split()[0] in lines[var]
    # The options name their variable and default too (the port defaults among them).
    flat = " ".join(text.split())
    for option, var, default in (("--port", "IJL_PORT", "8000"), ("--viewer-port", "IJL_VIEWER_PORT", "8080"),
                                 ("--host", "IJL_HOST", "127.0.0.1"), ("--data-dir", "IJL_DATA_DIR", "data")):
        assert option in flat and f"({var}; default {default}" in flat
