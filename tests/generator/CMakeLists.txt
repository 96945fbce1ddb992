# Generator tests.
