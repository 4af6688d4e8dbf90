# The PTAM-style front-end (thesis Ch. 4-5): map, localization, map building, local BA.
# It knows nothing about files; pipeline/stages/track_stage does the I/O.
# CHOLMOD (SuiteSparse, which Ceres is built on) for the full BA's sparse reduced system.
find_path(VISMAP_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(VISMAP_CHOLMOD_LIBRARY cholmod REQUIRED)
set(VISMAP_FRONTEND_DEPS vismap_core Ceres::ceres ${OpenCV_LIBS} ${VISMAP_CHOLMOD_LIBRARY})
if(TARGET vismap_features)
  list(APPEND VISMAP_FRONTEND_DEPS vismap_features)
endif()
vismap_add_library(vismap_frontend
  SOURCES map.cc triangulation.cc pose_refinement.cc tracking_quality.cc motion_model.cc small_blurry_image.cc keyframe_policy.cc reprojection_cost.cc relative_pose_cost.cc stereo_ba_solver.cc local_ba.cc tracker_options.cc association.cc coarse_pose.cc coarse_patch_search.cc map_builder.cc tracker.cc tracker_relocalization.cc tracker_map_reuse.cc
  DEPS ${VISMAP_FRONTEND_DEPS})
target_include_directories(vismap_frontend SYSTEM PRIVATE ${VISMAP_CHOLMOD_INCLUDE_DIR})

vismap_add_test(frontend_test
  SOURCES map_test.cc association_test.cc triangulation_test.cc pose_refinement_test.cc motion_model_test.cc small_blurry_image_test.cc keyframe_policy_test.cc reprojection_cost_test.cc relative_pose_cost_test.cc local_ba_test.cc map_builder_test.cc
  DEPS vismap_frontend TIMEOUT 120)
