// Figures of a flown maneuver sequence (gear fly): DIR/fly_projections.png (x-y, x-z and
// y-z projections coloured by step, the other recorded repetitions in grey, red crosses
// where triggers fired, black squares at the steps' targets and centres) and
// DIR/fly_timeseries.png (position, velocity, body rates and motor thrusts against time,
// the active step shaded and each trigger marked).
#pragma once
#include <string>
#include <vector>

#include "harness/sequence.h"
#include "harness/sequence_run.h"

namespace gear::reports {

// episodes with a flight log are drawn, the first one in colour; throws
// std::runtime_error naming the path when a PNG cannot be written
void write_fly_plots(const harness::Sequence& seq,
                     const std::vector<harness::SequenceEpisode>& episodes, const std::string& dir);

}  // namespace gear::reports
