# `edwards`, the command line. One file per subcommand group.
file(GLOB EDWARDS_CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(edwards ${EDWARDS_CLIENT_SOURCES})
edwards_layer(edwards client)
# edwards_jobs for `edwards merge`, export and import, which write the server's database.
target_link_libraries(edwards PRIVATE edwards_jobs edwards_proto edwards_proto_convert
                      CLI11::CLI11 edwards_warnings)
# `edwards plot` runs this script; a copy beside the binary is where it looks first.
target_compile_definitions(edwards PRIVATE EDWARDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/edwards-plot.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/plot/edwards_plot.py
                           ${CMAKE_BINARY_DIR}/bin/edwards-plot.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plot/edwards_plot.py)
add_custom_target(edwards_plot_script ALL DEPENDS ${CMAKE_BINARY_DIR}/bin/edwards-plot.py)
add_dependencies(edwards edwards_plot_script)
