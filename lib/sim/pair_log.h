// Logging the pair's ticks into the recording layout (data/recording.h).
#pragma once

#include "data/recording.h"
#include "sim/pair.h"

namespace tempo::sim {

// Writes sample `s` into row `row` of `d` (sized beforehand), with time t = s.t_s.
void LogPairSample(const PairSample& s, Eigen::Index row, data::Demonstration& d);

// Converts a run of pair samples into a demonstration (QA counters included).
data::Demonstration DemonstrationFromSamples(const std::vector<PairSample>& samples);

}  // namespace tempo::sim
