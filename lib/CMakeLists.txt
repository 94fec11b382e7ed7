# The core library, in module folders: lib/<module>/include/sq/<module>/*.h (public, included as
# "sq/<module>/<name>.h") and lib/<module>/src/*.cpp (with the module's private headers). Each
# module is a shared library sq_<module> (alias sq::sq_<module>) that links only what it uses, so
# that a tool loads only the dependencies of the modules it calls (docs/design.md): PCL's filters
# and segmentation are loaded by the filter module alone, OpenCV by stereo and render alone.
# Sources are globbed so that adding a file to a module needs no edit here.
#
#   sq_add_module(NAME [PUBLIC targets...] [PRIVATE targets...])
function(sq_add_module name)
  cmake_parse_arguments(M "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/*.cpp)
  add_library(sq_${name} SHARED ${sources})
  add_library(sq::sq_${name} ALIAS sq_${name})
  target_include_directories(sq_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(sq_${name} PRIVATE -Wall -Wextra)
  target_link_libraries(sq_${name} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  target_link_options(sq_${name} PRIVATE -Wl,--as-needed)
  set_target_properties(sq_${name} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  install(DIRECTORY ${name}/include/sq DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set_property(GLOBAL APPEND PROPERTY SQ_MODULES sq_${name})
endfunction()

# LAPACK: the dense Bunch-Kaufman factorisation behind Ipopt for small KKT systems
# (sq/solver/ipopt_dense_solver.h).
find_package(LAPACK REQUIRED)

# Eigen (poses and points) and nlohmann-json (the documents of docs/design.md) are the public
# interface of every module; everything else stays private to the module that needs it.
sq_add_module(core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
sq_add_module(io PUBLIC sq_core PRIVATE liblzf::liblzf PkgConfig::STB)
sq_add_module(solver PRIVATE Eigen3::Eigen PkgConfig::IPOPT LAPACK::LAPACK)
# sq_solver kept as a dependency although fit calls nothing in it: its Ipopt clocks
# (solver/src/ipopt_clock.cpp) must be loaded ahead of libipopt for the fit's Ipopt solves too.
# Distances between clouds and surfaces (nearest neighbours, Chamfer, distance to a model), for the
# fit's report and the scores; PCL's kd-tree.
sq_add_module(metrics PUBLIC sq_core PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES})
target_include_directories(sq_metrics SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(sq_metrics PRIVATE ${PCL_DEFINITIONS})
sq_add_module(fit PUBLIC sq_core sq_metrics PRIVATE sq_io -Wl,--no-as-needed sq_solver -Wl,--as-needed Ceres::ceres
              PkgConfig::IPOPT)
sq_add_module(grasp PUBLIC sq_core PRIVATE sq_io sq_solver PkgConfig::IPOPT yaml-cpp)
# PCL's filter, segmentation and sample-consensus classes are templates compiled here for the one
# point type the steps use (PCL_NO_PRECOMPILE), not loaded from libpcl_segmentation, which needs
# libpcl_features: loading those two costs 104 ms of CPU per process, libpcl_filters 28 ms, against
# 10 ms for libpcl_common, kdtree, search and sample_consensus together (dlopen, perf stat).
sq_add_module(filter PUBLIC sq_core PRIVATE sq_io
              ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
              PkgConfig::LZ4)
target_include_directories(sq_filter SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(sq_filter PRIVATE ${PCL_DEFINITIONS} PCL_NO_PRECOMPILE)
sq_add_module(stereo PUBLIC sq_core sq_io PRIVATE ${OpenCV_LIBS} yaml-cpp)
target_include_directories(sq_stereo SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# eval: scenes, scores and comparisons; pipeline: the whole chain in process (sq-eval batch), kept
# apart so that sq-eval's scene and score, run once per trial by batch evaluations, load no fit
# solver and no PCL filter.
sq_add_module(eval PUBLIC sq_core sq_metrics sq_grasp PRIVATE sq_io)
sq_add_module(pipeline PUBLIC sq_core sq_eval sq_filter sq_fit sq_grasp PRIVATE sq_io)
sq_add_module(render PUBLIC sq_core sq_eval PRIVATE sq_io ${OpenCV_LIBS})
target_include_directories(sq_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The physics judge (MuJoCo), loaded only by sq-eval-sim: sq-eval itself never links it.
if(SQ_HAVE_MUJOCO)
  sq_add_module(sim PUBLIC sq_core sq_eval PRIVATE sq_io mujoco::mujoco yaml-cpp)
endif()

# sq::sq: every module, for programs that want the whole library (the tests, the benchmarks).
get_property(SQ_MODULES GLOBAL PROPERTY SQ_MODULES)
add_library(sq INTERFACE)
add_library(sq::sq ALIAS sq)
target_link_libraries(sq INTERFACE ${SQ_MODULES})

install(TARGETS sq ${SQ_MODULES} EXPORT sqTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

include(CMakePackageConfigHelpers)
install(EXPORT sqTargets NAMESPACE sq:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sq)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sqConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sqConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sq)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sqConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sqConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/sqConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sq)
