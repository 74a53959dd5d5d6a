import sys

from sim.tools.cli import main

sys.exit(main())
