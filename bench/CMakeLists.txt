# Benchmarks: runnable by anyone, never part of CI's pass/fail.
add_subdirectory(pbm)
add_subdirectory(dem)
add_subdirectory(study)
