# Calibration library: data and job codecs, simulators (DEM, replay), methods, solvers, cache.
file(GLOB_RECURSE CALIBRATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Unity batches (cmake/compile_time.cmake): the calibration layer's sources share the same heavy
# headers (nlohmann-json, Eigen), whose template instantiations are then compiled once per batch
# instead of once per file; this halves the library's cold compile time. The sources
# tests/fuzz compiles again form a batch of their own (calibrate/fuzzed_sources.cmake), so that
# the fuzz targets, which link this archive for everything else, never pull a second copy of
# them from it. Not for dem/: the core's inner loop is compiled file by file, as it is benchmarked.
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzzed_sources.cmake)
list(TRANSFORM DEMCAL_FUZZED_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE fuzzed)
list(SORT fuzzed)  # the glob's order, as the other batches
set(others ${CALIBRATE_SOURCES})
list(REMOVE_ITEM others ${fuzzed})
demcal_unity_sources(fuzzed_batches ${PROJECT_SOURCE_DIR} calibrate_fuzzed 8 ${fuzzed})
demcal_unity_sources(other_batches ${PROJECT_SOURCE_DIR} calibrate 8 ${others})
add_library(calibrate STATIC ${CALIBRATE_SOURCES} ${fuzzed_batches} ${other_batches})
target_include_directories(calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calibrate PUBLIC dem nlohmann_json::nlohmann_json NLopt::nlopt SQLiteCpp SQLite::SQLite3 Threads::Threads MPI::MPI_CXX)
demcal_warnings(calibrate)
demcal_light_optimisation(calibrate)
