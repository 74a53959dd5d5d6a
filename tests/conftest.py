"""Every test server starts without the start-up computation of the thesis maps (settings
``precompute``): a test that needs it turns it on itself. Servers started in subprocesses
inherit the environment."""

import os

os.environ["IJL_PRECOMPUTE"] = "false"
