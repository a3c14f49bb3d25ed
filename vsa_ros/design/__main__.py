"""``python -m vsa_ros.design`` is ``vsa-design``."""

import sys

from vsa_ros.design.cli import main

sys.exit(main())
