find_package(benchmark REQUIRED)
# Every bench/<name>_bench.cpp is a Google Benchmark program <name>_bench (printed numbers, never
# asserted). Run them from the build tree: build/bench/<name>_bench.
file(GLOB SQ_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# sim_bench.cpp needs lib/sim (MuJoCo).
if(NOT SQ_HAVE_MUJOCO)
  list(FILTER SQ_BENCH_SOURCES EXCLUDE REGEX "/sim_bench\\.cpp$")
endif()
foreach(src ${SQ_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sq::sq benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE SQ_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
                            SQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
