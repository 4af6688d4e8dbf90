# Stage drivers run_<stage>(inputs, config) -> artifacts: the only layer that does file I/O
# for the modules. One file pair per stage; sources are globbed so stages can be added freely.
file(GLOB VISMAP_STAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER VISMAP_STAGE_SOURCES EXCLUDE REGEX "_(test|bench)\\.cc$")
if(VISMAP_STAGE_SOURCES)
  set(VISMAP_STAGE_DEPS "")
  foreach(lib vismap_loop vismap_fusion vismap_frontend vismap_features vismap_datasets vismap_evaluation vismap_core)
    if(TARGET ${lib})
      list(APPEND VISMAP_STAGE_DEPS ${lib})
    endif()
  endforeach()
  vismap_add_library(vismap_stages SOURCES ${VISMAP_STAGE_SOURCES} DEPS ${VISMAP_STAGE_DEPS})
endif()
