import sys

from flock.view.server import main

sys.exit(main())
