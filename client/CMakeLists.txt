# `edwards`, the command line. One file per subcommand group.
file(GLOB EDWARDS_CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(edwards ${EDWARDS_CLIENT_SOURCES})
edwards_layer(edwards client)
# edwards_jobs for `edwards merge`, export and import, which write the server's database.
target_link_libraries(edwards PRIVATE edwards_jobs edwards_proto edwards_proto_convert
                      CLI11::CLI11 edwards_warnings)
