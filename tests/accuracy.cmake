# The CI accuracy check (docs/studies.md): the CI study against results/baselines/ci_study.json,
# and the proof that a deliberately worse variant turns it red. Each starts from an empty folder
# (the cache keys do not hash the code: an earlier build's runs would look up to date).
add_test(NAME accuracy_regression
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/accuracy_test.py check $<TARGET_FILE:vismap>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/ci_study)
add_test(NAME accuracy_detects_regression
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/accuracy_test.py detects $<TARGET_FILE:vismap>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/ci_study_worse)
# 16 runs: ~250 s at -j 2 on this machine; under the sanitizers (make sanitize) 3-5x slower, and
# 900 s timed out there (2026-12-21: 14 of 16 runs done, no sanitizer report).
if(VISMAP_SANITIZE)
  set_tests_properties(accuracy_regression accuracy_detects_regression PROPERTIES TIMEOUT 3600)
else()
  set_tests_properties(accuracy_regression accuracy_detects_regression PROPERTIES TIMEOUT 900)
endif()
# The comparison itself on hand-made figures (< 1 s of work).
add_test(NAME accuracy_check_baselines
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/check_baselines_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(accuracy_check_baselines PROPERTIES TIMEOUT 60)
