// The ULog reader against PX4's own files (shared/data/ulog, decoded by pyulog into *_reference.csv),
// the same files cut and with bytes flipped, and small files written here for each rule of PX4's
// "ULog File Format" (PX4-Autopilot docs/en/dev_log/ulog_file_format.md).
#include "io/logs/ulog.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "tests/io/logs/ulog_writer.hpp"
#include "tests/test_data.hpp"

namespace quadtune::logs {
namespace {

// ---------------------------------------------------------------------------------------------------
// The tiny ULog writer for the synthetic files: tests/io/logs/ulog_writer.hpp

using synthetic::Bytes;
using synthetic::kNoFlags;
using synthetic::UlogWriter;

constexpr std::array<std::uint8_t, 8> kDataAppended{1, 0, 0, 0, 0, 0, 0, 0};
constexpr std::array<std::uint8_t, 8> kDefaultParametersFlag{1, 0, 0, 0, 0, 0, 0, 0};

LogSummary SummaryOf(const std::string& bytes, const ReadLimits& limits = {}) {
  std::istringstream in(bytes);
  return ReadUlogSummary(in, "test.ulg", limits);
}

Topic TopicOf(const std::string& bytes, std::string_view topic, int instance = 0) {
  std::istringstream in(bytes);
  return ReadUlogTopic(in, "test.ulg", topic, instance);
}

/// Runs `read`, expects a LogFormatError of one line "test.ulg: byte N: expected ..." containing
/// every one of `parts`; returns the message.
std::string ExpectFormatError(const std::function<void()>& read, const std::vector<std::string>& parts) {
  try {
    read();
  } catch (const LogFormatError& error) {
    const std::string what = error.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("test.ulg: byte ", 0), 0u) << what;
    EXPECT_NE(what.find(": expected "), std::string::npos) << what;
    for (const std::string& part : parts) EXPECT_NE(what.find(part), std::string::npos) << what << " lacks " << part;
    return what;
  }
  ADD_FAILURE() << "no LogFormatError";
  return {};
}

const TopicInfo* FindTopic(const LogSummary& summary, std::string_view name, int instance) {
  for (const TopicInfo& topic : summary.topics) {
    if (topic.name == name && topic.instance == instance) return &topic;
  }
  return nullptr;
}

const Parameter* FindParameter(const LogSummary& summary, std::string_view name) {
  for (const Parameter& parameter : summary.parameters) {
    if (parameter.name == name) return &parameter;
  }
  return nullptr;
}

double Seconds(std::uint64_t us) { return static_cast<double>(us) / 1e6; }

// A format with a nested type used before it is defined, arrays, padding in the middle, nested
// padding and a trailing padding, plus a char array: the cases of "'F': Format Message".
UlogWriter NestedFile() {
  UlogWriter w;
  w.FlagBits(kNoFlags, kNoFlags)
      .Format("outer:uint64_t timestamp;float[3] control;uint8_t[1] _padding1;inner[2] esc;char[2] tag;"
              "float[1] single;uint8_t[3] _padding0;")
      .Format("inner:int32_t rpm;uint8_t[2] _padding0;int16_t temp;")
      .Subscribe(0, 0, "outer");
  return w;
}

Bytes NestedRecord(std::uint64_t t_us, bool with_trailing_padding) {
  Bytes b;
  b.U64(t_us).F32(0.5f).F32(-1.0f).F32(2.25f).U8(0xee);
  b.I32(-1200).U8(0xee).U8(0xee).Put<std::int16_t>(35);
  b.I32(4800).U8(0xee).U8(0xee).Put<std::int16_t>(-7);
  b.Text("A\xff").F32(9.0f);
  if (with_trailing_padding) b.U8(0).U8(0).U8(0);
  return b;
}

// ---------------------------------------------------------------------------------------------------
// Synthetic files: definitions

TEST(UlogReader, LooksLikeUlogChecksTheSevenByteMagic) {
  EXPECT_TRUE(LooksLikeUlog(std::string("ULog\x01\x12\x35\x01", 8)));
  EXPECT_TRUE(LooksLikeUlog(std::string("ULog\x01\x12\x35", 7)));
  EXPECT_FALSE(LooksLikeUlog(std::string("ULog\x01\x12", 6)));
  EXPECT_FALSE(LooksLikeUlog("ULog\x01\x12\x36"));
  EXPECT_FALSE(LooksLikeUlog("timestamp,gyro"));
}

TEST(UlogReader, RefusesAWrongMagicAndAnEmptyInput) {
  ExpectFormatError([] { (void)SummaryOf("ULog\x01\x12\x36\x01 not a log at all"); },
                    {"byte 0:", "the ULog file magic 554c6f67011235", "found 554c6f67011236"});
  ExpectFormatError([] { (void)SummaryOf(""); }, {"byte 0:", "an empty input"});
}

TEST(UlogReader, ReadsHeaderVersionAndStartTime) {
  UlogWriter w(1, 123'456'789);
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.format, "ulog");
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.start_time_s, Seconds(123'456'789));
  EXPECT_EQ(s.end_time_s, Seconds(123'456'789));  // no data: the latest timestamp is the header's
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_FALSE(s.truncated_at_byte);
}

TEST(UlogReader, ReadsAFutureVersionWithAWarning) {
  UlogWriter w(7);
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.version, 7);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("version 7"), std::string::npos);
}

TEST(UlogReader, FlattensNestedTypesArraysAndCharsAsPyulogAndSkipsPadding) {
  UlogWriter w = NestedFile();
  w.Data(0, NestedRecord(5'000'000, false));
  const Topic topic = TopicOf(w.str(), "outer");
  const std::vector<std::string> expected = {"timestamp", "control[0]", "control[1]", "control[2]",
                                             "esc[0].rpm", "esc[0].temp", "esc[1].rpm", "esc[1].temp",
                                             "tag[0]", "tag[1]", "single"};
  EXPECT_EQ(topic.info.fields, expected);
  EXPECT_EQ(topic.info.units, std::vector<std::string>(expected.size()));
  ASSERT_EQ(topic.info.rows, 1);
  const std::vector<double> values = {5e6, 0.5, -1.0, 2.25, -1200, 35, 4800, -7, 'A', -1, 9.0};
  for (std::size_t f = 0; f < expected.size(); ++f) {
    ASSERT_EQ(topic.columns[f].size(), 1u);
    EXPECT_EQ(topic.columns[f][0], values[f]) << expected[f];
  }
  EXPECT_EQ(topic.time_s, std::vector<double>{Seconds(5'000'000)});
  ASSERT_NE(topic.Column("esc[1].rpm"), nullptr);
  EXPECT_EQ(topic.Column("esc[1].rpm")->front(), 4800);
  EXPECT_EQ(topic.Column("_padding1"), nullptr);
}

TEST(UlogReader, AcceptsTheTrailingPaddingPresentOrLeftOut) {
  UlogWriter w = NestedFile();
  w.Data(0, NestedRecord(1'000'000, false)).Data(0, NestedRecord(2'000'000, true));
  const Topic topic = TopicOf(w.str(), "outer");
  EXPECT_EQ(topic.time_s, (std::vector<double>{Seconds(1'000'000), Seconds(2'000'000)}));
  EXPECT_EQ(*topic.Column("single"), (std::vector<double>{9.0, 9.0}));
}

TEST(UlogReader, SkipsDataShorterThanItsFormatOrLongerThanItWithPaddingAsPyulogDoes) {
  UlogWriter w = NestedFile();
  Bytes cut;
  cut.Text(NestedRecord(1, false).str().substr(0, 20));
  Bytes extra = NestedRecord(2, true);
  extra.U8(0);
  const std::size_t first_wrong = w.size();
  w.Data(0, cut).Data(0, NestedRecord(3'000'000, false)).Data(0, extra);
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.topics.at(0).rows, 1);
  EXPECT_EQ(s.topics.at(0).first_time_s, Seconds(3'000'000));
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], "test.ulg: byte " + std::to_string(first_wrong) +
                               ": expected 43..46 data bytes for 'outer' instance 0 (its format), found 20 (2 such "
                               "messages skipped)");
}

TEST(UlogReader, ListsASubscribedTopicWithoutDataWithZeroRows) {
  // NestedFile defines `outer` (which uses `inner`) first; an array of length 1 has no index.
  UlogWriter w = NestedFile();
  const LogSummary s = SummaryOf(w.str());
  ASSERT_EQ(s.topics.size(), 1u);
  EXPECT_EQ(s.topics[0].rows, 0);  // subscribed, never logged
  EXPECT_EQ(s.topics[0].fields.back(), "single");
}

TEST(UlogReader, RefusesAFormatNamingAnUnknownType) {
  UlogWriter w;
  w.Format("top:uint64_t timestamp;gizmo[2] parts;").Subscribe(0, 0, "top");
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"byte 16:", "field 'parts' of format 'top'", "found 'gizmo'"});
}

TEST(UlogReader, RefusesASubscriptionOfAnUndefinedFormat) {
  UlogWriter w;
  w.Subscribe(0, 0, "ghost");
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"byte 16:", "'ghost', never defined"});
}

TEST(UlogReader, RefusesASubscribedFormatWithoutTimestamp) {
  UlogWriter w;
  w.Format("top:float x;").Subscribe(0, 0, "top");
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"'uint64_t timestamp' field", "'top'"});
}

TEST(UlogReader, AcceptsAnUnusedBrokenFormat) {
  UlogWriter w;
  w.Format("unused:nothing_here x;").Format("top:uint64_t timestamp;").Subscribe(0, 0, "top");
  w.Data(0, Bytes().U64(7));
  EXPECT_EQ(SummaryOf(w.str()).topics.at(0).rows, 1);
}

TEST(UlogReader, RefusesACycleOfNestedFormatsWithoutDeepRecursion) {
  UlogWriter two;
  two.Format("a:uint64_t timestamp;b inner;").Format("b:float x;a back;").Subscribe(0, 0, "a");
  ExpectFormatError([&] { (void)SummaryOf(two.str()); }, {"without a cycle", "'a' -> 'b' -> 'a'"});
  UlogWriter self;
  self.Format("a:uint64_t timestamp;a[2] again;").Subscribe(0, 0, "a");
  ExpectFormatError([&] { (void)SummaryOf(self.str()); }, {"'a' -> 'a'"});
}

TEST(UlogReader, RefusesNestingDeeperThanTheLimit) {
  UlogWriter w;
  w.Format("t0:uint64_t timestamp;t1 next;");
  for (int depth = 1; depth < 40; ++depth) {
    w.Format("t" + std::to_string(depth) + ":float x;t" + std::to_string(depth + 1) + " next;");
  }
  w.Format("t40:float x;").Subscribe(0, 0, "t0");
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"nested at most 16 deep"});
  ReadLimits deep;
  deep.max_nesting_depth = 64;
  EXPECT_EQ(SummaryOf(w.str(), deep).topics.at(0).fields.size(), 41u);
}

TEST(UlogReader, RefusesAHugeClaimedArrayBeforeAllocating) {
  UlogWriter direct;
  direct.Format("big:uint64_t timestamp;uint8_t[4000000000] blob;");
  ExpectFormatError([&] { (void)SummaryOf(direct.str()); }, {"byte 16:", "1 <= n <= 1048576", "'uint8_t[4000000000]'"});

  // Each array is allowed, their product is not: 60000 * 60000 * 60000 floats (with the field limit
  // lifted, so that the byte limit is the one that refuses it).
  UlogWriter nested;
  nested.Format("top:uint64_t timestamp;mid[60000] m;")
      .Format("mid:low[60000] l;")
      .Format("low:float[60000] f;")
      .Subscribe(0, 0, "top");
  ReadLimits many_fields;
  many_fields.max_fields_per_topic = std::numeric_limits<std::size_t>::max();
  ExpectFormatError([&] { (void)SummaryOf(nested.str(), many_fields); },
                    {"a format of at most 1048576 bytes", "'mid' of more"});
  ExpectFormatError([&] { (void)SummaryOf(nested.str()); }, {"at most 4096 fields", "'low' of more"});

  UlogWriter wide;  // 20 kB is a legal message, 5001 fields are more than max_fields_per_topic
  wide.Format("wide:uint64_t timestamp;float[5000] x;").Subscribe(0, 0, "wide");
  ExpectFormatError([&] { (void)SummaryOf(wide.str()); }, {"at most 4096 fields"});
}

TEST(UlogReader, RefusesManyWideSubscriptionsBeyondTheFieldsOfALog) {
  UlogWriter w;  // 4096 fields each are allowed, 2^18 over all topics are the cap: 64 instances
  w.Format("wide:uint64_t timestamp;float[4095] x;");
  for (int instance = 0; instance < 70; ++instance) w.Subscribe(static_cast<std::uint8_t>(instance), 0, "wide");
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"at most 262144 fields over all topics"});
}

TEST(UlogReader, RefusesMalformedFormatText) {
  UlogWriter no_colon;
  no_colon.Format("uint64_t timestamp");
  ExpectFormatError([&] { (void)SummaryOf(no_colon.str()); }, {"'message_name:type field;...'"});
  UlogWriter bad_field;
  bad_field.Format("x:uint64_t;");
  ExpectFormatError([&] { (void)SummaryOf(bad_field.str()); }, {"a field 'type name'", "'uint64_t'"});
  UlogWriter zero_array;
  zero_array.Format("x:uint64_t timestamp;float[0] none;");
  ExpectFormatError([&] { (void)SummaryOf(zero_array.str()); }, {"'float[0]'"});
}

TEST(UlogReader, ReadsInfoValuesByType) {
  UlogWriter w;
  w.Info("char[3] sys_name", "PX4")
      .Info("uint32_t ver_sw_release", Bytes().Put<std::uint32_t>(0x010402ffu).str())
      .Info("int32_t time_ref_utc", Bytes().I32(-3600).str())
      .Info("float some_gain", Bytes().F32(0.1f).str())
      .Info("uint8_t[3] blob", std::string("\x01\xab\x00", 3));
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.info.at("sys_name"), "PX4");
  EXPECT_EQ(s.info.at("ver_sw_release"), "17040127");
  EXPECT_EQ(s.info.at("time_ref_utc"), "-3600");
  EXPECT_EQ(s.info.at("some_gain"), "0.1");
  EXPECT_EQ(s.info.at("blob"), std::string("01ab00"));
}

TEST(UlogReader, JoinsMultiInfoPartsAndSeparatesEntries) {
  UlogWriter w;
  w.MultiInfo(false, "char[6] perf", "first ")
      .MultiInfo(true, "char[4] perf", "half")
      .MultiInfo(false, "char[6] perf", "second")
      .MultiInfo(false, "char[5] topics", "alpha");
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.info.at("perf"), "first half\nsecond");
  EXPECT_EQ(s.info.at("topics"), "alpha");
}

TEST(UlogReader, RefusesAKeyLengthRunningPastTheMessage) {
  UlogWriter w;
  w.Message('I', Bytes().U8(200).Text("char[3] sys_name").str());
  ExpectFormatError([&] { (void)SummaryOf(w.str()); },
                    {"byte 20:", "200 bytes of the key in the 'I' (0x49) message of 17 bytes", "found 16 bytes left"});
}

TEST(UlogReader, ReadsParametersExactlyWithDefaultsFromQ) {
  UlogWriter w;
  w.FlagBits(kDefaultParametersFlag, kNoFlags)
      .ParamFloat("MC_ROLLRATE_P", 0.14f)
      .ParamFloat("MC_PITCHRATE_P", 0.15f)
      .ParamFloat("MC_YAWRATE_P", 0.2f)
      .ParamInt("SYS_AUTOSTART", 4001)
      .DefaultFloat(0x01, "MC_ROLLRATE_P", 0.15f)
      .DefaultFloat(0x01, "MC_PITCHRATE_P", 0.15f)
      .DefaultFloat(0x02, "MC_PITCHRATE_P", 0.3f);  // the configuration's default wins over the system's
  const LogSummary s = SummaryOf(w.str());
  ASSERT_EQ(s.parameters.size(), 4u);
  EXPECT_EQ(s.parameters[0].name, "MC_PITCHRATE_P");  // sorted by name
  const Parameter* roll = FindParameter(s, "MC_ROLLRATE_P");
  ASSERT_NE(roll, nullptr);
  EXPECT_EQ(roll->value, static_cast<double>(0.14f));
  EXPECT_FALSE(roll->is_integer);
  EXPECT_EQ(roll->default_value, static_cast<double>(0.15f));
  EXPECT_EQ(FindParameter(s, "MC_PITCHRATE_P")->default_value, static_cast<double>(0.3f));
  // The log says it has defaults (compat flag DEFAULT_PARAMETERS) and gives none: the default is the value.
  EXPECT_EQ(FindParameter(s, "MC_YAWRATE_P")->default_value, static_cast<double>(0.2f));
  const Parameter* autostart = FindParameter(s, "SYS_AUTOSTART");
  EXPECT_EQ(autostart->value, 4001.0);
  EXPECT_TRUE(autostart->is_integer);
}

TEST(UlogReader, LeavesTheDefaultUnsetWhenTheLogHasNoDefaults) {
  UlogWriter w;
  w.FlagBits(kNoFlags, kNoFlags).ParamFloat("MC_ROLL_P", 6.5f);
  EXPECT_FALSE(SummaryOf(w.str()).parameters.at(0).default_value);
}

TEST(UlogReader, RefusesAParameterOfAnotherType) {
  UlogWriter w;
  w.Message('P', Bytes().U8(12).Text("double GAIN1").Put<double>(1.0).str());
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"int32_t or float", "'double' for 'GAIN1'"});
}

// ---------------------------------------------------------------------------------------------------
// Synthetic files: data section

UlogWriter SimpleFile() {
  UlogWriter w(1, 1'000'000);
  w.FlagBits(kNoFlags, kNoFlags).Format("rate:uint64_t timestamp;float x;").ParamFloat("MC_ROLL_P", 6.5f);
  return w;
}

TEST(UlogReader, GivesParameterChangesAndDropoutsTheLatestTimestamp) {
  UlogWriter w = SimpleFile();
  w.Subscribe(0, 3, "rate")
      .Dropout(15)  // before any data: the header's timestamp
      .Data(3, Bytes().U64(2'000'000).F32(1.0f))
      .ParamFloat("MC_ROLL_P", 7.0f)
      .Data(3, Bytes().U64(3'500'000).F32(2.0f))
      .Dropout(250);
  const LogSummary s = SummaryOf(w.str());
  ASSERT_EQ(s.parameters.size(), 1u);
  EXPECT_EQ(s.parameters[0].value, 6.5);  // the value at the start
  ASSERT_EQ(s.parameter_changes.size(), 1u);
  EXPECT_EQ(s.parameter_changes[0].name, "MC_ROLL_P");
  EXPECT_EQ(s.parameter_changes[0].value, 7.0);
  EXPECT_EQ(s.parameter_changes[0].time_s, Seconds(2'000'000));
  ASSERT_EQ(s.dropouts.size(), 2u);
  EXPECT_EQ(s.dropouts[0].time_s, Seconds(1'000'000));
  EXPECT_DOUBLE_EQ(s.dropouts[0].duration_s, 0.015);
  EXPECT_EQ(s.dropouts[1].time_s, Seconds(3'500'000));
  EXPECT_DOUBLE_EQ(s.dropouts[1].duration_s, 0.25);
  EXPECT_EQ(s.end_time_s, Seconds(3'500'000));
}

TEST(UlogReader, ReadsLoggedAndTaggedStrings) {
  UlogWriter w = SimpleFile();
  w.Logged('4', 1'500'000, "[commander] low battery")
      .Tagged('6', 9, 1'600'000, "payload ready")
      .Logged('x', 1'700'000, "odd level")
      .Sync();
  const LogSummary s = SummaryOf(w.str());
  ASSERT_EQ(s.messages.size(), 3u);
  EXPECT_EQ(s.messages[0].level, 4);
  EXPECT_FALSE(s.messages[0].tag);
  EXPECT_EQ(s.messages[0].time_s, Seconds(1'500'000));
  EXPECT_EQ(s.messages[0].text, "[commander] low battery");
  EXPECT_EQ(s.messages[1].level, 6);
  EXPECT_EQ(s.messages[1].tag, 9);
  EXPECT_EQ(s.messages[1].text, "payload ready");
  EXPECT_EQ(s.messages[2].level, -1);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(UlogReader, KeepsInstancesApartAndReadsTheOneAsked) {
  UlogWriter w = SimpleFile();
  w.Subscribe(1, 0, "rate").Subscribe(0, 1, "rate");
  for (int i = 0; i < 5; ++i) {
    w.Data(0, Bytes().U64(2'000'000 + i).F32(10.0f + static_cast<float>(i)));
    w.Data(1, Bytes().U64(2'000'100 + i).F32(-1.0f));
  }
  const LogSummary s = SummaryOf(w.str());
  ASSERT_EQ(s.topics.size(), 2u);
  EXPECT_EQ(s.topics[0].instance, 0);  // sorted by name, then instance
  EXPECT_EQ(s.topics[0].first_time_s, Seconds(2'000'100));
  EXPECT_EQ(s.topics[1].instance, 1);
  EXPECT_EQ(s.topics[1].last_time_s, Seconds(2'000'004));
  const Topic one = TopicOf(w.str(), "rate", 1);
  EXPECT_EQ(*one.Column("x"), (std::vector<double>{10, 11, 12, 13, 14}));
  EXPECT_EQ(one.info.rows, 5);
}

TEST(UlogReader, NamesTheTopicsThatExistWhenTheTopicIsAbsent) {
  UlogWriter w = SimpleFile();
  w.Subscribe(0, 0, "rate").Subscribe(2, 1, "rate");
  const std::string what =
      ExpectFormatError([&] { (void)TopicOf(w.str(), "rate", 1); }, {"expected topic 'rate' instance 1", "'rate' (0, 2)"});
  ExpectFormatError([&] { (void)TopicOf(w.str(), "sensor_gyro", 0); }, {"'sensor_gyro'", "'rate' (0, 2)"});
  const Topic empty = TopicOf(w.str(), "rate", 2);  // subscribed, no rows: an empty topic
  EXPECT_EQ(empty.info.fields, (std::vector<std::string>{"timestamp", "x"}));
  EXPECT_EQ(empty.columns.size(), 2u);
  EXPECT_TRUE(empty.time_s.empty());
}

TEST(UlogReader, SkipsUnknownMessageTypesByTheirLength) {
  UlogWriter w = SimpleFile();
  w.Subscribe(0, 0, "rate")
      .Data(0, Bytes().U64(2'000'000).F32(1.0f))
      .Message('X', "future message type, 'D' inside: D\x01\x00")
      .Message('X', "again")
      .Message('\x07', std::string(300, 'D'))
      .Data(0, Bytes().U64(2'100'000).F32(2.0f));
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.topics.at(0).rows, 2);
  ASSERT_EQ(s.warnings.size(), 2u);  // one per unknown type
  EXPECT_NE(s.warnings[0].find("found '\\x07' (0x07) (1 such messages skipped by their length)"), std::string::npos)
      << s.warnings[0];
  EXPECT_NE(s.warnings[1].find("found 'X' (0x58) (2 such messages skipped"), std::string::npos) << s.warnings[1];
}

TEST(UlogReader, SkipsDataOfAnUnsubscribedIdWithOneWarningAsPyulogDoes) {
  UlogWriter w = SimpleFile();
  w.Subscribe(0, 0, "rate").Data(0, Bytes().U64(2'000'000).F32(1.0f));
  const std::size_t first_stray = w.size();
  w.Data(9, Bytes().U64(2'000'000).F32(1.0f))
      .Data(9, Bytes().U64(2'000'000).F32(1.0f))
      .Data(0, Bytes().U64(2'100'000).F32(2.0f))
      .Unsubscribe(0)
      .Data(0, Bytes().U64(2'200'000).F32(3.0f));
  const LogSummary s = SummaryOf(w.str());
  EXPECT_EQ(s.topics.at(0).rows, 2);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[1], "test.ulg: byte " + std::to_string(first_stray) +
                               ": expected a data message for a subscribed msg_id, found msg_id 9 (2 such "
                               "messages skipped)");
  EXPECT_NE(s.warnings[0].find("found msg_id 0 (1 such"), std::string::npos);
}

TEST(UlogReader, RefusesAnUnknownIncompatibleFlag) {
  UlogWriter bit1;
  bit1.FlagBits(kNoFlags, {0x03, 0, 0, 0, 0, 0, 0, 0});
  ExpectFormatError([&] { (void)SummaryOf(bit1.str()); },
                    {"byte 27:", "no incompatible flag other than DATA_APPENDED", "incompat_flags 0300000000000000"});
  UlogWriter later_byte;
  later_byte.FlagBits(kNoFlags, {0, 0, 0, 0x80, 0, 0, 0, 0});
  ExpectFormatError([&] { (void)SummaryOf(later_byte.str()); }, {"incompat_flags 0000008000000000"});
}

TEST(UlogReader, IgnoresUnknownCompatibleFlagsAndExtraFlagBitsBytes) {
  UlogWriter w;
  Bytes b;
  b.U8(0xfe);
  for (int i = 0; i < 15; ++i) b.U8(0);
  for (int i = 0; i < 3; ++i) b.U64(0);
  b.Text("future fields");
  w.Message('B', b.str());
  EXPECT_TRUE(SummaryOf(w.str()).warnings.empty());
}

TEST(UlogReader, RefusesAShortFlagBitsMessage) {
  UlogWriter w;
  w.Message('B', std::string(20, '\0'));
  ExpectFormatError([&] { (void)SummaryOf(w.str()); }, {"8 bytes of appended_offsets", "found 4 bytes left"});
}

// "appended_offsets": the main data stops at the offset (a message running over it is dropped) and the
// appended messages are read as part of the data section.
TEST(UlogReader, ReadsDataAppendedAfterACutMessage) {
  // The flag bits message comes first, so the offsets can be patched once the layout is known.
  auto build = [](std::uint64_t appended_at) {
    UlogWriter w;
    w.FlagBits(kNoFlags, kDataAppended, {appended_at, 0, 0})
        .Format("rate:uint64_t timestamp;float x;")
        .Subscribe(0, 0, "rate")
        .Data(0, Bytes().U64(2'000'000).F32(1.0f))
        .Data(0, Bytes().U64(2'100'000).F32(2.0f));
    return w;
  };
  const std::size_t cut_message_at = build(0).size();
  UlogWriter probe = build(0);
  probe.Data(0, Bytes().U64(2'200'000).F32(3.0f));
  const std::string cut_message = probe.str().substr(cut_message_at, 9);  // 9 of its 17 bytes
  const std::uint64_t appended_at = cut_message_at + cut_message.size();

  UlogWriter w = build(appended_at);
  w.Raw(cut_message)  // the log stopped here, mid-message; then a crash dump was appended
      .Logged('2', 2'150'000, "hardfault")
      .Data(0, Bytes().U64(2'300'000).F32(4.0f));
  const LogSummary s = SummaryOf(w.str());
  EXPECT_FALSE(s.truncated_at_byte);
  ASSERT_EQ(s.messages.size(), 1u);
  EXPECT_EQ(s.messages[0].text, "hardfault");
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], "test.ulg: byte " + std::to_string(cut_message_at) +
                               ": the message of 17 bytes here is cut by the data appended at byte " +
                               std::to_string(appended_at) + " (dropped; reading goes on there)");
  const Topic topic = TopicOf(w.str(), "rate");
  EXPECT_EQ(*topic.Column("x"), (std::vector<double>{1.0, 2.0, 4.0}));
  EXPECT_EQ(s.end_time_s, Seconds(2'300'000));
}

TEST(UlogReader, RefusesAppendedOffsetsInsideTheFlagBitsOrOutOfOrder) {
  UlogWriter inside;
  inside.FlagBits(kNoFlags, kDataAppended, {30, 0, 0});
  ExpectFormatError([&] { (void)SummaryOf(inside.str()); }, {"appended_offsets increasing", "found 30"});
  UlogWriter backwards;
  backwards.FlagBits(kNoFlags, kDataAppended, {500, 400, 0});
  ExpectFormatError([&] { (void)SummaryOf(backwards.str()); }, {"found 400"});
}

TEST(UlogReader, ReadsEveryCompleteMessageOfACutSyntheticFile) {
  UlogWriter w = SimpleFile();
  w.Subscribe(0, 0, "rate");
  for (int i = 0; i < 3; ++i) w.Data(0, Bytes().U64(2'000'000 + i).F32(1.0f));
  const std::size_t last_start = w.size();
  w.Data(0, Bytes().U64(3'000'000).F32(1.0f));
  for (std::size_t cut = last_start + 1; cut < w.size(); ++cut) {
    const LogSummary s = SummaryOf(w.str().substr(0, cut));
    EXPECT_EQ(s.topics.at(0).rows, 3) << cut;
    EXPECT_EQ(s.truncated_at_byte, last_start) << cut;
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_EQ(s.warnings[0].rfind("test.ulg: byte " + std::to_string(last_start) + ": expected a ", 0), 0u);
  }
  for (std::size_t cut = 1; cut < 16; ++cut) {  // inside the header
    const LogSummary s = SummaryOf(w.str().substr(0, cut));
    EXPECT_EQ(s.truncated_at_byte, 0u);
    EXPECT_NE(s.warnings.at(0).find("the 16-byte file header, found only " + std::to_string(cut) + " bytes"),
              std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------------
// Input the way a pipe gives it: a few bytes at a time

class TrickleBuffer : public std::streambuf {
 public:
  explicit TrickleBuffer(std::string bytes) : bytes_(std::move(bytes)) {}

 protected:
  int_type underflow() override {
    if (position_ >= bytes_.size()) return traits_type::eof();
    const std::size_t step = std::min<std::size_t>(1 + (position_ * 7919) % 13, bytes_.size() - position_);
    char* begin = bytes_.data() + position_;
    setg(begin, begin, begin + step);
    position_ += step;
    return traits_type::to_int_type(*begin);
  }

 private:
  std::string bytes_;
  std::size_t position_ = 0;
};

// ---------------------------------------------------------------------------------------------------
// PX4's files against pyulog's figures

std::string ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct ReferenceTopic {
  std::string name;
  int multi_id = 0;
  std::int64_t rows = 0;
  std::uint64_t first_us = 0, last_us = 0;
  std::size_t fields = 0;
};

/// A *_reference.csv: "key,value" lines, "param,NAME,VALUE" and "topic,name,multi_id,rows,first,last,fields".
struct Reference {
  std::map<std::string, std::string> figures;
  std::vector<std::pair<std::string, double>> parameters;
  std::vector<ReferenceTopic> topics;
};

Reference ReadReference(const std::filesystem::path& path) {
  Reference reference;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (cells[0] == "param") {
      reference.parameters.emplace_back(cells.at(1), std::stod(cells.at(2)));
    } else if (cells[0] == "topic") {
      reference.topics.push_back({cells.at(1), std::stoi(cells.at(2)), std::stoll(cells.at(3)),
                                  std::stoull(cells.at(4)), std::stoull(cells.at(5)), std::stoul(cells.at(6))});
    } else {
      reference.figures[cells.at(0)] = cells.at(1);
    }
  }
  return reference;
}

/// pyulog's field count is ours (padding is not a field here) less `timestamp`, plus the padding
/// elements pyulog keeps: it drops only the padding at the end of a message, so a middle one
/// (`_padding0[0]`..) and those of nested types (`esc[3]._padding0[4]`) stay in its count.
std::size_t PaddingPyulogCounts(std::string_view file, std::string_view topic) {
  static const std::map<std::pair<std::string_view, std::string_view>, std::size_t> kPadding = {
      {{"sample_px4_events", "esc_status"}, 2 + 8 * 5},  // uint8_t[2] _padding0; esc_report[8] of uint8_t[5]
      {{"sample_px4_events", "position_setpoint_triplet"}, 21},
      {{"sample_logging_tagged_and_default_params", "position_setpoint_triplet"}, 18},
  };
  const auto it = kPadding.find({file, topic});
  return it == kPadding.end() ? 0 : it->second;
}

class UlogReferenceFile : public testing::TestWithParam<std::string> {
 protected:
  std::filesystem::path LogPath() const { return test::SharedPath("data/ulog/" + GetParam() + ".ulg"); }
  std::filesystem::path ReferencePath() const {
    return test::SharedPath("data/ulog/" + GetParam() + "_reference.csv");
  }
};

TEST_P(UlogReferenceFile, DecodesToPyulogsFigures) {
  QUADTUNE_REQUIRE_SHARED_FILE(LogPath());
  QUADTUNE_REQUIRE_SHARED_FILE(ReferencePath());
  const Reference reference = ReadReference(ReferencePath());
  std::ifstream in(LogPath(), std::ios::binary);
  const LogSummary s = ReadUlogSummary(in, LogPath().string());

  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_FALSE(s.truncated_at_byte);
  EXPECT_EQ(s.start_time_s, Seconds(std::stoull(reference.figures.at("start_timestamp_us"))));
  EXPECT_EQ(s.end_time_s, Seconds(std::stoull(reference.figures.at("last_timestamp_us"))));
  EXPECT_EQ(s.parameters.size(), std::stoul(reference.figures.at("parameters")));
  for (const auto& [name, value] : reference.parameters) {
    const Parameter* parameter = FindParameter(s, name);
    ASSERT_NE(parameter, nullptr) << name;
    const float as_logged = static_cast<float>(parameter->value);
    EXPECT_EQ(static_cast<double>(as_logged), parameter->value) << name << " is not a widened float32";
    EXPECT_EQ(std::bit_cast<std::uint32_t>(as_logged), std::bit_cast<std::uint32_t>(static_cast<float>(value)))
        << name;
  }
  EXPECT_EQ(s.parameter_changes.size(), std::stoul(reference.figures.at("changed_parameters")));
  EXPECT_EQ(s.dropouts.size(), std::stoul(reference.figures.at("dropouts")));
  // pyulog's logged_messages are the 'L' ones; its tagged 'C' strings are kept apart.
  const auto untagged = std::count_if(s.messages.begin(), s.messages.end(), [](const auto& m) { return !m.tag; });
  EXPECT_EQ(static_cast<std::size_t>(untagged), std::stoul(reference.figures.at("logged_messages")));

  std::set<std::pair<std::string, int>> listed;
  for (const ReferenceTopic& expected : reference.topics) {
    listed.insert({expected.name, expected.multi_id});
    const TopicInfo* topic = FindTopic(s, expected.name, expected.multi_id);
    ASSERT_NE(topic, nullptr) << expected.name << " " << expected.multi_id;
    EXPECT_EQ(topic->rows, expected.rows) << expected.name;
    EXPECT_EQ(topic->first_time_s, Seconds(expected.first_us)) << expected.name;  // first row's timestamp
    EXPECT_EQ(topic->last_time_s, Seconds(expected.last_us)) << expected.name;    // last row's
    ASSERT_FALSE(topic->fields.empty());
    EXPECT_EQ(topic->fields[0], "timestamp");
    EXPECT_EQ(topic->fields.size() - 1 + PaddingPyulogCounts(GetParam(), expected.name), expected.fields)
        << expected.name;
  }
  for (const TopicInfo& topic : s.topics) {  // pyulog lists only topics with data
    if (!listed.contains({topic.name, topic.instance})) {
      EXPECT_EQ(topic.rows, 0) << topic.name;
    }
  }
  EXPECT_TRUE(std::is_sorted(s.topics.begin(), s.topics.end(), [](const TopicInfo& a, const TopicInfo& b) {
    return std::tie(a.name, a.instance) < std::tie(b.name, b.instance);
  }));
}

TEST_P(UlogReferenceFile, ReadsEachTopicWithTheSummarysRowsAndMonotoneTime) {
  QUADTUNE_REQUIRE_SHARED_FILE(LogPath());
  const std::string bytes = ReadFileBytes(LogPath());
  const LogSummary s = SummaryOf(bytes);
  for (const TopicInfo& info : s.topics) {
    const Topic topic = TopicOf(bytes, info.name, info.instance);
    EXPECT_EQ(topic.info.rows, info.rows) << info.name;
    EXPECT_EQ(topic.info.fields, info.fields) << info.name;
    ASSERT_EQ(topic.columns.size(), info.fields.size());
    for (const auto& column : topic.columns) ASSERT_EQ(column.size(), static_cast<std::size_t>(info.rows));
    ASSERT_EQ(topic.time_s.size(), static_cast<std::size_t>(info.rows));
    for (std::size_t row = 0; row < topic.time_s.size(); ++row) {
      EXPECT_EQ(topic.time_s[row], topic.columns[0][row] / 1e6) << info.name << " row " << row;
    }
    EXPECT_TRUE(std::is_sorted(topic.time_s.begin(), topic.time_s.end())) << info.name;  // spec: monotonic
  }
}

INSTANTIATE_TEST_SUITE_P(Px4Files, UlogReferenceFile,
                         testing::Values("sample", "sample_px4_events", "sample_logging_tagged_and_default_params"));

TEST(UlogReader, ReadsEscTelemetryOfSamplePx4EventsPerMotor) {
  const auto path = test::SharedPath("data/ulog/sample_px4_events.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  std::ifstream in(path, std::ios::binary);
  const Topic esc = ReadUlogTopic(in, path.string(), "esc_status", 0);
  ASSERT_EQ(esc.info.rows, 126);
  EXPECT_EQ(esc.info.fields.size(), 6u + 8u * 12u);
  for (int slot = 0; slot < 4; ++slot) {  // actuator_function 101 = Motor1 (ECOSYSTEM.md 4.4)
    const auto* function = esc.Column("esc[" + std::to_string(slot) + "].actuator_function");
    ASSERT_NE(function, nullptr);
    EXPECT_EQ(function->front(), 101 + slot);
    ASSERT_NE(esc.Column("esc[" + std::to_string(slot) + "].esc_rpm"), nullptr);
  }
  EXPECT_EQ(esc.Column("esc_count")->front(), 6);
  EXPECT_EQ(esc.Column("esc[0]._padding0[0]"), nullptr);
}

TEST(UlogReader, ReadsTheSameFromAStringStreamAndFromAPipeLikeTrickle) {
  const auto path = test::SharedPath("data/ulog/sample_logging_tagged_and_default_params.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::string bytes = ReadFileBytes(path);
  std::ifstream file(path, std::ios::binary);
  const LogSummary from_file = ReadUlogSummary(file, "-");
  TrickleBuffer trickle(bytes);
  std::istream pipe(&trickle);
  const LogSummary from_pipe = ReadUlogSummary(pipe, "-");
  std::istringstream string_stream(bytes);
  const LogSummary from_string = ReadUlogSummary(string_stream, "-");
  for (const LogSummary* other : {&from_pipe, &from_string}) {
    ASSERT_EQ(other->topics.size(), from_file.topics.size());
    for (std::size_t t = 0; t < from_file.topics.size(); ++t) {
      EXPECT_EQ(other->topics[t].rows, from_file.topics[t].rows);
      EXPECT_EQ(other->topics[t].last_time_s, from_file.topics[t].last_time_s);
    }
    EXPECT_EQ(other->parameters.size(), from_file.parameters.size());
    EXPECT_EQ(other->info, from_file.info);
    EXPECT_EQ(other->messages.size(), from_file.messages.size());
  }
  TrickleBuffer trickle_again(bytes);
  std::istream pipe_again(&trickle_again);
  const Topic gyro = ReadUlogTopic(pipe_again, "-", "sensor_combined", 0);
  EXPECT_EQ(gyro.info.rows, 2028);
}

// ---------------------------------------------------------------------------------------------------
// PX4's files cut and damaged

/// Where each message of an intact file starts, by its headers (msg_size) alone.
std::set<std::uint64_t> MessageStarts(const std::string& bytes) {
  std::set<std::uint64_t> starts;
  std::uint64_t offset = 16;
  while (offset + 3 <= bytes.size()) {
    starts.insert(offset);
    std::uint16_t size = 0;
    std::memcpy(&size, bytes.data() + offset, 2);
    offset += 3 + size;
  }
  starts.insert(offset);
  return starts;
}

std::vector<std::size_t> CutOffsets(const std::string& bytes, const std::set<std::uint64_t>& starts) {
  std::vector<std::size_t> cuts;
  for (std::size_t cut = 1; cut <= 80; ++cut) cuts.push_back(cut);  // header, flag bits, first formats
  const std::uint64_t data_start = *std::next(starts.begin(), 1200);  // well into the definitions
  for (int i = 1; i < 40; ++i) cuts.push_back(static_cast<std::size_t>(data_start * i / 40));
  for (int i = 0; i < 200; ++i) cuts.push_back(data_start + (bytes.size() - data_start) * i / 200 + i % 7);
  cuts.push_back(bytes.size() - 1);
  std::sort(cuts.begin(), cuts.end());
  return cuts;
}

TEST(UlogReader, ReadsEveryCompleteMessageOfSamplePx4EventsCutAnywhere) {
  const auto path = test::SharedPath("data/ulog/sample_px4_events.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::string bytes = ReadFileBytes(path);
  const std::set<std::uint64_t> starts = MessageStarts(bytes);
  ASSERT_EQ(*starts.rbegin(), bytes.size());  // the walk ends exactly at the end of the intact file
  const LogSummary full = SummaryOf(bytes);

  std::map<std::pair<std::string, int>, std::int64_t> previous_rows;
  std::size_t previous_parameters = 0, previous_messages = 0;
  for (const std::size_t cut : CutOffsets(bytes, starts)) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    const std::string part = bytes.substr(0, cut);
    LogSummary s;
    ASSERT_NO_THROW(s = SummaryOf(part));
    const std::uint64_t last_complete = cut < 16 ? 0 : *std::prev(starts.upper_bound(cut));
    if (cut >= 16 && starts.contains(cut)) {
      EXPECT_FALSE(s.truncated_at_byte);
    } else {
      ASSERT_TRUE(s.truncated_at_byte);
      EXPECT_EQ(*s.truncated_at_byte, last_complete);
      ASSERT_FALSE(s.warnings.empty());
      EXPECT_EQ(s.warnings.back().rfind("test.ulg: byte " + std::to_string(last_complete) + ": expected ", 0), 0u)
          << s.warnings.back();
    }
    for (const TopicInfo& topic : s.topics) {
      auto& rows = previous_rows[{topic.name, topic.instance}];
      EXPECT_GE(topic.rows, rows) << topic.name;
      EXPECT_LE(topic.rows, FindTopic(full, topic.name, topic.instance)->rows) << topic.name;
      rows = topic.rows;
    }
    EXPECT_GE(s.parameters.size(), previous_parameters);
    EXPECT_GE(s.messages.size(), previous_messages);
    previous_parameters = s.parameters.size();
    previous_messages = s.messages.size();
  }
}

TEST(UlogReader, ReadsATopicOfACutFileAsFarAsTheSummaryDoes) {
  const auto path = test::SharedPath("data/ulog/sample.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::string bytes = ReadFileBytes(path);
  for (int i = 0; i <= 20; ++i) {
    const std::string part = bytes.substr(0, 5000 + (bytes.size() - 5000) * i / 21 + i);
    SCOPED_TRACE("cut at byte " + std::to_string(part.size()));
    const LogSummary s = SummaryOf(part);
    const TopicInfo* info = FindTopic(s, "sensor_combined", 0);
    if (info == nullptr) {
      ExpectFormatError([&] { (void)TopicOf(part, "sensor_combined"); }, {"expected topic 'sensor_combined'"});
      continue;
    }
    const Topic topic = TopicOf(part, "sensor_combined");
    EXPECT_EQ(topic.info.rows, info->rows);
    EXPECT_EQ(topic.time_s.size(), static_cast<std::size_t>(info->rows));
  }
}

TEST(UlogReader, NeverCrashesOnFlippedBytes) {
  const auto path = test::SharedPath("data/ulog/sample_logging_tagged_and_default_params.ulg");
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const std::string bytes = ReadFileBytes(path);
  std::mt19937 random(20240611);
  std::uniform_int_distribution<std::size_t> position(0, bytes.size() - 1);
  std::uniform_int_distribution<int> value(1, 255);
  int errors = 0, reads = 0;
  for (int trial = 0; trial < 150; ++trial) {
    std::string damaged = bytes;
    // Early trials hit the header and definitions, where a flip matters most.
    const std::size_t flips = 1 + trial % 4;
    for (std::size_t k = 0; k < flips; ++k) {
      const std::size_t at = trial < 50 ? position(random) % 60000 : position(random);
      damaged[at] = static_cast<char>(damaged[at] ^ value(random));
    }
    try {
      const LogSummary s = SummaryOf(damaged);
      ++reads;
      if (!s.topics.empty()) (void)TopicOf(damaged, s.topics.back().name, s.topics.back().instance);
    } catch (const LogFormatError& error) {
      ++errors;
      const std::string what = error.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_EQ(what.rfind("test.ulg: byte ", 0), 0u) << what;
    }
  }
  EXPECT_EQ(errors + reads, 150);
  EXPECT_GT(reads, 0);  // most flips land in data values, which any reader must accept
}

}  // namespace
}  // namespace quadtune::logs
