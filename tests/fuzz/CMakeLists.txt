# libFuzzer targets (clang from Debian) for the job codec, the measured-data codec and the
# LAMMPS data reader. A project of its own, built by scripts/fuzz into build-fuzz/: the codec
# sources are compiled here with clang, coverage and ASan+UBSan; everything else they call is
# linked from the main build's static libraries (DEMCAL_BUILD_DIR, built first by scripts/test).
cmake_minimum_required(VERSION 3.18)
project(demcal_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(DEMCAL_BUILD_DIR ${ROOT}/build CACHE PATH "The main build (libdem.a, libcalibrate.a)")

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
set(MPI_CXX_SKIP_MPICXX ON)  # libcalibrate.a holds the MPI task farm (MPI's C interface)
find_package(MPI REQUIRED COMPONENTS CXX)

set(SAN address,undefined)
include(${ROOT}/calibrate/fuzzed_sources.cmake)
list(TRANSFORM DEMCAL_FUZZED_SOURCES PREPEND ${ROOT}/)
include(${ROOT}/cmake/compile_time.cmake)
set(FUZZ_CODEC_SOURCES ${DEMCAL_FUZZED_SOURCES} ${ROOT}/server/service/limits.cpp)
demcal_unity_sources(codec_batches ${ROOT} fuzz_codecs 4 ${FUZZ_CODEC_SOURCES})  # as calibrate/
add_library(fuzz_codecs OBJECT ${FUZZ_CODEC_SOURCES} ${codec_batches})
target_include_directories(fuzz_codecs PUBLIC ${ROOT})
target_link_libraries(fuzz_codecs PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
# -fdebug-prefix-map: debug paths relative to the clone, so the compiler cache hits from any clone.
target_compile_options(fuzz_codecs PUBLIC -O1 -g -fdebug-prefix-map=${ROOT}=. -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,${SAN}
                       -fno-sanitize-recover=undefined)

foreach(t job_codec measured_data lammps_data)
  add_executable(fuzz_${t} fuzz_${t}.cpp $<TARGET_OBJECTS:fuzz_codecs>)
  target_link_libraries(fuzz_${t} PRIVATE fuzz_codecs ${DEMCAL_BUILD_DIR}/calibrate/libcalibrate.a
                        ${DEMCAL_BUILD_DIR}/dem/libdem.a nlopt SQLiteCpp sqlite3 gomp Threads::Threads MPI::MPI_CXX)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,${SAN})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,${SAN})
endforeach()
