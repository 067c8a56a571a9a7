// The paper's claims (its text, docs/experiments.md §4.3) checked against one set of simulated results: the
// direction or ranking each claim asserts, with the numbers on both sides. Only directions and rankings
// are judged, because the paper's gains (its Table 2) are missing and its wind figures are flights.
#pragma once

#include <string>
#include <vector>

#include "study/experiments.hpp"
#include "io/json_writer.hpp"

namespace quadtune {

struct Claim {
  std::string id{};         ///< e.g. "step_rise_time"
  std::string statement{};  ///< what the paper claims, with its numbers
  std::string source{};     ///< e.g. "Fig. 8a-c"
  std::string simulated{};  ///< the simulated numbers
  std::string verdict{};    ///< "yes", "partly" or "no"
};

std::vector<Claim> CheckClaims(const std::vector<ControllerResults>& results);

void PrintClaims(std::ostream& out, const std::vector<Claim>& claims, const std::string& title);
/// claim,source,paper,simulated,reproduces
std::string ClaimsCsv(const std::vector<Claim>& claims);
void WriteClaimsJson(JsonWriter& json, const std::vector<Claim>& claims);

}  // namespace quadtune
