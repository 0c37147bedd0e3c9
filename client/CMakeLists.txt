add_subdirectory(primesh)
