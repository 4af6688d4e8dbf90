# Reliability (issue 11, docs/reliability.md): every command's bad-input, --out and cache
# contract through the binary, and the kill -9 resume test.
vismap_add_test(reliability_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/reliability_test.cc
  DEPS vismap_datasets TIMEOUT 240)
add_dependencies(reliability_test vismap)
add_test(NAME reliability_kill
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/reliability_kill_test.py
                 $<TARGET_FILE:vismap> ${PROJECT_SOURCE_DIR} 12 11)
# ~30 s on an idle 2-core machine; the timeout leaves room for a loaded one.
set_tests_properties(reliability_kill PROPERTIES TIMEOUT 900)
