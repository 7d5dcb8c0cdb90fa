# The DEM engine and the experiment layer: no server, SQLite or network code here.
file(GLOB EDWARDS_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/geometry/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/experiment/*.cpp)
add_library(edwards_engine STATIC ${EDWARDS_ENGINE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/version.cpp)
target_include_directories(edwards_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(edwards_engine PRIVATE EDWARDS_VERSION_STRING="${EDWARDS_VERSION_STRING}")
target_link_libraries(edwards_engine PUBLIC nlohmann_json::nlohmann_json PRIVATE edwards_warnings)

# The Edwards analysis (statistics, KDE, overlapping histograms, compactivity, quadron fit).
file(GLOB EDWARDS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*.cpp)
add_library(edwards_analysis STATIC ${EDWARDS_ANALYSIS_SOURCES})
target_include_directories(edwards_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(edwards_analysis PUBLIC Eigen3::Eigen Boost::boost nlohmann_json::nlohmann_json
                      PRIVATE edwards_warnings)
