# Filled in by the generator component.
