// The search code path on analytic functions with known optima (bounded, with and without
// constraints), determinism, and option validation.
#include "optimize/tuner.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

ParameterInfo Param(const char* name, double lo, double hi, bool log_scale = false) {
  return {name, "", 0.5 * (lo + hi), lo, hi, log_scale};
}

SearchProblem Rosenbrock() {
  return {{Param("x", -2.0, 2.0), Param("y", -1.0, 3.0)}, Eigen::Vector2d(-1.5, 2.5),
          [](const Eigen::VectorXd& v, int) {
            const double x = v[0], y = v[1];
            return Evaluation{(1 - x) * (1 - x) + 100 * (y - x * x) * (y - x * x), {}, {}};
          },
          {}};
}

TunerOptions Options(const std::string& global, const std::string& local, int global_budget = 3000) {
  TunerOptions o;
  o.global = {.algorithm = global, .max_evaluations = global_budget, .relative_x_tolerance = 1e-10,
              .relative_f_tolerance = 1e-14, .seed = 5};
  o.local = {.algorithm = local, .max_evaluations = 2000, .relative_x_tolerance = 1e-12,
             .relative_f_tolerance = 1e-15};
  return o;
}

class GlobalThenLocal : public ::testing::TestWithParam<std::string> {};

TEST_P(GlobalThenLocal, FindsTheRosenbrockMinimum) {
  for (const char* local : {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD"}) {
    const TunerSummary s = Search(Rosenbrock(), Options(GetParam(), local));
    EXPECT_NEAR(s.best_x[0], 1.0, 1e-3) << GetParam() << " + " << local;
    EXPECT_NEAR(s.best_x[1], 1.0, 2e-3) << GetParam() << " + " << local;
    EXPECT_LT(s.best_cost, 1e-6);
    EXPECT_LE(s.best_cost, s.initial_cost);
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, GlobalThenLocal,
                         ::testing::Values("GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_ESCH", "GN_MLSL_LDS"));

TEST(Search, OptimumOnABoundStaysInsideTheBounds) {
  // min (x − 3)² over [0, 1] (log scale on [0.01, 1] for y): the optimum is the upper bound.
  SearchProblem p{{Param("x", 0.0, 1.0), Param("y", 0.01, 1.0, true)}, Eigen::Vector2d(0.2, 0.5),
                  [](const Eigen::VectorXd& v, int) {
                    EXPECT_GE(v[0], 0.0);
                    EXPECT_LE(v[0], 1.0);
                    EXPECT_GE(v[1], 0.01);
                    EXPECT_LE(v[1], 1.0);
                    return Evaluation{(v[0] - 3) * (v[0] - 3) + std::pow(std::log(v[1] / 0.1), 2), {}, {}};
                  },
                  {}};
  const TunerSummary s = Search(p, Options("GN_DIRECT_L", "LN_BOBYQA", 500));
  EXPECT_NEAR(s.best_x[0], 1.0, 1e-6);
  EXPECT_NEAR(s.best_x[1], 0.1, 1e-4);
}

TEST(Search, ConstrainedOptimumWithCobylaIsresAndAuglag) {
  // min (x − 2)² + (y − 2)² subject to x + y ≤ 2: the optimum is (1, 1) on the constraint.
  SearchProblem p{{Param("x", -3.0, 3.0), Param("y", -3.0, 3.0)}, Eigen::Vector2d(-1.0, 0.0),
                  [](const Eigen::VectorXd& v, int) {
                    return Evaluation{(v[0] - 2) * (v[0] - 2) + (v[1] - 2) * (v[1] - 2), {}, {v[0] + v[1] - 2.0}};
                  },
                  {0}};
  for (const auto& [global, local] : {std::pair{"GN_ISRES", "LN_COBYLA"}, std::pair{"GN_DIRECT_L", "AUGLAG"}}) {
    TunerOptions o = Options(global, local, 4000);
    const TunerSummary s = Search(p, o);
    EXPECT_NEAR(s.best_x[0], 1.0, 2e-3) << global << " + " << local;
    EXPECT_NEAR(s.best_x[1], 1.0, 2e-3) << global << " + " << local;
    EXPECT_LE(s.best_x[0] + s.best_x[1], 2.0 + 1e-5);
  }
}

TEST(Search, SameSeedSameResultAndStopFlagEndsTheSearch) {
  const TunerOptions o = Options("GN_CRS2_LM", "LN_SBPLX", 400);
  const TunerSummary a = Search(Rosenbrock(), o), b = Search(Rosenbrock(), o);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_EQ(a.evaluations, b.evaluations);

  std::atomic<bool> stop{false};
  TunerOptions stopping = o;
  stopping.stop = &stop;
  int seen = 0;
  stopping.progress = [&](const TuneProgress&) {
    if (++seen == 50) stop = true;
  };
  const TunerSummary s = Search(Rosenbrock(), stopping);
  EXPECT_EQ(s.termination, TerminationReason::kStopped);
  EXPECT_LE(s.evaluations, 53);  // the evaluation in flight and the stage's first one
  EXPECT_LE(s.best_cost, s.initial_cost);
}

TEST(Search, CheckpointReplayGivesTheSameResultWithoutReevaluating) {
  std::vector<std::pair<Eigen::VectorXd, StoredEvaluation>> log;
  TunerOptions o = Options("GN_DIRECT_L", "LN_BOBYQA", 300);
  o.record = [&](const Eigen::VectorXd& x, const StoredEvaluation& e) { log.emplace_back(x, e); };
  const TunerSummary first = Search(Rosenbrock(), o);
  int fresh = 0;
  SearchProblem counted = Rosenbrock();
  auto inner = counted.evaluate;
  counted.evaluate = [&](const Eigen::VectorXd& x, int t) { ++fresh; return inner(x, t); };
  TunerOptions resume = o;
  resume.record = nullptr;
  resume.cached = [&](const Eigen::VectorXd& x) -> std::optional<StoredEvaluation> {
    for (const auto& [y, e] : log) {
      if (y == x) return e;
    }
    return std::nullopt;
  };
  const TunerSummary second = Search(counted, resume);
  EXPECT_EQ(second.best_x, first.best_x);
  EXPECT_EQ(fresh, 1);  // only the summary's initial-cost evaluation is not a stage evaluation
}

TEST(TunerSummary, BriefReportShowsAnUndefinedChangeAsADash) {
  TunerSummary s;
  s.evaluations = 3;
  auto cost_line = [&](double initial, double best) {
    s.initial_cost = initial, s.best_cost = best;
    const std::string report = s.BriefReport();
    return report.substr(0, report.find(", 3 evaluations"));
  };
  EXPECT_EQ(cost_line(2.0, 1.0), "cost 2 -> 1 (-50.0 %)");
  EXPECT_EQ(cost_line(2.0, 2.0), "cost 2 -> 2 (+0.0 %)");
  EXPECT_EQ(cost_line(INFINITY, INFINITY), "cost inf -> inf (-)");  // was "(-nan %)"
  EXPECT_EQ(cost_line(INFINITY, 1.0), "cost inf -> 1 (-)");
  EXPECT_EQ(cost_line(0.0, 1.0), "cost 0 -> 1 (-)");
  EXPECT_EQ(cost_line(1e-300, 1e300), "cost 1e-300 -> 1e+300 (-)");  // the percentage overflows
}

TEST(TunerOptions, BadOptionsNameTheOption) {
  auto message = [](const TunerOptions& o) {
    try {
      o.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  TunerOptions unknown = Options("GN_NOPE", "LN_BOBYQA");
  EXPECT_NE(message(unknown).find("global.algorithm: unknown algorithm 'GN_NOPE'"), std::string::npos);
  TunerOptions zero = Options("GN_DIRECT_L", "LN_BOBYQA", 0);
  EXPECT_NE(message(zero).find("global.max_evaluations: expected a budget > 0"), std::string::npos);
  SearchProblem infeasible = Rosenbrock();
  infeasible.parameters[0].lower = 3.0;
  try {
    (void)Search(infeasible, Options("GN_DIRECT_L", "LN_BOBYQA"));
    FAIL() << "infeasible bounds accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bounds.x: expected lower <= upper"), std::string::npos);
  }
}

}  // namespace
}  // namespace quadtune
