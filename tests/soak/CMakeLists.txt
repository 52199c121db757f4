# Whole-service proofs against the real millkin-server binary (issue 11): a bounded soak with SIGKILLs
# (the 10-minute one is `tests/soak/service_soak.py build/server/millkin-server examples`, docs/server.md)
# and the disk-full test on a small tmpfs (needs root; skipped with a message otherwise); a study job resumed
# after a SIGKILL.
find_program(MILLKIN_PYTHON3 python3 REQUIRED)
add_test(NAME service_soak_bounded
         COMMAND ${MILLKIN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service_soak.py $<TARGET_FILE:millkin-server>
                 ${PROJECT_SOURCE_DIR}/examples --duration 20 --kill-every 5 --clients 3)
add_test(NAME service_disk_full
         COMMAND ${MILLKIN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/disk_full.py $<TARGET_FILE:millkin-server>
                 ${PROJECT_SOURCE_DIR}/examples)
# A study killed part way goes on from its kept impacts to an uninterrupted run's answer (docs/study.md).
add_test(NAME service_study_resume
         COMMAND ${MILLKIN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/study_resume.py $<TARGET_FILE:millkin-server>
                 $<TARGET_FILE:millkin-run> ${PROJECT_SOURCE_DIR}/tests/web/study-tiny.json)
set_tests_properties(service_soak_bounded service_disk_full PROPERTIES LABELS integration TIMEOUT 900 RUN_SERIAL TRUE)
set_tests_properties(service_study_resume PROPERTIES LABELS integration TIMEOUT 600)
set_tests_properties(service_disk_full PROPERTIES SKIP_RETURN_CODE 77)
