vismap_add_library(vismap_core
  SOURCES artifact.cc camera.cc config.cc errors.cc geometry.cc hash.cc log.cc output_folder.cc progress.cc robust.cc
          rigid_json.cc text_table.cc version.cc
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json BZip2::BZip2)
target_compile_definitions(vismap_core PRIVATE VISMAP_VERSION="${PROJECT_VERSION}")

vismap_add_test(core_test
  SOURCES geometry_test.cc camera_test.cc robust_test.cc config_test.cc artifact_test.cc
          text_table_test.cc progress_test.cc hash_test.cc
  DEPS vismap_core)
