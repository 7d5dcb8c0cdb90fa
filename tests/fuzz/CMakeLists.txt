# libFuzzer targets (configure with CXX=clang++ -DEDWARDS_FUZZ=ON; the whole build is then
# instrumented, see the top-level CMakeLists.txt). ctest -L fuzz runs each one briefly from its
# seed folders (new inputs go to a temporary folder, not into the seeds).
set(EDWARDS_FUZZ_SECONDS 20 CACHE STRING "How long ctest runs each fuzz target")
# `cmake --build build-fuzz --target fuzz` builds the targets only, not the instrumented rest.
add_custom_target(fuzz)

# edwards_fuzz(NAME LIBS lib... CORPUS dir... [SOURCES file...]): NAME.cpp and its ctest.
function(edwards_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS;CORPUS;SOURCES" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  add_dependencies(fuzz ${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${F_LIBS} edwards_warnings)
  list(JOIN F_CORPUS " " corpus)
  add_test(NAME fuzz.${name}
           COMMAND sh -c "corpus=$(mktemp -d) && $<TARGET_FILE:${name}> -max_total_time=${EDWARDS_FUZZ_SECONDS} -max_len=65536 -timeout=10 \"$corpus\" ${corpus}; rc=$?; rm -rf \"$corpus\"; exit $rc")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

# The scene parser and the sweep expansion, from the shipped scenes.
edwards_fuzz(fuzz_scene LIBS edwards_engine
             CORPUS ${PROJECT_SOURCE_DIR}/scenes/small ${PROJECT_SOURCE_DIR}/scenes/paper)
# The HTTP gateway and the services behind it, from a few valid requests (corpus_http/).
edwards_fuzz(fuzz_http LIBS edwards_server
             SOURCES http/byte_reader.cpp http/request_text.cpp http/service.cpp
             CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_http)
