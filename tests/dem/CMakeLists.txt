# Tests of dem/ (see tests/CMakeLists.txt for labels).
