# Every dependency is a Debian package (scripts/setup installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)
find_package(SQLiteCpp REQUIRED)
find_package(SQLite3 REQUIRED)
# The MPI task farm (calibrate/exec/mpi_farm.cpp, docs/mpi.md): Open MPI's libopenmpi-dev.
# Only MPI's C interface is used: the C++ bindings (deprecated, and a second library to link)
# are kept out of the headers.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
