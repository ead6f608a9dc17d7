// demcal synth: a "measured" data set made by the DEM. Every experiment of the synth job is
// simulated `replicates` times (packing seeds dem.seed + k) with the true rolling-friction
// coefficient and, when asked, one hidden effect switched on; each pile's angles along x and y,
// height and base diameter get Gaussian measurement noise of the given std, and the data set is
// written in the interchange format — the base set's shapes, materials, interactions and
// containers and the new measurements, with nothing that names the hidden effect.
#pragma once

#include <nlohmann/json.hpp>

#include "calibrate/diagnose/diagnose_job.h"
#include "calibrate/simulator.h"

namespace demcal::calib {

/// The data set document; `sim` must be built on the data set of io::synth_skeleton(job).
nlohmann::json synthesize(const io::SynthJob& job, Simulator& sim);

}  // namespace demcal::calib
