// Internal to boundary: §2.3's topology — the graph linking each candidate to its closest
// candidates ahead and behind along its tangent — and the loops flooded through it.
#ifndef PRIMESH_BOUNDARY_LOOPS_H_
#define PRIMESH_BOUNDARY_LOOPS_H_

#include <cstdint>
#include <vector>

#include "candidates.h"
#include "primesh/core/random.h"

namespace primesh::boundary::internal {

// For each candidate, the candidates it links to ahead along its tangent: the graph_neighbors
// closest within link_radius_factor · ε whose tangent runs the same way (a candidate on the far
// side of a thin strip runs the other way). Linking behind is the same edge seen from the other
// end, so only the forward edges are kept.
std::vector<std::vector<uint32_t>> LinkCandidates(const std::vector<Candidate>& candidates,
                                                  const BoundaryOptions& options);

// The loops through the graph, each as candidate indices in order: depth-first flooding from
// loop_seeds random seeds, keeping the longest loop back to its seed; its candidates (and those
// within ε of them, the same boundary seen twice) leave the graph; repeated until a round of
// seeds finds no loop. Loops shorter than min_loop_points are dropped.
std::vector<std::vector<uint32_t>> TraceLoops(const std::vector<Candidate>& candidates,
                                              const std::vector<std::vector<uint32_t>>& next,
                                              const BoundaryOptions& options, RandomStream& rng);

}  // namespace primesh::boundary::internal

#endif  // PRIMESH_BOUNDARY_LOOPS_H_
