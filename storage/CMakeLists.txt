# Run files and the tap codec: everything of the engine's runs that talks to SQLite.
file(GLOB EDWARDS_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(edwards_storage STATIC ${EDWARDS_STORAGE_SOURCES})
edwards_layer(edwards_storage storage)
target_link_libraries(edwards_storage PUBLIC SQLite::SQLite3 edwards_experiment
                      nlohmann_json::nlohmann_json PRIVATE edwards_warnings)
