# libFuzzer targets; the libraries they link are instrumented too (top-level CMakeLists.txt,
# FLAPS_BUILD_FUZZERS). tools/fuzz.sh configures build-fuzz with clang and runs them all.
# Each target links only the library it drives, so a fuzz build compiles no solvers or viewers.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(fuzz_targets)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  if(name STREQUAL "fuzz_deck")
    target_link_libraries(${name} PRIVATE flaps_language)
  elseif(name STREQUAL "fuzz_savefile")
    target_link_libraries(${name} PRIVATE flaps_database)
  else()
    target_link_libraries(${name} PRIVATE flaps_formats)
  endif()
  list(APPEND fuzz_targets ${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${fuzz_targets})
