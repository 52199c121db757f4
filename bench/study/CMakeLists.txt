# Study benchmarks: bed preparation cost and packing per settle variant (not part of CI's pass/fail).
add_executable(bed-settling bed_settling.cpp)
target_link_libraries(bed-settling PRIVATE millkin_engine)
add_executable(record-memory record_memory.cpp)
target_link_libraries(record-memory PRIVATE millkin_engine)
