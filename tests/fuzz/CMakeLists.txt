# libFuzzer targets (configure with CXX=clang++ -DEDWARDS_FUZZ=ON; the whole build is then
# instrumented, see the top-level CMakeLists.txt). ctest -L fuzz runs each one briefly from
# the scenes shipped in scenes/ (new inputs go to a temporary folder, not into scenes/).
file(GLOB EDWARDS_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(EDWARDS_FUZZ_SECONDS 20 CACHE STRING "How long ctest runs each fuzz target")
# `cmake --build build-fuzz --target fuzz` builds the targets only, not the instrumented rest.
add_custom_target(fuzz)
foreach(source ${EDWARDS_FUZZ_TARGETS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  add_dependencies(fuzz ${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE edwards_engine edwards_warnings)
  add_test(NAME fuzz.${name}
           COMMAND sh -c "corpus=$(mktemp -d) && $<TARGET_FILE:${name}> -max_total_time=${EDWARDS_FUZZ_SECONDS} -max_len=65536 -timeout=10 \"$corpus\" ${PROJECT_SOURCE_DIR}/scenes/small ${PROJECT_SOURCE_DIR}/scenes/paper; rc=$?; rm -rf \"$corpus\"; exit $rc")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
