# edwardsd: the simulation service. Everything but main() is in edwards_server, so the tests
# link the same code the daemon runs.
find_package(gRPC CONFIG REQUIRED)
# cpp-httplib 0.11 is a compiled library here; its pkg-config file adds the defines that
# must match how it was built (toolchain-notes.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
file(GLOB EDWARDS_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM EDWARDS_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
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
target_include_directories(edwards_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(edwards_server PUBLIC edwards_proto edwards_proto_convert edwards_storage edwards_engine edwards_analysis
                      gRPC::grpc++ PkgConfig::HTTPLIB PRIVATE edwards_warnings)

add_executable(edwardsd main.cpp)
target_link_libraries(edwardsd PRIVATE edwards_server gRPC::grpc++_reflection CLI11::CLI11
                      Threads::Threads edwards_warnings)
