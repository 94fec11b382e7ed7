# The shared option layer over getopt_long, used by every tool.
add_library(sq_cli STATIC common/cli.cpp common/tool_io.cpp)
target_include_directories(sq_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(sq_cli PUBLIC sq::sq)
target_compile_definitions(sq_cli PRIVATE SQ_VERSION="${PROJECT_VERSION}")

# Every folder tools/<name>/ with a main.cpp becomes the program <name>.
file(GLOB SQ_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SQ_TOOL_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/main.cpp)
    get_filename_component(tool ${dir} NAME)
    file(GLOB tool_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    add_executable(${tool} ${tool_sources})
    # --as-needed: a tool that uses nothing of sq_vision does not load it (nor OpenCV).
    target_link_libraries(${tool} PRIVATE sq_cli sq::sq_vision)
    target_link_options(${tool} PRIVATE -Wl,--as-needed)
    target_compile_options(${tool} PRIVATE -Wall -Wextra)
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    list(APPEND SQ_TOOLS ${tool})
  endif()
endforeach()
set(SQ_TOOLS ${SQ_TOOLS} PARENT_SCOPE)
# sq-eval runs sq-eval-report (the OpenCV part: aggregate, render): building one builds both.
if(TARGET sq-eval AND TARGET sq-eval-report)
  add_dependencies(sq-eval sq-eval-report)
endif()
