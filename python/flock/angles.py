"""Angle helpers of the Python tools, in double precision (the C programs' are host/'s)."""
import math


def wrap_pi(a):
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi
