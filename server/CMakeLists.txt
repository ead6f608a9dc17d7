# The demcal command line (and, later, the HTTP service): one binary, build/demcal.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(demcal_cli STATIC ${CLI_SOURCES})
target_include_directories(demcal_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(demcal_cli PUBLIC calibrate dem CLI11::CLI11)
demcal_warnings(demcal_cli)

add_executable(demcal main.cpp)
target_link_libraries(demcal PRIVATE demcal_cli)
set_target_properties(demcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
demcal_warnings(demcal)
