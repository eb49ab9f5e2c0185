# Every demo deck demo/<name>.ax is also a regression test: it checks its own
# results (checkTarget, exit(n)) and apex exits non-zero on a mismatch.
file(GLOB decks CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.ax)
foreach(deck ${decks})
  get_filename_component(name ${deck} NAME_WE)
  set(workdir ${CMAKE_CURRENT_BINARY_DIR}/${name}.d)
  file(MAKE_DIRECTORY ${workdir})
  add_test(NAME demo.${name} COMMAND $<TARGET_FILE:apex> ${deck} WORKING_DIRECTORY ${workdir})
  set_tests_properties(demo.${name} PROPERTIES
    ENVIRONMENT "AXROOT=${PROJECT_SOURCE_DIR};FLAPS_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data"
    SKIP_RETURN_CODE 77 LABELS demo)
endforeach()
