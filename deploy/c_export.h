// The actor as one dependency-free C99 header (only <math.h>, and the freestanding <float.h>
// and <limits.h>) of the graph it is given (gear export passes it through graph_simplify.h
// first): weights as static const
// arrays, one work arena on the stack whose slots are reused once a value is dead, no heap
// and no mutable globals. Functions are compiled where GEAR_POLICY_IMPLEMENTATION is
// defined before the include (c_source() is such a file), declared everywhere else.
#pragma once
#include <string>

#include "deploy/export_meta.h"
#include "policies/graph.h"

namespace gear::deploy {

// sizes a build of the header needs (also written into it as macros)
struct CFootprint {
  long long weight_bytes = 0;  // static const data (floats and indices)
  long long work_floats = 0;   // stack arena of one call
};

// throws std::invalid_argument on a graph that is not 27 → 4 or holds a non-finite weight
std::string c_header(const policies::Graph& g, const ExportMeta& meta, CFootprint* footprint);
// the translation unit that compiles the implementation: includes header_name
std::string c_source(const std::string& header_name);

}  // namespace gear::deploy
