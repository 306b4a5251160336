# Libraries first; the `sa` executable last, since it links every library defined before it.
add_subdirectory(catalog)
add_subdirectory(launcher)
add_subdirectory(bench)
add_subdirectory(inspector)
add_subdirectory(study)
add_subdirectory(station)
add_subdirectory(sa)
