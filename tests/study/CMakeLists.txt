# Tests of study/ (see tests/CMakeLists.txt for labels).
