# Tool tests.
add_subdirectory(lcm)
