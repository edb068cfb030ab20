"""``python -m semsafe``: the same as the ``semsafe`` command."""

import sys

from semsafe.cli.main import main

sys.exit(main())
