# The evaluator end to end: the CLI's bad-input contract and the real Rawseeds figures.
vismap_add_test(eval_cli_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_cli_test.cc DEPS vismap_core)
add_dependencies(eval_cli_test vismap)
vismap_add_test(eval_rawseeds_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_rawseeds_test.cc DEPS vismap_evaluation)
vismap_add_test(eval_kitti_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_kitti_test.cc DEPS vismap_evaluation)
# The planar evaluation's floor: the presets' true camera poses through `vismap run`'s evaluation.
vismap_add_test(eval_synth_floor_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/eval_synth_floor_test.cc
  DEPS vismap_stages vismap_datasets vismap_evaluation)
add_dependencies(eval_synth_floor_test vismap)
