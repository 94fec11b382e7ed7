# The shared option layer over getopt_long, used by every tool.
add_library(sq_cli STATIC common/cli.cpp common/tool_io.cpp)
target_include_directories(sq_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(sq_cli PUBLIC sq::sq_io)
target_compile_definitions(sq_cli PRIVATE SQ_VERSION="${PROJECT_VERSION}")

# The library modules each tool calls.
set(SQ_TOOL_MODULES_stereo-cloud sq::sq_stereo)
set(SQ_TOOL_MODULES_sq-filter sq::sq_filter)
set(SQ_TOOL_MODULES_sq-fit sq::sq_fit)
set(SQ_TOOL_MODULES_sq-grasp sq::sq_grasp)
set(SQ_TOOL_MODULES_sq-eval sq::sq_eval)
set(SQ_TOOL_MODULES_sq-eval-batch sq::sq_pipeline)
set(SQ_TOOL_MODULES_sq-eval-report sq::sq_render)
set(SQ_TOOL_MODULES_sq-eval-sim sq::sq_sim)

# Every folder tools/<name>/ with a main.cpp becomes the program <name>.
file(GLOB SQ_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SQ_TOOL_DIRS})
  get_filename_component(tool ${dir} NAME)
  if(tool STREQUAL "sq-eval-sim" AND NOT SQ_HAVE_MUJOCO)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/main.cpp)
    file(GLOB tool_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    add_executable(${tool} ${tool_sources})
    # Each tool links the modules it calls (SQ_TOOL_MODULES_<tool> above) and, with --as-needed,
    # loads nothing else: only sq-filter loads PCL's filters, only stereo-cloud and sq-eval-report
    # load OpenCV.
    target_link_libraries(${tool} PRIVATE sq_cli ${SQ_TOOL_MODULES_${tool}})
    target_link_options(${tool} PRIVATE -Wl,--as-needed)
    target_compile_options(${tool} PRIVATE -Wall -Wextra)
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    list(APPEND SQ_TOOLS ${tool})
  endif()
endforeach()
set(SQ_TOOLS ${SQ_TOOLS} PARENT_SCOPE)
# sq-eval runs its siblings sq-eval-report (aggregate, render), sq-eval-batch (batch) and, when
# MuJoCo is there, sq-eval-sim (simulate): building sq-eval builds them.
foreach(sibling sq-eval-report sq-eval-batch sq-eval-sim)
  if(TARGET sq-eval AND TARGET ${sibling})
    add_dependencies(sq-eval ${sibling})
  endif()
endforeach()
