# Tests mirror the source tree. Labels: "unit" (fast, also run under the sanitizers), "integration".
add_subdirectory(common)
add_subdirectory(pbm)
add_subdirectory(dem)
add_subdirectory(breakage)
add_subdirectory(study)
add_subdirectory(server)
add_subdirectory(web)
add_subdirectory(hdf5)
