# Filled in by the tools component.
