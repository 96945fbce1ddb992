"""The command line every Python program of flock shares: the exit codes of every program
(docs/architecture.md, "Exit status"; flock.host, generated from host/'s flock/host/exit.h),
checked numeric options, and the one refusal line.

    flock-rollid: --dt: 'abc' is not a number
    flock-rollid: --dt: '9' is out of range (0.001 .. 30)

are the lines of a bad number, as for the C and C++ programs; any other refusal is one line
"<program>: error: <what is wrong>".
"""
import argparse
import math
import re
import sys

from flock.host import EXIT_BAD_INPUT, EXIT_FAILURE, EXIT_IO, EXIT_OK, EXIT_USAGE  # noqa: F401


class Refusal(Exception):
    """A refused input or a failed step: a one-line message and the exit code it ends with."""

    def __init__(self, message, code=EXIT_BAD_INPUT):
        super().__init__(message)
        self.code = code


def one_line(text, limit=400):
    """A message (or input quoted in one) as one printable line of at most limit characters."""
    s = "".join(c if c.isprintable() else "?" for c in " ".join(str(text).split()))
    return s if len(s) <= limit else s[:limit - 3] + "..."


def _bound(v):
    return "%g" % v


def number(lo=-math.inf, hi=math.inf):
    """argparse type: a finite float in [lo, hi]."""
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError("'%s' is not a number" % text) from None
        if not (math.isfinite(v) and lo <= v <= hi):
            raise argparse.ArgumentTypeError("'%s' is out of range (%s .. %s)" % (text, _bound(lo), _bound(hi)))
        return v
    return parse


def integer(lo, hi):
    """argparse type: a decimal integer in [lo, hi]."""
    def parse(text):
        try:
            v = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError("'%s' is not a number" % text) from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError("'%s' is out of range (%d .. %d)" % (text, lo, hi))
        return v
    return parse


class Parser(argparse.ArgumentParser):
    """argparse, refusing a bad command line with one line and EXIT_USAGE (argparse prints
    the usage and exits 2 by itself; its subcommand parsers are of this class too)."""

    def error(self, message):
        option = re.match(r"argument ([^:]+): (.*)", message)
        if option:  # "-o/--output" -> "--output"
            message = "%s: %s" % (option.group(1).split("/")[-1], option.group(2))
        sys.stderr.write("%s: %s\n" % (self.prog.split()[0], one_line(message)))
        sys.exit(EXIT_USAGE)


def run_main(program, run, argv=None):
    """run(argv) -> exit code; a Refusal becomes its one line on stderr and its code."""
    try:
        return run(sys.argv[1:] if argv is None else argv)
    except Refusal as e:
        sys.stderr.write("%s: error: %s\n" % (program, one_line(e)))
        return e.code
