"""The generated modules of the package flock for the Python fuzz targets: the build's (the build
tree's python/ on PYTHONPATH, as scripts/fuzz.sh and ctest give it) or, without a build, made
here as the build makes them (python/CMakeLists.txt): flock.lcmtypes by lcm-gen --python,
flock.host and flock.table_format by python/c_constants.cmake, joined to the package."""
import glob
import importlib
import os
import subprocess
import tempfile

import flock

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
CONSTANTS = {"host": ("HOST_", ["host/include/flock/host/exit.h", "host/include/flock/host/channels.h"]),
             "table_format": ("FLOCK_TBL_", ["runtime/include/flock/table_format.h"])}


def ensure(prefix):
    try:
        for module in ("lcmtypes", "host", "table_format"):
            importlib.import_module("flock." + module)
    except ImportError:
        out = tempfile.mkdtemp(prefix=prefix)
        subprocess.run(["lcm-gen", "--python", "--ppath", out] + sorted(glob.glob(os.path.join(REPO, "lcmtypes", "flock",
                                                                                           "*.lcm"))), check=True,
                       stdout=subprocess.DEVNULL)
        os.rename(os.path.join(out, "flock"), os.path.join(out, "lcmtypes"))
        for module, (define_prefix, headers) in CONSTANTS.items():
            subprocess.run(["cmake", "-DHEADERS=" + "|".join(os.path.join(REPO, h) for h in headers), "-DBASE=" + REPO,
                            "-DPREFIX=" + define_prefix, "-DOUT=" + os.path.join(out, module + ".py"),
                            "-P", os.path.join(REPO, "python", "c_constants.cmake")], check=True)
        flock.__path__.append(out)
