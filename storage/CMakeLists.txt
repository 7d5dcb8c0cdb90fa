# Run files and, later, the server's store: everything that talks to SQLite.
file(GLOB EDWARDS_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(edwards_storage STATIC ${EDWARDS_STORAGE_SOURCES})
target_include_directories(edwards_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(edwards_storage PUBLIC SQLite::SQLite3 edwards_engine nlohmann_json::nlohmann_json
                      PRIVATE edwards_warnings)
