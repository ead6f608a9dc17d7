# The demcal binary (build/demcal): the command line and the HTTP service, one executable.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)

# The OpenAPI description, built into the binary.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json DEMCAL_OPENAPI_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/service/openapi_text.h.in
               ${PROJECT_BINARY_DIR}/generated/server/generated/openapi_text.h @ONLY)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cpp)
demcal_unity_sources(cli_batches ${PROJECT_SOURCE_DIR} demcal_cli 8 ${CLI_SOURCES})  # as calibrate/
add_library(demcal_cli STATIC ${CLI_SOURCES} ${cli_batches})
target_include_directories(demcal_cli PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(demcal_cli PUBLIC calibrate dem CLI11::CLI11 PkgConfig::HTTPLIB spdlog::spdlog)
target_compile_definitions(demcal_cli PRIVATE DEMCAL_VERSION="${PROJECT_VERSION}"
                                              DEMCAL_WEB_ROOT="${PROJECT_BINARY_DIR}/web")
demcal_warnings(demcal_cli)
demcal_light_optimisation(demcal_cli)

add_executable(demcal main.cpp)
target_link_libraries(demcal PRIVATE demcal_cli)
set_target_properties(demcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
demcal_warnings(demcal)
demcal_light_optimisation(demcal)

# The status page: web/ and the chart library from npm (scripts/setup runs npm ci), copied
# into build/web on every build.
set(UPLOT_DIST ${PROJECT_SOURCE_DIR}/node_modules/uplot/dist)
add_custom_target(web_page ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/web/vendor
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/web ${PROJECT_BINARY_DIR}/web
  COMMAND ${CMAKE_COMMAND} -DSRC=${UPLOT_DIST} -DDST=${PROJECT_BINARY_DIR}/web/vendor
          -P ${CMAKE_CURRENT_SOURCE_DIR}/copy_vendor.cmake
  COMMENT "Status page into build/web")
add_dependencies(demcal web_page)
