# Tool tests.
