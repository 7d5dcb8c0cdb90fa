find_package(benchmark CONFIG REQUIRED)
file(GLOB EDWARDS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${EDWARDS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE edwards_engine benchmark::benchmark edwards_warnings)
  target_compile_definitions(${name} PRIVATE EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             EDWARDS_BINARY_DIR="${CMAKE_BINARY_DIR}")
endforeach()
