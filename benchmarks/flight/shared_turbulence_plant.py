#!/usr/bin/env python3
"""An experiment of the JSBSim study (docs/RESULTS.md): the plant of python/flock/jsbsim.py
with one turbulence stream for all aircraft instead of one per aircraft (each aircraft's JSBSim
gets the seed the first one gets), as if the aircraft, tens of metres apart, flew through the same
gusts of a field whose scale length (about 300 m at 200 m altitude, MIL-F-8785C) is much longer
than their separation. Everything else is the plant's. Run by flock-jsbsim-shared-turbulence
(flock-bench run --plant jsbsim --jsbsim-plant benchmarks/flight/flock-jsbsim-shared-turbulence)."""
import sys

from flock import jsbsim as fj

_M = 2**31 - 1
_init = fj.Aircraft.__init__


def _shared(self, *args, seed=1, aircraft_id=0, **kw):
    # Plant seeds aircraft i (id i from the bench) with (s * 1000003 + 7919 (i + 1)) mod M:
    # give every aircraft aircraft 0's seed.
    _init(self, *args, seed=(seed - 7919 * aircraft_id) % _M, aircraft_id=aircraft_id, **kw)


fj.Aircraft.__init__ = _shared

if __name__ == "__main__":
    sys.exit(fj.main())
