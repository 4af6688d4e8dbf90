# Tests of the Python helper scripts (scripts/), run by /usr/bin/python3 under ctest.
add_test(NAME scripts_table62
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/scripts_table62_test.py
                 ${PROJECT_SOURCE_DIR}/scripts/table62.py)
set_tests_properties(scripts_table62 PROPERTIES TIMEOUT 30)
