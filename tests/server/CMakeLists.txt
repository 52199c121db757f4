# Tests of server/ (see tests/CMakeLists.txt for labels).
