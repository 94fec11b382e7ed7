# libFuzzer targets for every parser the tools expose (clang only: configure with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DSQ_FUZZ=ON
# and run them with scripts/fuzz.sh). Each fuzz/<name>_fuzz.cpp becomes the program <name>_fuzz.
file(GLOB SQ_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${SQ_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sq::sq sq::sq_vision)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
