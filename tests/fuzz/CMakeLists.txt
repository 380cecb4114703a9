# libFuzzer targets, built only with -DTIMERIG_FUZZ=ON and clang (CXX=clang++). CI runs them
# briefly; locally: build-fuzz/tests/fuzz/fuzz_frame_decoder -max_total_time=60
if(TIMERIG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TIMERIG_FUZZ needs clang (configure with CXX=clang++)")
  endif()
  add_executable(fuzz_frame_decoder fuzz_frame_decoder.cpp)
  target_link_libraries(fuzz_frame_decoder PRIVATE timerig_rig_protocol)
  target_compile_options(fuzz_frame_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_frame_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
