# Benchmarks: every bench/*.cpp is one executable in <build>/bin, named after the file
# (bench_<stem> when the stem lacks the prefix). They print figures; they are not tests.
include(UnisphCompilerOptions)

file(GLOB UNISPH_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source IN LISTS UNISPH_BENCH_SOURCES)
  get_filename_component(stem "${source}" NAME_WE)
  if(stem MATCHES "^bench_")
    set(target "${stem}")
  else()
    set(target "bench_${stem}")
  endif()
  add_executable(${target} "${source}")
  target_link_libraries(${target} PRIVATE unisph::unisph unisph::io)
  unisph_target_defaults(${target})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
endforeach()
