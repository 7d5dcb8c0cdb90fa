find_package(benchmark CONFIG REQUIRED)
file(GLOB EDWARDS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM EDWARDS_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/load_service.cpp)
foreach(src ${EDWARDS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE edwards_engine benchmark::benchmark edwards_warnings)
  target_compile_definitions(${name} PRIVATE EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             EDWARDS_BINARY_DIR="${CMAKE_BINARY_DIR}")
endforeach()
# tap_phases also times the stored results (a run file).
target_link_libraries(tap_phases PRIVATE edwards_storage)
# The analysis's own accuracy (docs/analysis.md).
target_link_libraries(quadron_residual_covariance PRIVATE edwards_analysis)
target_link_libraries(block_bootstrap_bias PRIVATE edwards_analysis)

# The service under the load of a group (issue 13): the clients of the integration test
# (tests/integration/load_driver.cpp) against a fresh edwardsd, and the soak with kill -9.
add_executable(load_service load_service.cpp ${PROJECT_SOURCE_DIR}/tests/integration/load_driver.cpp
               ${PROJECT_SOURCE_DIR}/tests/integration/server_process.cpp)
target_link_libraries(load_service PRIVATE edwards_engine edwards_server
                      PkgConfig::HTTPLIB CLI11::CLI11 edwards_warnings)
target_compile_definitions(load_service PRIVATE EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EDWARDS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(load_service edwardsd edwards)
# A shortened soak (bench/soak.sh runs the 10 minutes): 2 minutes, kill -9 every 30 s.
if(EDWARDS_BUILD_TESTS)
  add_test(NAME service.soak_short COMMAND load_service --soak-minutes 2 --kill-every 30)
  set_tests_properties(service.soak_short PROPERTIES LABELS long TIMEOUT 1800)
endif()
