# edwardsd: the simulation service. Everything but main() is in edwards_server, so the tests
# link the same code the daemon runs.
find_package(gRPC CONFIG REQUIRED)
# cpp-httplib 0.11 is a compiled library here; its pkg-config file adds the defines that
# must match how it was built (toolchain-notes.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# The job database (store, job folders, merging run files): shared by edwardsd and the command
# line, so it is a layer of its own below both (cmake/layers.cmake).
set(EDWARDS_JOBS_SOURCES job.cpp store.cpp job_folder.cpp merge.cpp identity_hash.cpp)
list(TRANSFORM EDWARDS_JOBS_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_library(edwards_jobs STATIC ${EDWARDS_JOBS_SOURCES})
edwards_layer(edwards_jobs jobs)
target_link_libraries(edwards_jobs PUBLIC edwards_storage edwards_analysis PRIVATE edwards_warnings)

file(GLOB EDWARDS_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM EDWARDS_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${EDWARDS_JOBS_SOURCES})
# The page (GET /, /ui/...): server/ui/ compiled in as byte arrays (embed_ui.cmake).
file(GLOB_RECURSE EDWARDS_UI_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ui/*)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/ui_assets_data.cpp
  COMMAND ${CMAKE_COMMAND} -DUI_DIR=${CMAKE_CURRENT_SOURCE_DIR}/ui
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ui_assets_data.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_ui.cmake
  DEPENDS ${EDWARDS_UI_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_ui.cmake
  COMMENT "Compiling server/ui/ into edwardsd"
  VERBATIM)
add_library(edwards_server STATIC ${EDWARDS_SERVER_SOURCES}
            ${CMAKE_CURRENT_BINARY_DIR}/ui_assets_data.cpp)
edwards_layer(edwards_server server)
target_link_libraries(edwards_server PUBLIC edwards_jobs edwards_proto edwards_proto_convert
                      gRPC::grpc++ PkgConfig::HTTPLIB PRIVATE edwards_warnings)

add_executable(edwardsd main.cpp)
edwards_layer(edwardsd server)
target_link_libraries(edwardsd PRIVATE edwards_server gRPC::grpc++_reflection CLI11::CLI11
                      Threads::Threads edwards_warnings)
