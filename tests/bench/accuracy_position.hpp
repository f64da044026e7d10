#pragma once
// Where a reconstructed walk was at a time between its steps, for scoring against references.
#include <utility>
#include <vector>

namespace traverse::engine {
struct Step;
}

// Position at time t in the traverse frame: linear between the summits of the traverse, the
// start (0, 0) before the first step began.
std::pair<double, double> position_at(const std::vector<traverse::engine::Step>& steps, double t);
