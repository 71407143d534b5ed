"""``python -m cadtoy``: the same as the ``cadtoy`` command."""

import sys

from cadtoy.cli import main

sys.exit(main())
