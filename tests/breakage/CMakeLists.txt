# Tests of breakage/ (see tests/CMakeLists.txt for labels).
