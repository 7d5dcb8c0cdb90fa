# `edwards`, the command line. One file per subcommand group.
file(GLOB EDWARDS_CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(edwards ${EDWARDS_CLIENT_SOURCES})
# edwards_server for `edwards merge`, which writes the server's database through its Store.
target_link_libraries(edwards PRIVATE edwards_engine edwards_storage edwards_analysis edwards_proto
                      edwards_proto_convert edwards_server CLI11::CLI11 edwards_warnings)
