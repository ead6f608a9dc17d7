# Calibration library: data and job codecs, simulators (DEM, replay), methods, solvers, cache.
file(GLOB_RECURSE CALIBRATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(calibrate STATIC ${CALIBRATE_SOURCES})
target_include_directories(calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calibrate PUBLIC dem nlohmann_json::nlohmann_json NLopt::nlopt SQLiteCpp SQLite::SQLite3 Threads::Threads)
demcal_warnings(calibrate)
