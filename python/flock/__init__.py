"""flock: fixed-wing UAV flocking by stochastic dynamic programming - the Python tools."""
