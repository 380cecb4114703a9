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

  # The LED detector's readers of every pixel format and the MJPEG region decoder, compiled in
  # (instrumented) rather than linked from the camera library.
  set(_pixels ${CMAKE_SOURCE_DIR}/drivers/camera)
  add_executable(fuzz_frame_intensity fuzz_frame_intensity.cpp ${_pixels}/frame.cpp ${_pixels}/pixel_format.cpp
                 ${_pixels}/row_sums.cpp ${_pixels}/intensity_view.cpp ${_pixels}/intensity_reader.cpp
                 ${_pixels}/libjpeg_errors.cpp ${_pixels}/jpeg_restart_cutter.cpp
                 ${_pixels}/mjpeg_decoder.cpp ${_pixels}/frame_encoder.cpp)
  target_link_libraries(fuzz_frame_intensity PRIVATE opencv_core fmt::fmt PkgConfig::LIBJPEG)
  target_compile_options(fuzz_frame_intensity PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_frame_intensity PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
