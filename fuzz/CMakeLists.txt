# libFuzzer targets for every parser the tools expose (clang only: configure with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DSQ_FUZZ=ON
# and run them with scripts/fuzz.sh). Each fuzz/<name>_fuzz.cpp becomes the program <name>_fuzz.
file(GLOB SQ_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${SQ_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sq::sq)
  # --as-needed: only the calibration target loads sq_stereo and OpenCV (about 150 shared
  # libraries: seconds of start-up and 10k more coverage counters scanned after every input).
  target_link_options(${name} PRIVATE -fsanitize=fuzzer -Wl,--as-needed)
endforeach()
