# The calibration sources that tests/fuzz compiles again with sanitizers and coverage (the job
# and measured-data codecs and what they call), relative to the repository root. calibrate/
# builds them as one unity batch of their own, so that the fuzz targets, which link
# libcalibrate.a for everything else, never pull a second copy of them from the archive.
set(DEMCAL_FUZZED_SOURCES
  calibrate/io/simulate_job.cpp calibrate/io/json_reader.cpp calibrate/io/sandbox.cpp
  calibrate/io/calibrate_job.cpp calibrate/data/measured.cpp
  calibrate/diagnose/diagnose_job.cpp calibrate/simulators/dem_simulator.cpp)
