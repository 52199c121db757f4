# The engine: numerical library with no HTTP or database in it.
# Each concept folder builds its own static library; `millkin::engine` is all of them.
configure_file(common/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.hpp @ONLY)

add_subdirectory(common)
add_subdirectory(pbm)
add_subdirectory(dem)
add_subdirectory(breakage)
add_subdirectory(study)

add_library(millkin_engine STATIC processes.cpp)
add_library(millkin::engine ALIAS millkin_engine)
target_link_libraries(millkin_engine PUBLIC millkin_common millkin_pbm millkin_dem millkin_breakage millkin_study)

# Offline runner: runs a spec file through the same process registry as the server.
add_executable(millkin-run run_main.cpp)
target_link_libraries(millkin-run PRIVATE millkin_engine)
