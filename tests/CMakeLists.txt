find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Fast unit and physics tests: every tests/unit/*.cpp goes into one binary.
file(GLOB EDWARDS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(edwards_unit_tests ${EDWARDS_UNIT_TESTS})
target_link_libraries(edwards_unit_tests PRIVATE edwards_engine edwards_storage edwards_analysis GTest::gtest_main
                      GTest::gmock Boost::boost edwards_warnings)
target_compile_definitions(edwards_unit_tests PRIVATE
                           EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EDWARDS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(edwards_unit_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# Long physics runs, excluded from scripts/test: run them with `ctest -L long`.
file(GLOB EDWARDS_LONG_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/long/*.cpp)
if(EDWARDS_LONG_TESTS)
  # The narrow phase's previous implementation, the reference of test_overlap_bitwise_long.cpp.
  add_executable(edwards_long_tests ${EDWARDS_LONG_TESTS}
                 ${CMAKE_CURRENT_SOURCE_DIR}/unit/overlap_reference.cpp)
  target_link_libraries(edwards_long_tests PRIVATE edwards_engine edwards_analysis GTest::gtest_main
                        edwards_warnings)
  target_compile_definitions(edwards_long_tests PRIVATE
                             EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             EDWARDS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(edwards_long_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS long TIMEOUT 3600)
endif()

# Command-line tests: scripts in tests/cli/*.sh run against build/bin.
file(GLOB EDWARDS_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${EDWARDS_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli)
endforeach()
# scripts/campaign drives edwardsd through its whole life: also one of the integration tests.
set_tests_properties(cli.campaign PROPERTIES LABELS "cli;integration" TIMEOUT 300)
# scripts/demo, the README's main job, on this build: two to three minutes of both cores.
set_tests_properties(cli.demo PROPERTIES TIMEOUT 600)

# Cluster tests: scripts in tests/cluster/*.sh start a real scheduler (or a schema validator)
# here; exit 77 where they cannot (not root, or the packages of scripts/setup missing): skipped.
file(GLOB EDWARDS_CLUSTER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cluster/*.sh)
foreach(script ${EDWARDS_CLUSTER_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cluster.${name} COMMAND bash ${script} ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(cluster.${name} PROPERTIES LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
# A task longer than its time limit, requeued until it is done: minutes, with the long tests.
set_tests_properties(cluster.slurm_time_limit PROPERTIES LABELS "cluster;long" TIMEOUT 1800)

# Integration tests: the real edwardsd (build/bin) on free loopback ports, driven over gRPC.
file(GLOB EDWARDS_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cpp)
add_executable(edwards_integration_tests ${EDWARDS_INTEGRATION_TESTS})
target_link_libraries(edwards_integration_tests PRIVATE edwards_server edwards_engine edwards_proto edwards_storage
                      PkgConfig::HTTPLIB GTest::gtest_main edwards_warnings)
target_compile_definitions(edwards_integration_tests PRIVATE
                           EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EDWARDS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
# LD_PRELOAD shim that kills edwardsd inside an SQLite commit (test_crash.cpp).
add_library(edwards_crash_in_fsync MODULE ${CMAKE_CURRENT_SOURCE_DIR}/integration/shim/crash_in_fsync.cpp)
target_link_libraries(edwards_crash_in_fsync PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(edwards_integration_tests PRIVATE
                           EDWARDS_CRASH_SHIM="$<TARGET_FILE:edwards_crash_in_fsync>")
# The tests start the binaries: build them first.
add_dependencies(edwards_integration_tests edwardsd edwards edwards_crash_in_fsync)
gtest_discover_tests(edwards_integration_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 120)

# The Python client package client/python (Debian's python3-grpcio, stubs generated at import
# or install time): the same calls from a second, independent client, many clients at once,
# its DataFrames, sweeps and analysis, pip install, and docs/python_client_example.py.
execute_process(COMMAND /usr/bin/python3 -c "import grpc, google.protobuf, pandas, matplotlib"
                RESULT_VARIABLE EDWARDS_PYTHON_GRPC OUTPUT_QUIET ERROR_QUIET)
if(EDWARDS_PYTHON_GRPC EQUAL 0)
  add_test(NAME python_client
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_client/test_server.py
                   ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_client PROPERTIES LABELS integration TIMEOUT 300)
else()
  message(WARNING "python3-grpcio, python3-pandas or python3-matplotlib is missing (scripts/setup "
                  "installs them): the python_client test is not registered")
endif()

# `edwards plot` (matplotlib from Debian): every figure from fixed inputs, its size and its data
# against `edwards analyze --json --curves`; also from a run file and from jobs of edwardsd.
execute_process(COMMAND /usr/bin/python3 -c "import matplotlib, numpy"
                RESULT_VARIABLE EDWARDS_PYTHON_PLOT OUTPUT_QUIET ERROR_QUIET)
if(EDWARDS_PYTHON_PLOT EQUAL 0)
  add_test(NAME plot COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot/test_plot.py
                             ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(plot PROPERTIES LABELS "cli;integration" TIMEOUT 300)
else()
  message(WARNING "python3-matplotlib is missing (scripts/setup installs it): the plot test is "
                  "not registered")
endif()

# Every tracked C++ file formatted by the root .clang-format (skipped, 77, outside a checkout).
add_test(NAME lint.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/clang_format.sh
                                        ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.clang_format PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

# The layering the build enforces (cmake/layers.cmake), probed with the compiler.
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/check.sh ${CMAKE_CXX_COMPILER}
                             ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS unit)

# The page of edwardsd in Debian's headless Chromium (tests/browser/page_test.py): exit 77,
# skipped, where there is no /usr/bin/chromium (scripts/setup installs it) or it cannot start.
add_test(NAME browser.page
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/page_test.py
                 ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-output/browser)
set_tests_properties(browser.page PROPERTIES LABELS "integration;browser" TIMEOUT 600
                     SKIP_RETURN_CODE 77)
