"""What the bench's e2e check scripts share: the runs' outputs under one work folder, the list of
checks that failed, and one way of saying the result (exit 1 when any failed)."""
import json
import os
import sys


class Checks:
    def __init__(self, name, work):
        self.name, self.work, self.failures = name, work, []

    def need(self, cond, what):
        if not cond:
            self.failures.append(what)

    def metrics(self, run):
        with open(os.path.join(self.work, run, "metrics.json")) as f:
            return json.load(f)

    def finish(self, passed="all checks passed"):
        if self.failures:
            print("%s: %d check(s) FAILED:" % (self.name, len(self.failures)))
            for f in self.failures:
                print("  - " + f)
            sys.exit(1)
        print("%s: %s" % (self.name, passed))
