# Tool tests.
add_subdirectory(lcm)
add_subdirectory(inspect)
