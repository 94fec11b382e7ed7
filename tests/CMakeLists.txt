find_package(GTest REQUIRED)
include(GoogleTest)

# All tests/*_test.cpp go into one binary (one link of the heavy dependencies, not one per file).
file(GLOB SQ_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# sim_*_test.cpp need lib/sim (MuJoCo).
if(NOT SQ_HAVE_MUJOCO)
  list(FILTER SQ_TEST_SOURCES EXCLUDE REGEX "/sim_[^/]*_test\\.cpp$")
endif()
add_executable(sq_tests ${SQ_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp)
# Compiled in batches of 8 files (a unity build): gtest, Eigen and nlohmann-json are parsed and
# instantiated once per batch, not once per file. Not one object per file: 5 test files took 38.9 s
# of CPU apart and 19.9 s as one batch (g++ 12 -O3, /usr/bin/time). Each file's helpers live in its
# own namespace sq::<file stem> so that files can share a batch.
set_target_properties(sq_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
target_link_libraries(sq_tests PRIVATE sq::sq GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
# The tools' shared option layer (tools/common), for its unit tests (cli_test.cpp).
target_link_libraries(sq_tests PRIVATE sq_cli)
target_include_directories(sq_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Paths the end-to-end tests need: the built tools, the source tree, and the shared reference data
# (tests that use ../shared/data skip with a message when it is absent).
target_compile_definitions(sq_tests PRIVATE
  SQ_TOOLS_DIR="${PROJECT_BINARY_DIR}/tools"
  SQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SQ_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
if(SQ_TOOLS)
  add_dependencies(sq_tests ${SQ_TOOLS})
endif()
gtest_discover_tests(sq_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Golden outputs of every tool of the chain (tests/golden/check_chain.sh), labelled `golden`:
#   ctest --test-dir build -L golden
foreach(case stereo-cloud sq-filter sq-filter-mug sq-fit sq-grasp)
  add_test(NAME golden.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_chain.sh ${PROJECT_BINARY_DIR} ${case}
                   ${CMAKE_CURRENT_BINARY_DIR}/golden-scratch/${case})
  set_tests_properties(golden.${case} PROPERTIES LABELS golden SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()

# The tool pages in docs/ and the tools' --help list the same long options (every option of
# --help in the page's options tables, no option in the tables that --help does not list).
if(SQ_TOOLS)
  set(SQ_TOOL_FILES "")
  foreach(tool ${SQ_TOOLS})
    list(APPEND SQ_TOOL_FILES $<TARGET_FILE:${tool}>)
  endforeach()
  add_test(NAME DocsMatchToolHelp
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_help_check.sh ${PROJECT_SOURCE_DIR}/docs ${SQ_TOOL_FILES})
endif()

# No function body in lib/ or tools/ over 150 lines (scripts/function_lengths.py): long functions
# are split into named stages.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME FunctionLengths
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --max 150
                   ${PROJECT_SOURCE_DIR}/lib ${PROJECT_SOURCE_DIR}/tools)
endif()
