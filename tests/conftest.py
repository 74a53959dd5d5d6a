"""Every test server starts without the start-up computation of the thesis maps (settings
``precompute``): a test that needs it turns it on itself. Servers started in subprocesses
inherit the environment."""

import os

os.environ["IJL_PRECOMPUTE"] = "false"

# FastAPI's TestClient sends ``Host: testserver``; the apps of the in-process tests answer it
# besides the loopback names (settings ``allowed_hosts``). A test of the default passes
# ``allowed_hosts=None`` itself.
os.environ.setdefault("IJL_ALLOWED_HOSTS", '["127.0.0.1", "localhost", "::1", "testserver"]')
