// An evaluation shared out over parts (Objective::set_sharing), with the shares crossing the wire of
// optimize/validation_wire as `mpirun … quadtune tune` sends them: every part gets the cost, constraints
// and runs of one process to the bit, for any number of parts and threads, on the default problem, a
// spread of six airframes flown in lanes and a problem with margin loops. The parts here are threads of
// one test meeting once per evaluation, as the ranks of an MPI job meet in one all-gather.
#include <algorithm>
#include <bit>
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "cost/objective.hpp"
#include "io/problem_file.hpp"
#include "optimize/validation_wire.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// `parts` threads meet here once per evaluation: each leaves its share's bytes and takes every part's.
class Meeting {
 public:
  explicit Meeting(int parts) : shares_(static_cast<std::size_t>(parts)) {}
  std::vector<EvaluationShare> Exchange(int part, const EvaluationShare& mine) {
    std::unique_lock lock(mutex_);
    shares_[static_cast<std::size_t>(part)] = EncodeEvaluationShare(mine);
    const int round = round_;
    if (++arrived_ == static_cast<int>(shares_.size())) {
      met_ = shares_, arrived_ = 0, ++round_;
      woken_.notify_all();
    } else {
      woken_.wait(lock, [&] { return round_ != round; });
    }
    std::vector<EvaluationShare> all;  // no part leaves a new share before every part has taken these
    for (const std::string& bytes : met_) all.push_back(DecodeEvaluationShare(bytes));
    return all;
  }

 private:
  std::mutex mutex_;
  std::condition_variable woken_;
  std::vector<std::string> shares_, met_;
  int arrived_ = 0, round_ = 0;
};

void ExpectSameBits(const Evaluation& a, const Evaluation& b) {
  EXPECT_EQ(Bits(a.cost), Bits(b.cost));
  ASSERT_EQ(a.constraints.size(), b.constraints.size());
  for (std::size_t i = 0; i < a.constraints.size(); ++i) EXPECT_EQ(Bits(a.constraints[i]), Bits(b.constraints[i])) << i;
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].scenario, b.runs[i].scenario) << i;
    EXPECT_EQ(a.runs[i].spread_index, b.runs[i].spread_index) << i;
    EXPECT_EQ(Bits(a.runs[i].cost), Bits(b.runs[i].cost)) << i;
    EXPECT_EQ(Bits(a.runs[i].overshoot_percent), Bits(b.runs[i].overshoot_percent)) << i;
    EXPECT_EQ(Bits(a.runs[i].saturated_fraction), Bits(b.runs[i].saturated_fraction)) << i;
    EXPECT_EQ(a.runs[i].diverged, b.runs[i].diverged) << i;
  }
}

void ExpectPartsGiveTheOneProcessEvaluation(const std::string& problem_name, const std::vector<int>& part_counts) {
  const Problem problem =
      ReadProblemFile(test::SourceDir() / "configs" / "problems" / (problem_name + ".yaml")).problem;
  const Objective alone(problem);
  // The starting gains, gains 30 % up (clamped to the bounds), and a point the controller cannot take.
  const Eigen::VectorXd x0 = alone.InitialVector();
  Eigen::VectorXd up = x0 * 1.3;
  for (int i = 0; i < alone.dimension(); ++i) {
    up[i] = std::clamp(up[i], alone.parameters()[static_cast<std::size_t>(i)].lower,
                       alone.parameters()[static_cast<std::size_t>(i)].upper);
  }
  Eigen::VectorXd bad = x0;
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::VectorXd> points = {x0, up, bad};
  std::vector<Evaluation> expected;
  for (const Eigen::VectorXd& x : points) expected.push_back(alone.EvaluateDetailed(x, 1));
  for (const int parts : part_counts) {
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(problem_name + ": " + std::to_string(parts) + " parts, " + std::to_string(threads) + " threads");
      Meeting meeting(parts);
      std::vector<std::vector<Evaluation>> got(static_cast<std::size_t>(parts));
      std::vector<std::thread> workers;
      for (int part = 0; part < parts; ++part) {
        workers.emplace_back([&, part] {
          Objective objective(problem);
          objective.set_sharing(part, parts, [&meeting, part](const EvaluationShare& mine) {
            return meeting.Exchange(part, mine);
          });
          for (const Eigen::VectorXd& x : points) got[static_cast<std::size_t>(part)].push_back(objective.EvaluateDetailed(x, threads));
        });
      }
      for (std::thread& w : workers) w.join();
      for (int part = 0; part < parts; ++part) {
        for (std::size_t k = 0; k < points.size(); ++k) {
          SCOPED_TRACE("part " + std::to_string(part) + ", point " + std::to_string(k));
          ExpectSameBits(got[static_cast<std::size_t>(part)][k], expected[k]);
        }
      }
    }
  }
}

TEST(ObjectiveSharing, TheDefaultProblemOverTwoAndThreePartsIsTheOneProcessEvaluation) {
  ExpectPartsGiveTheOneProcessEvaluation("dclipid_paper", {2, 3});
}

TEST(ObjectiveSharing, ASpreadInLanesOverTwoToFiveAndMorePartsThanRunsIsTheOneProcessEvaluation) {
  ExpectPartsGiveTheOneProcessEvaluation("cascade_robust_lag", {2, 5, 13});  // 12 runs
}

TEST(ObjectiveSharing, MarginLoopsOverTwoAndFourPartsAreTheOneProcessEvaluation) {
  ExpectPartsGiveTheOneProcessEvaluation("cascade_lag_margins", {2, 4});  // 3 loops, 2 runs
}

TEST(ObjectiveSharing, OnePartOrNoExchangeIsOneProcess) {
  const Problem problem = ReadProblemFile(test::SourceDir() / "configs" / "problems" / "dclipid_paper.yaml").problem;
  Objective objective(problem);
  const Evaluation alone = objective.EvaluateDetailed(objective.InitialVector(), 1);
  int calls = 0;
  objective.set_sharing(0, 1, [&calls](const EvaluationShare& mine) {
    ++calls;
    return std::vector<EvaluationShare>{mine};
  });
  ExpectSameBits(objective.EvaluateDetailed(objective.InitialVector(), 1), alone);
  objective.set_sharing(1, 2, {});
  ExpectSameBits(objective.EvaluateDetailed(objective.InitialVector(), 1), alone);
  EXPECT_EQ(calls, 0);
}

TEST(EvaluationShareWire, EveryFieldComesBackToTheBitAndBytesItDidNotWriteAreRejected) {
  EvaluationShare share;
  share.margin_violations = {std::bit_cast<double>(std::uint64_t{0x7ff8dead0000beefu}), -0.0, -INFINITY, 10.0};
  share.runs = {{.scenario = "step", .spread_index = 3, .cost = 2e6, .overshoot_percent = NAN,
                 .saturated_fraction = std::numeric_limits<double>::denorm_min(), .diverged = true},
                {.scenario = "", .spread_index = -1, .cost = -0.0, .overshoot_percent = 0.1,
                 .saturated_fraction = 1.0, .diverged = false}};
  const std::string bytes = EncodeEvaluationShare(share);
  const EvaluationShare back = DecodeEvaluationShare(bytes);
  ASSERT_EQ(back.margin_violations.size(), share.margin_violations.size());
  for (std::size_t i = 0; i < share.margin_violations.size(); ++i) {
    EXPECT_EQ(Bits(back.margin_violations[i]), Bits(share.margin_violations[i])) << i;
  }
  ExpectSameBits(Evaluation{0.0, back.runs, {}}, Evaluation{0.0, share.runs, {}});
  EXPECT_TRUE(DecodeEvaluationShare(EncodeEvaluationShare({})).runs.empty());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_THROW((void)DecodeEvaluationShare(bytes.substr(0, n)), std::runtime_error) << n;  // cut short
  }
  EXPECT_THROW((void)DecodeEvaluationShare(bytes + "x"), std::runtime_error);
  EXPECT_THROW((void)DecodeEvaluationShare(EncodeValidationCases({})), std::runtime_error);  // another message
}

}  // namespace
}  // namespace quadtune
