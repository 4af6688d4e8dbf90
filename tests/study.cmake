# Studies (docs/studies.md): `vismap study` plan/run/report/export end to end, serial, --jobs 2
# and GNU parallel byte-identical, the Slurm array script (tests/study_test.py).
add_test(NAME study
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/study_test.py $<TARGET_FILE:vismap> ${PROJECT_SOURCE_DIR})
# 28 s CPU (22 s user + 6 s system); 8 min wall at load average 25 on 2 cores.
set_tests_properties(study PROPERTIES TIMEOUT 900)
