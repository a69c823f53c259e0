import sys

from heavyarm.diagrams.cli.main import main

sys.exit(main())
