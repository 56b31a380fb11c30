"""``python -m insdesign`` runs the command-line interface."""

import sys

from insdesign.cli import main

sys.exit(main())
