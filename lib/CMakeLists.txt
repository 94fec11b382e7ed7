# The core library. One concept per file pair: lib/include/sq/<module>.h and lib/src/<module>.cpp.
# Sources are globbed so that adding a module needs no edit here.
file(GLOB SQ_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# Image work (stereo_*, render*, plot*) goes into a second library, sq_vision, the only one that
# links OpenCV: OpenCV's imgcodecs pulls in GDAL and about 150 shared libraries, which would
# dominate the start-up time of sq-fit, sq-grasp and sq-filter (a batch evaluation starts them
# thousands of times).
set(SQ_VISION_SOURCES ${SQ_LIB_SOURCES})
list(FILTER SQ_VISION_SOURCES INCLUDE REGEX "/src/(stereo_|render|plot)[^/]*\\.cpp$")
list(FILTER SQ_LIB_SOURCES EXCLUDE REGEX "/src/(stereo_|render|plot)[^/]*\\.cpp$")

add_library(sq SHARED ${SQ_LIB_SOURCES})
add_library(sq::sq ALIAS sq)
target_include_directories(sq PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(sq PRIVATE -Wall -Wextra)
# Eigen (poses and points) and nlohmann-json (the documents of docs/design.md) are part of the
# public interface; the rest stays private, so a user of the installed package needs only those two
# header-only libraries to compile against sq.
# LAPACK: the dense Bunch-Kaufman factorisation behind Ipopt for small KKT systems
# (ipopt_dense_solver.h).
find_package(LAPACK REQUIRED)
target_link_libraries(sq
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
          ${PCL_SAMPLE_CONSENSUS_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} ${PCL_FEATURES_LIBRARIES}
          liblzf::liblzf Ceres::ceres yaml-cpp PkgConfig::IPOPT LAPACK::LAPACK)
target_include_directories(sq SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(sq PRIVATE ${PCL_DEFINITIONS})
set_target_properties(sq PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

add_library(sq_vision SHARED ${SQ_VISION_SOURCES})
add_library(sq::sq_vision ALIAS sq_vision)
target_compile_options(sq_vision PRIVATE -Wall -Wextra)
target_link_libraries(sq_vision PUBLIC sq PRIVATE ${OpenCV_LIBS} yaml-cpp)
target_include_directories(sq_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(sq_vision PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

install(TARGETS sq sq_vision EXPORT sqTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/sq DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(CMakePackageConfigHelpers)
install(EXPORT sqTargets NAMESPACE sq:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sq)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sqConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sqConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sq)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sqConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sqConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/sqConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sq)
