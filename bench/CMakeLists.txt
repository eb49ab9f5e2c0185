# Benchmarks print figures; they are not tests. Build with `cmake --build build --target benchmarks`.
add_custom_target(benchmarks)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(${name} PRIVATE flaps_commands)
  add_dependencies(benchmarks ${name})
endforeach()
