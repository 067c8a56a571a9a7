#include "study/tune_controllers.hpp"

#include <algorithm>
#include <set>

#include "core/parameter_space.hpp"

namespace quadtune {
namespace {

std::vector<std::string> Split(const std::string& name) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t dot; (dot = name.find('.', start)) != std::string::npos; start = dot + 1) {
    parts.push_back(name.substr(start, dot - start));
  }
  parts.push_back(name.substr(start));
  return parts;
}

std::string Join(const std::vector<std::string>& parts) {
  std::string name;
  for (const std::string& p : parts) name += (name.empty() ? "" : ".") + p;
  return name;
}

std::vector<std::string> TunableNames(const ControllerParams& params) {
  std::vector<std::string> names;
  std::visit([&](const auto& p) {
    for (const ParameterInfo& info : ParameterSpace(p)) names.push_back(info.name);
  }, params);
  return names;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> SymmetryOfTies(
    const std::vector<std::pair<std::string, std::string>>& ties) {
  std::vector<std::pair<std::string, std::string>> maps;
  for (const auto& [follower, leader] : ties) {
    const std::vector<std::string> f = Split(follower), l = Split(leader);
    if (f.size() != l.size()) continue;
    int differing = 0;
    std::pair<std::string, std::string> map;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f[i] != l[i]) {
        ++differing;
        map = {f[i], l[i]};
      }
    }
    if (differing == 1 && std::find(maps.begin(), maps.end(), map) == maps.end()) maps.push_back(map);
  }
  return maps;
}

std::vector<std::pair<std::string, std::string>> SymmetryTies(
    const ControllerParams& params, const std::vector<std::pair<std::string, std::string>>& symmetry) {
  const std::vector<std::string> names = TunableNames(params);
  const std::set<std::string> known(names.begin(), names.end());
  std::vector<std::pair<std::string, std::string>> ties;
  for (const std::string& name : names) {
    std::vector<std::string> parts = Split(name);
    bool tied = false;
    for (const auto& [from, to] : symmetry) {
      for (std::string& part : parts) {
        if (part != from) continue;
        part = to;
        const std::string leader = Join(parts);
        part = from;
        if (known.count(leader) && leader != name) {
          ties.emplace_back(name, leader);
          tied = true;
          break;
        }
      }
      if (tied) break;
    }
  }
  return ties;
}

Problem FamilyProblem(const Problem& problem, const ControllerParams& initial, std::string* rule, bool all_parameters) {
  Problem p = problem;
  const std::string family = FamilyName(initial), own = FamilyName(problem.initial);
  p.name = problem.name + "-" + family;
  p.initial = initial;
  if (family == own && !all_parameters) {
    if (rule) {
      *rule = problem.tuned_parameters.empty()
                  ? "all tunable parameters, the problem's ties and bounds (the problem's family)"
                  : "the problem's tune list (" + std::to_string(problem.tuned_parameters.size()) +
                        " parameters), ties and bounds (the problem's family)";
    }
    return p;
  }
  p.tuned_parameters.clear();
  p.bounds.clear();
  const auto symmetry = SymmetryOfTies(problem.ties);
  p.ties = SymmetryTies(initial, symmetry);
  if (rule) {
    std::string maps;
    for (const auto& [from, to] : symmetry) maps += (maps.empty() ? "" : ", ") + from + " follows " + to;
    *rule = "all " + std::to_string(TunableNames(initial).size()) + " tunable parameters in their default ranges" +
            (p.ties.empty() ? std::string()
                            : ", " + std::to_string(p.ties.size()) + " tied by the problem's symmetry (" + maps + ")");
  }
  return p;
}

FamilyTuning TuneFamily(const Problem& problem, const ControllerParams& initial, const TunerOptions& options,
                        bool all_parameters) {
  FamilyTuning t;
  t.family = FamilyName(initial);
  t.problem = FamilyProblem(problem, initial, &t.rule, all_parameters);
  const Objective objective(t.problem);
  t.parameters = objective.parameters();
  t.bundled_cost = objective.Evaluate(objective.InitialVector(), options.threads);
  t.summary = Tune(objective, options);
  t.tuned = objective.ParamsFromVector(t.summary.best_x);
  t.check = objective.EvaluateDetailed(t.summary.best_x, options.threads);
  return t;
}

}  // namespace quadtune
