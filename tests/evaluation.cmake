# The evaluator end to end: the CLI's bad-input contract and the real Rawseeds figures.
vismap_add_test(eval_cli_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_cli_test.cc DEPS vismap_core)
add_dependencies(eval_cli_test vismap)
vismap_add_test(eval_rawseeds_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_rawseeds_test.cc DEPS vismap_evaluation)
vismap_add_test(eval_kitti_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_kitti_test.cc DEPS vismap_evaluation)
