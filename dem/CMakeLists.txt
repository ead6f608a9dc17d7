# The DEM core: depends on Eigen (and OpenMP for the contact loops) only.
file(GLOB_RECURSE DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dem STATIC ${DEM_SOURCES})
target_include_directories(dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
demcal_warnings(dem)
# sqrt without errno: one instruction the optimiser may share between the contact kernels
# (sqrt(R* δ) in Hertz and Mindlin); the results are the same correctly rounded values.
target_compile_options(dem PRIVATE -fno-math-errno)
# The four-lane contact law (dem/contact/lanes.h): one build of its kernels for AVX2, chosen at
# run time. Like every file (the top CMakeLists.txt: -ffp-contract=off) neither build fuses a
# multiply and an add, so each lane reproduces the scalar law's roundings.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/contact/lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
endif()
