"""python -m wriggle.cli: the wriggle command."""
import sys

from . import main

sys.exit(main())
