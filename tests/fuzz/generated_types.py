"""flock.lcmtypes for the Python fuzz targets: the build's (the build tree's python/ on
PYTHONPATH, as scripts/fuzz.sh and ctest give it) or, without a build, made here by lcm-gen
--python and joined to the package as the build joins it."""
import glob
import os
import subprocess
import tempfile

import flock

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def ensure(prefix):
    try:
        import flock.lcmtypes  # noqa: F401
    except ImportError:
        types = tempfile.mkdtemp(prefix=prefix)
        subprocess.run(["lcm-gen", "--python", "--ppath", types] + sorted(glob.glob(os.path.join(REPO, "lcmtypes", "flock",
                                                                                             "*.lcm"))), check=True,
                       stdout=subprocess.DEVNULL)
        os.rename(os.path.join(types, "flock"), os.path.join(types, "lcmtypes"))
        flock.__path__.append(types)
