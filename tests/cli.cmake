# The command-line interface as a user meets it: every command's --help says what it writes.
add_test(NAME cli_help
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_help_test.py $<TARGET_FILE:vismap>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_help PROPERTIES TIMEOUT 60)
