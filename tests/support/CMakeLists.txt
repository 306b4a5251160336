# Test fixtures shared by the suites (unique loopback domains, subprocess helpers).
sa_add_subdirectories()
