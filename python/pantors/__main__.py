"""`python -m pantors`: the `pantors` command."""

import sys

from .cli.main import main

sys.exit(main())
