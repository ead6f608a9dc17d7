// Result files of an angle-of-repose test: result.json (mm and degrees), timeseries.csv,
// silhouette.csv. Shared by the CLI and, later, the service.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "calibrate/io/simulate_job.h"
#include "dem/scenarios/repose_test.h"

namespace demcal::io {

/// The measurement part of result.json (angles in degrees, lengths in mm).
nlohmann::json measurement_json(const dem::ReposeMeasurement& m);
nlohmann::json repose_result_json(const SimulateJob& job, const dem::ReposeTestResult& r);
void write_text(const std::filesystem::path& path, const std::string& text);
/// timeseries.csv and silhouette.csv as text (what the write_ functions write).
std::string timeseries_csv(const dem::ReposeTestResult& r);
std::string silhouette_csv(const dem::ReposeMeasurement& m);
void write_timeseries_csv(const std::filesystem::path& path, const dem::ReposeTestResult& r);
/// Final state as a LAMMPS-style dump (ITEM: ATOMS id type mol radius x y z vx vy vz), so that
/// `demcal measure` and other engines' tools read demcal's piles too.
void write_dump(const std::filesystem::path& path, const dem::ReposeTestResult& r);
/// Everything a simulate job writes into `dir` — result.json, timeseries.csv, silhouette.csv,
/// final.vtu, final.dump — and the result document.
nlohmann::json write_simulation_files(const std::filesystem::path& dir, const SimulateJob& job,
                                      const dem::ReposeTestResult& r);
void write_silhouette_csv(const std::filesystem::path& path, const dem::ReposeMeasurement& m);

}  // namespace demcal::io
