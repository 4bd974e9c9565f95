// Episode results as bytes and back, exactly (doubles bit for bit): how MPI ranks hand
// their block of an evaluation to the others (comm/comm.h, cli/cmd_eval.cpp). The layout
// is private to one build: both ends are the same binary.
#pragma once
#include <string>
#include <vector>

#include "harness/episode.h"

namespace gear::harness {

std::string encode_episodes(const std::vector<EpisodeResult>& episodes);
// appends the decoded episodes; throws std::runtime_error on truncated or malformed bytes
void decode_episodes(const std::string& bytes, std::vector<EpisodeResult>& out);

}  // namespace gear::harness
