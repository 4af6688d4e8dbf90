# The README and docs/*.md as a reader follows them: relative links and #anchors resolve, the
# README opens with `make demo` / `make test` (tests/docs_links_test.py, < 1 s).
add_test(NAME docs_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/docs_links_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_links PROPERTIES TIMEOUT 30)
