# Tests of pbm/ (see tests/CMakeLists.txt for labels).
