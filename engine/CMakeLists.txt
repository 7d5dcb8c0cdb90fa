# The DEM engine and the experiment layer: no server, SQLite or network code here. One library
# per layer (cmake/layers.cmake), each linking only the layers below it.
file(GLOB EDWARDS_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/geometry/*.cpp)
add_library(edwards_geometry STATIC ${EDWARDS_GEOMETRY_SOURCES})
edwards_layer(edwards_geometry geometry)
target_link_libraries(edwards_geometry PRIVATE edwards_warnings)

file(GLOB EDWARDS_DYNAMICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/*.cpp)
add_library(edwards_dynamics STATIC ${EDWARDS_DYNAMICS_SOURCES})
edwards_layer(edwards_dynamics dynamics)
target_link_libraries(edwards_dynamics PUBLIC edwards_geometry Threads::Threads
                      PRIVATE edwards_warnings)

file(GLOB EDWARDS_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/experiment/*.cpp)
add_library(edwards_experiment STATIC ${EDWARDS_EXPERIMENT_SOURCES}
                                      ${CMAKE_CURRENT_SOURCE_DIR}/version.cpp)
edwards_layer(edwards_experiment experiment)
# The version header is rewritten at every build (cmake/version.cmake), so a commit followed by
# a rebuild records the new commit; only version.cpp includes it.
set(EDWARDS_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/edwards_version.h)
add_custom_target(edwards_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${EDWARDS_VERSION_HEADER}
          -DPROJECT_VERSION=${PROJECT_VERSION} -DGIT_DESCRIBE=${EDWARDS_GIT_DESCRIBE}
          -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${EDWARDS_VERSION_HEADER}
  COMMENT "" VERBATIM)
add_dependencies(edwards_experiment edwards_version_header)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/version.cpp PROPERTIES
                            INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated
                            OBJECT_DEPENDS ${EDWARDS_VERSION_HEADER})
target_link_libraries(edwards_experiment PUBLIC edwards_dynamics nlohmann_json::nlohmann_json
                      PRIVATE edwards_warnings)

# The Edwards analysis (statistics, KDE, overlapping histograms, compactivity, quadron fit).
file(GLOB EDWARDS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*.cpp)
add_library(edwards_analysis STATIC ${EDWARDS_ANALYSIS_SOURCES})
edwards_layer(edwards_analysis analysis)
target_link_libraries(edwards_analysis PUBLIC Eigen3::Eigen Boost::boost nlohmann_json::nlohmann_json
                      PRIVATE edwards_warnings)

# The whole engine with the repository root on the include path: for tests and benchmarks,
# which may look at any layer.
add_library(edwards_engine INTERFACE)
target_include_directories(edwards_engine INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(edwards_engine INTERFACE edwards_experiment)
