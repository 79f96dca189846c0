"""``python -m pendsim.cli``: the ``pendsim`` command."""

import sys

from pendsim.cli import main

sys.exit(main())
