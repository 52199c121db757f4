# The HDF5 result files opened with Debian's h5py (docs/server.md "Result files"): a pbm, a dem-impact
# and a small study through millkin-server, each file checked against the API's JSON.
# Debian's python3 (h5py is a Debian package; a pyenv python on PATH would not have it).
find_program(MILLKIN_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME hdf5_results_open_in_h5py
         COMMAND ${MILLKIN_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/results_open_in_h5py.py
                 --server $<TARGET_FILE:millkin-server> --root ${PROJECT_SOURCE_DIR})
set_tests_properties(hdf5_results_open_in_h5py PROPERTIES LABELS integration TIMEOUT 900)
