# Filled in by the lcmtypes component.
