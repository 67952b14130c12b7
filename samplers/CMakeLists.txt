add_subdirectory(uniform)
add_subdirectory(ellipsoid)
