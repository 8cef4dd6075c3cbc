"""`python -m pantors`: the `pantors` command."""

import sys

from .cli import main

sys.exit(main())
