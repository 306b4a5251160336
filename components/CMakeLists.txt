sa_add_subdirectories()
