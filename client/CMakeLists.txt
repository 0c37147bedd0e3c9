add_subdirectory(primesh)
add_subdirectory(web)
