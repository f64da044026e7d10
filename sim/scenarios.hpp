#pragma once
// The scenario catalogue: each a Script, the same for every seed (the seed varies the walker's
// steps and the sensors, not the streets).
#include <string>
#include <string_view>
#include <vector>

#include "sim/script.hpp"

namespace traverse::sim {

struct ScenarioInfo {
  std::string name, description;
};

const std::vector<ScenarioInfo>& scenario_catalogue();

// std::invalid_argument naming the known scenarios when the name is not one of them.
Script scenario_script(std::string_view name);

}  // namespace traverse::sim
