// Every --json output and JSON file of quadtune parsed by a real JSON parser (nlohmann-json, a test
// dependency only): valid JSON, one object, with command, schema_version and quadtune_version first.
#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "io/json_writer.hpp"
#include "io/manifest.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

#if __has_include(<nlohmann/json.hpp>)
#include <nlohmann/json.hpp>
#define QUADTUNE_HAVE_JSON_PARSER 1
#endif

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;

std::string Source(const std::string& relative) { return (quadtune::test::SourceDir() / relative).string(); }

void ExpectDocument(const std::string& text, const std::string& command) {
#ifdef QUADTUNE_HAVE_JSON_PARSER
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);  // throws on invalid JSON
  ASSERT_TRUE(j.is_object()) << command;
  auto key = j.begin();
  EXPECT_EQ(key.key(), "command");
  EXPECT_EQ(key.value(), command);
  ++key;
  EXPECT_EQ(key.key(), "schema_version");
  EXPECT_EQ(key.value(), kJsonSchemaVersion);
  ++key;
  EXPECT_EQ(key.key(), "quadtune_version");
  EXPECT_EQ(key.value(), QuadtuneVersion());
#else
  GTEST_SKIP() << "nlohmann/json.hpp not installed (scripts/install-deps.sh installs nlohmann-json3-dev)";
#endif
}

TEST(JsonDocuments, EveryCommandsJsonParsesWithItsVersions) {
  ScratchDir dir;
  const auto simulate = Cli({"simulate", "--json", "--duration", "2"});
  ASSERT_EQ(simulate.code, 0) << simulate.err;
  ExpectDocument(simulate.out, "simulate");
  const auto tune = Cli({"tune", "--budget", "2", "--out", (dir / "t").string(), "--json", "--quiet"});
  ASSERT_EQ(tune.code, 0) << tune.err;
  ExpectDocument(tune.out, "tune");
  ExpectDocument(ReadFile(dir / "t" / "summary.json"), "tune");
  const auto validate = Cli({"validate", "--gains", Source("configs/gains/dclipid_paper_table1.yaml"), "--problem",
                             "dclipid_paper", "--samples", "3", "--json"});
  ASSERT_EQ(validate.code, 0) << validate.err;
  ExpectDocument(validate.out, "validate");
  const auto analyze = Cli({"analyze", "--gains", "cascade", "--loops", "rate_yaw", "--quick", "--json", "--out",
                            (dir / "a").string()});
  ASSERT_EQ(analyze.code, 0) << analyze.err;
  ExpectDocument(analyze.out, "analyze");
  ExpectDocument(ReadFile(dir / "a" / "summary.json"), "analyze");
}

TEST(JsonDocuments, LogAndIdentifyJsonParseWithTheirVersions) {
  const auto ulog = quadtune::test::SharedPath("data/ulog/sample.ulg");
  const auto motors = quadtune::test::SharedPath("data/flight-logs/LOG00258_flight.csv");
  QUADTUNE_REQUIRE_SHARED_FILE(ulog);
  QUADTUNE_REQUIRE_SHARED_FILE(motors);
  ScratchDir dir;
  const auto info = Cli({"log", "info", ulog.string(), "--json"});
  ASSERT_EQ(info.code, 0) << info.err;
  ExpectDocument(info.out, "log info");
  const auto params = Cli({"log", "params", ulog.string(), "--json"});
  ASSERT_EQ(params.code, 0) << params.err;
  ExpectDocument(params.out, "log params");
  const auto identify = Cli({"identify", "--log", motors.string(), "--start", "1.3", "--end", "2.1", "--json",
                             "--no-plots", "--out", (dir / "id").string()});
  ASSERT_EQ(identify.code, 0) << identify.err;
  ExpectDocument(identify.out, "identify");
}

}  // namespace
}  // namespace quadtune::app
