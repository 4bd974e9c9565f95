// Exact rewrites of an actor graph before it is exported: the exported actor computes the
// same numbers with fewer nodes (bit for bit in the C header, whose dense kernel sums each
// row in column order whatever the row count; only a zero's sign can differ, as an
// identity affine turns -0 into +0). Dead nodes are dropped (a network traces
// values its output never reads, e.g. the vector half of an equivariant last layer's
// input), chains of gathers become one gather, an affine that adds 0 and scales by 1
// disappears, and a dense layer read only through gathers is split into one dense layer
// per gather with just the rows it reads (so no gather is left between them).
#pragma once
#include "policies/graph.h"

namespace gear::deploy {

policies::Graph simplify(const policies::Graph& g);

}  // namespace gear::deploy
