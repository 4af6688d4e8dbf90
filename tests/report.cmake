# The study report (scripts/report.py, scripts/check_page.py), run by /usr/bin/python3 under ctest
# on fake run folders the tests write (tests/report_fixture.py).
add_test(NAME report_tables
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/report_tables_test.py ${PROJECT_SOURCE_DIR}/scripts/report.py)
# report.html in headless chromium: exit 77 = skipped (chromium absent, VISMAP_REQUIRE_DATA unset).
add_test(NAME report_browser
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/report_browser_test.py ${PROJECT_SOURCE_DIR}/scripts)
# Measured 12 s CPU / 86-135 s wall (tables) and 8 s CPU / 76-87 s wall (browser) at load average 18-26;
# the timeouts leave room for a loaded 2-core machine.
set_tests_properties(report_tables PROPERTIES TIMEOUT 400)
set_tests_properties(report_browser PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77)
