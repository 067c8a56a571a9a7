// io/logs/dataflash: the ArduPilot DataFlash reader against a real ArduCopter log and its independent
// decode (../shared/data/dataflash/backend_log_80k_reference.csv), and against logs written here by a
// tiny DataFlash writer (one per format character, FMTU units and multipliers, instances, parameter
// changes, garbage, unknown types, hostile FMTs, cut files).
#include "io/logs/dataflash.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "tests/test_data.hpp"

namespace quadtune::logs {
namespace {

// ---------------------------------------------------------------------------------------------------
// A DataFlash writer: FMT messages and messages of the types they define (LogStructure.h layouts).

struct Value {
  std::variant<std::int64_t, double, std::string, std::vector<std::int16_t>> v;
  Value(int x) : v(std::int64_t{x}) {}
  Value(std::int64_t x) : v(x) {}
  Value(std::uint64_t x) : v(static_cast<std::int64_t>(x)) {}
  Value(double x) : v(x) {}
  Value(const char* x) : v(std::string(x)) {}
  Value(std::string x) : v(std::move(x)) {}
  Value(std::vector<std::int16_t> x) : v(std::move(x)) {}
};

std::size_t CharSize(char c) {
  switch (c) {
    case 'b': case 'B': case 'M': return 1;
    case 'h': case 'H': case 'c': case 'C': case 'g': return 2;
    case 'i': case 'I': case 'e': case 'E': case 'L': case 'f': case 'n': return 4;
    case 'q': case 'Q': case 'd': return 8;
    case 'N': return 16;
    case 'Z': return 64;
    case 'a': return 64;
    default: return 0;
  }
}

std::size_t FormatLength(std::string_view format) {
  std::size_t n = 3;
  for (const char c : format) n += CharSize(c);
  return n;
}

class DataflashWriter {
 public:
  static constexpr std::uint8_t kFmtu = 118, kUnit = 119, kMult = 120, kParm = 32, kMsg = 59;

  /// FMT (describing itself) first, as ArduPilot writes it, then FMTU, UNIT, MULT, PARM and MSG.
  static DataflashWriter WithHeader() {
    DataflashWriter w;
    w.Fmt(128, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns");
    w.Fmt(kFmtu, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds");
    w.Fmt(kUnit, "UNIT", "QbZ", "TimeUS,Id,Label");
    w.Fmt(kMult, "MULT", "Qbd", "TimeUS,Id,Mult");
    w.Fmt(kParm, "PARM", "QNff", "TimeUS,Name,Value,Default");
    w.Fmt(kMsg, "MSG", "QZ", "TimeUS,Message");
    return w;
  }

  /// A FMT message; `length` other than the format's for hostile ones.
  DataflashWriter& Fmt(std::uint8_t type, std::string_view name, std::string_view format, std::string_view labels,
                       int length = -1) {
    formats_[type] = std::string(format);
    Header(128);
    Put<std::uint8_t>(type);
    Put<std::uint8_t>(static_cast<std::uint8_t>(length >= 0 ? length : static_cast<int>(FormatLength(format))));
    Text(name, 4);
    Text(format, 16);
    Text(labels, 64);
    return *this;
  }

  DataflashWriter& Fmtu(std::uint64_t time_us, std::uint8_t type, std::string_view unit_ids, std::string_view mult_ids) {
    return Message(kFmtu, {time_us, int{type}, std::string(unit_ids), std::string(mult_ids)});
  }
  DataflashWriter& Unit(char id, std::string_view label) { return Message(kUnit, {0, int{id}, std::string(label)}); }
  DataflashWriter& Mult(char id, double multiplier) { return Message(kMult, {0, int{id}, multiplier}); }
  DataflashWriter& Parm(std::uint64_t time_us, std::string_view name, float value, float default_value) {
    return Message(kParm, {time_us, std::string(name), double{value}, double{default_value}});
  }

  /// A message of a type defined before, its values in column order.
  DataflashWriter& Message(std::uint8_t type, std::vector<Value> values) {
    const std::string& format = formats_.at(type);
    EXPECT_EQ(values.size(), format.size()) << "message of type " << int{type};
    Header(type);
    for (std::size_t i = 0; i < format.size() && i < values.size(); ++i) Encode(format[i], values[i]);
    return *this;
  }

  DataflashWriter& Raw(std::string_view bytes) {
    bytes_ += bytes;
    return *this;
  }

  const std::string& bytes() const { return bytes_; }
  std::size_t size() const { return bytes_.size(); }

 private:
  template <class T>
  void Put(T v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    bytes_.append(b, sizeof v);
  }
  void Header(std::uint8_t type) {
    bytes_ += '\xA3';
    bytes_ += '\x95';
    bytes_ += static_cast<char>(type);
  }
  void Text(std::string_view s, std::size_t n) {
    std::string t(s.substr(0, n));
    t.resize(n, '\0');
    bytes_ += t;
  }
  static std::int64_t Int(const Value& v) { return std::get<std::int64_t>(v.v); }
  static double Real(const Value& v) {
    return std::holds_alternative<double>(v.v) ? std::get<double>(v.v) : static_cast<double>(std::get<std::int64_t>(v.v));
  }
  void Encode(char c, const Value& v) {
    switch (c) {
      case 'b': Put(static_cast<std::int8_t>(Int(v))); break;
      case 'B': case 'M': Put(static_cast<std::uint8_t>(Int(v))); break;
      case 'h': case 'c': Put(static_cast<std::int16_t>(Int(v))); break;
      case 'H': case 'C': case 'g': Put(static_cast<std::uint16_t>(Int(v))); break;
      case 'i': case 'e': case 'L': Put(static_cast<std::int32_t>(Int(v))); break;
      case 'I': case 'E': Put(static_cast<std::uint32_t>(Int(v))); break;
      case 'q': Put(static_cast<std::int64_t>(Int(v))); break;
      case 'Q': Put(static_cast<std::uint64_t>(Int(v))); break;
      case 'f': Put(static_cast<float>(Real(v))); break;
      case 'd': Put(Real(v)); break;
      case 'n': Text(std::get<std::string>(v.v), 4); break;
      case 'N': Text(std::get<std::string>(v.v), 16); break;
      case 'Z': Text(std::get<std::string>(v.v), 64); break;
      case 'a': {
        std::vector<std::int16_t> a = std::get<std::vector<std::int16_t>>(v.v);
        a.resize(32, 0);
        for (const std::int16_t x : a) Put(x);
        break;
      }
      default: ADD_FAILURE() << "writer: unknown format character " << c;
    }
  }

  std::string bytes_;
  std::map<std::uint8_t, std::string> formats_;
};

LogSummary Summary(const std::string& bytes, const ReadLimits& limits = {}) {
  std::istringstream in(bytes);
  return ReadDataflashSummary(in, "test.bin", limits);
}

Topic ReadTopic(const std::string& bytes, std::string_view topic, int instance = 0) {
  std::istringstream in(bytes);
  return ReadDataflashTopic(in, "test.bin", topic, instance);
}

std::string ErrorOf(const std::string& bytes) {
  try {
    Summary(bytes);
  } catch (const LogFormatError& e) {
    return e.what();
  }
  return "no error";
}

const TopicInfo* FindTopic(const LogSummary& s, std::string_view name, int instance = 0) {
  for (const TopicInfo& t : s.topics) {
    if (t.name == name && t.instance == instance) return &t;
  }
  return nullptr;
}

std::int64_t RowsOfType(const LogSummary& s, std::string_view name) {
  std::int64_t rows = 0;
  for (const TopicInfo& t : s.topics) rows += t.name == name ? t.rows : 0;
  return rows;
}

std::string UnitOf(const TopicInfo& t, std::string_view field) {
  const auto it = std::find(t.fields.begin(), t.fields.end(), field);
  return it == t.fields.end() ? "<no field>" : t.units[static_cast<std::size_t>(it - t.fields.begin())];
}

// ---------------------------------------------------------------------------------------------------
// The real log

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::filesystem::path RealLog() { return test::SharedPath("data/dataflash/backend_log_80k.bin"); }
std::filesystem::path RealReference() { return test::SharedPath("data/dataflash/backend_log_80k_reference.csv"); }

struct Reference {
  std::int64_t formats = -1, parameters = -1;
  std::map<std::string, std::int64_t> message_counts;
  std::vector<std::pair<std::string, std::string>> parameter_values;  // as printed: float32 in full
  int rows = 0;
};

Reference ReadReference(const std::filesystem::path& path) {
  Reference r;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    ++r.rows;
    if (cells[0] == "formats") r.formats = std::stoll(cells.at(1));
    else if (cells[0] == "parameters") r.parameters = std::stoll(cells.at(1));
    else if (cells[0] == "message") r.message_counts[cells.at(1)] = std::stoll(cells.at(2));
    else if (cells[0] == "param") r.parameter_values.emplace_back(cells.at(1), cells.at(2));
    else ADD_FAILURE() << "unknown reference row: " << line;
  }
  return r;
}

TEST(DataflashReader, RecognisesTheRealLogByItsFirstBytes) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const std::string bytes = ReadFile(RealLog());
  EXPECT_TRUE(LooksLikeDataflash(std::string_view(bytes).substr(0, 64)));
  EXPECT_TRUE(LooksLikeDataflash(std::string_view(bytes).substr(0, 3)));
  EXPECT_FALSE(LooksLikeDataflash("ULog\x01\x12\x35"));
  EXPECT_FALSE(LooksLikeDataflash(std::string_view("\xA3\x95", 2)));
  EXPECT_FALSE(LooksLikeDataflash(std::string_view("\xA3\x95\x80\x81", 4)));  // FMT not describing FMT
}

TEST(DataflashReader, GivesEveryRowOfTheIndependentDecodeOfTheRealLog) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  QUADTUNE_REQUIRE_SHARED_FILE(RealReference());
  const Reference ref = ReadReference(RealReference());
  ASSERT_GT(ref.rows, 60);
  const LogSummary s = Summary(ReadFile(RealLog()));
  EXPECT_EQ(s.format, "dataflash");

  EXPECT_EQ(RowsOfType(s, "FMT"), ref.formats);
  std::map<std::string, std::int64_t> counts;
  for (const TopicInfo& t : s.topics) counts[t.name] += t.rows;
  EXPECT_EQ(counts, ref.message_counts);  // the same types, each with the same count

  EXPECT_EQ(static_cast<std::int64_t>(s.parameters.size()), ref.parameters);
  ASSERT_FALSE(ref.parameter_values.empty());
  for (const auto& [name, text] : ref.parameter_values) {
    const auto it = std::find_if(s.parameters.begin(), s.parameters.end(), [&](const Parameter& p) { return p.name == name; });
    ASSERT_NE(it, s.parameters.end()) << name;
    const float expected = static_cast<float>(std::stod(text));
    const auto got = static_cast<float>(it->value);
    EXPECT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << name << ": " << it->value << " vs " << text;
    EXPECT_EQ(it->value, std::stod(text)) << name;  // float32 widened exactly
  }
}

TEST(DataflashReader, ReadsTheRollRateGainAndItsDefaultFromTheRealLog) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const LogSummary s = Summary(ReadFile(RealLog()));
  const auto it = std::find_if(s.parameters.begin(), s.parameters.end(), [](const Parameter& p) { return p.name == "ATC_RAT_RLL_P"; });
  ASSERT_NE(it, s.parameters.end());
  EXPECT_EQ(it->value, static_cast<double>(0.121f));
  ASSERT_TRUE(it->default_value.has_value());
  EXPECT_FALSE(it->is_integer);
  EXPECT_TRUE(std::is_sorted(s.parameters.begin(), s.parameters.end(),
                             [](const Parameter& a, const Parameter& b) { return a.name < b.name; }));
  // A 16-character name fills char[16] with no NUL.
  EXPECT_TRUE(std::any_of(s.parameters.begin(), s.parameters.end(), [](const Parameter& p) { return p.name == "ATC_RAT_RLL_IMAX"; }));
  EXPECT_TRUE(s.parameter_changes.empty());
}

TEST(DataflashReader, AppliesFmtuUnitsAndInstancesOfTheRealLog) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const std::string bytes = ReadFile(RealLog());
  const LogSummary s = Summary(bytes);
  const TopicInfo* imu0 = FindTopic(s, "IMU", 0);
  const TopicInfo* imu1 = FindTopic(s, "IMU", 1);
  ASSERT_NE(imu0, nullptr);
  ASSERT_NE(imu1, nullptr);
  EXPECT_EQ(imu0->rows, 10);  // IMU's FMTU comes after its first rows; they still split by `I`
  EXPECT_EQ(imu1->rows, 10);
  EXPECT_EQ(UnitOf(*imu0, "GyrX"), "rad/s");
  EXPECT_EQ(UnitOf(*imu0, "AccZ"), "m/s/s");
  EXPECT_EQ(UnitOf(*imu0, "T"), "degC");
  EXPECT_EQ(UnitOf(*imu0, "TimeUS"), "s");
  EXPECT_EQ(UnitOf(*imu0, "I"), "instance");
  EXPECT_EQ(UnitOf(*imu0, "EG"), "");

  const Topic imu = ReadTopic(bytes, "IMU", 1);
  EXPECT_EQ(imu.info.rows, 10);
  EXPECT_EQ(imu.info.units, imu1->units);
  for (const double i : *imu.Column("I")) EXPECT_EQ(i, 1.0);
  // TimeUS (multiplier 1e-6 in FMTU, MULT logged later in the file) is in seconds, as time_s.
  EXPECT_EQ(*imu.Column("TimeUS"), imu.time_s);
  EXPECT_NEAR(imu.time_s.front(), 140.21, 0.01);
  EXPECT_TRUE(std::is_sorted(imu.time_s.begin(), imu.time_s.end()));
  for (const double g : *imu.Column("AccZ")) EXPECT_NEAR(g, -9.8, 0.3);

  // CTUN CRt: format h, unit m/s, multiplier 1e-2: raw cm/s, given in m/s.
  const TopicInfo* ctun = FindTopic(s, "CTUN");
  ASSERT_NE(ctun, nullptr);
  EXPECT_EQ(UnitOf(*ctun, "CRt"), "m/s");
  // ATT angles: f in degrees; XKF1 Roll: c (×0.01) with FMTU 1e-2: degrees either way.
  EXPECT_EQ(UnitOf(*FindTopic(s, "ATT"), "Roll"), "deg");
  EXPECT_EQ(UnitOf(*FindTopic(s, "XKF1", 1), "Roll"), "deg");
  // A string column is not a field.
  EXPECT_EQ(std::count(FindTopic(s, "MSG")->fields.begin(), FindTopic(s, "MSG")->fields.end(), "Message"), 0);
}

TEST(DataflashReader, NamesWhereTheRealLogIsCut) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const LogSummary s = Summary(ReadFile(RealLog()));
  ASSERT_TRUE(s.truncated_at_byte.has_value());
  EXPECT_EQ(*s.truncated_at_byte, 81918u);  // the last two bytes are the start of a header: A3 95
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("test.bin: byte 81918: "), std::string::npos) << s.warnings[0];
}

TEST(DataflashReader, KeepsMessagesAndFirmwareOfTheRealLog) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const LogSummary s = Summary(ReadFile(RealLog()));
  ASSERT_EQ(s.messages.size(), 12u);
  EXPECT_EQ(s.messages.front().text, "ArduCopter V4.6.2 (1ebd4d99)");
  EXPECT_EQ(s.messages.front().level, -1);
  EXPECT_NEAR(s.messages.front().time_s, 140.431, 0.001);
  EXPECT_EQ(s.info.at("VER.FWS"), "ArduCopter V4.6.2 (1ebd4d99)");
  EXPECT_NEAR(s.start_time_s, 140.184, 0.001);
  EXPECT_NEAR(s.end_time_s, 140.593, 0.001);
  EXPECT_TRUE(std::is_sorted(s.topics.begin(), s.topics.end(), [](const TopicInfo& a, const TopicInfo& b) {
    return a.name != b.name ? a.name < b.name : a.instance < b.instance;
  }));
}

TEST(DataflashReader, ReadsEachTopicOfTheRealLogWithTheRowsTheSummaryCounts) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const std::string bytes = ReadFile(RealLog());
  const LogSummary s = Summary(bytes);
  for (const TopicInfo& info : s.topics) {
    const Topic t = ReadTopic(bytes, info.name, info.instance);
    EXPECT_EQ(t.info.rows, info.rows) << info.name;
    EXPECT_EQ(t.info.fields, info.fields) << info.name;
    EXPECT_EQ(t.info.first_time_s, info.first_time_s) << info.name;
    EXPECT_EQ(t.info.last_time_s, info.last_time_s) << info.name;
    ASSERT_EQ(t.columns.size(), info.fields.size()) << info.name;
    for (const auto& c : t.columns) EXPECT_EQ(static_cast<std::int64_t>(c.size()), info.rows) << info.name;
  }
}

TEST(DataflashReader, ReadsEveryCompleteMessageOfTheRealLogCutAnywhere) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const std::string bytes = ReadFile(RealLog());
  std::map<std::string, std::int64_t> previous;
  std::size_t previous_parameters = 0;
  for (std::size_t cut = 3; cut <= bytes.size(); cut += bytes.size() / 200) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const LogSummary s = Summary(bytes.substr(0, cut));
    std::map<std::string, std::int64_t> counts;
    for (const TopicInfo& t : s.topics) counts[t.name] += t.rows;
    for (const auto& [name, rows] : previous) EXPECT_GE(counts[name], rows) << name;
    EXPECT_GE(s.parameters.size(), previous_parameters);
    if (s.truncated_at_byte) {
      EXPECT_LT(*s.truncated_at_byte, cut);
      EXPECT_EQ(std::count_if(s.warnings.begin(), s.warnings.end(),
                              [](const std::string& w) { return w.find("ends inside") != std::string::npos; }),
                1);
    }
    previous = counts;
    previous_parameters = s.parameters.size();
  }
}

TEST(DataflashReader, NeverCrashesOnTheRealLogWithBytesFlipped) {
  QUADTUNE_REQUIRE_SHARED_FILE(RealLog());
  const std::string original = ReadFile(RealLog());
  int read = 0, rejected = 0;
  for (std::size_t k = 0; k < 200; ++k) {
    std::string bytes = original;
    const std::size_t at = (k * 7919 + 13) % bytes.size();
    bytes[at] = static_cast<char>(bytes[at] ^ (k % 2 == 0 ? 0xFF : 0x10));
    bytes[(at * 31) % bytes.size()] = static_cast<char>(0xA3);  // and a stray header byte
    try {
      const LogSummary s = Summary(bytes);
      EXPECT_FALSE(s.topics.empty());
      std::istringstream in(bytes);
      ReadDataflashTopic(in, "test.bin", "ATT", 0);
      ++read;
    } catch (const LogFormatError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("test.bin: byte ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      ++rejected;
    }
  }
  EXPECT_EQ(read + rejected, 200);
  EXPECT_GT(read, 100);  // most single flips land in data, which is read
}

// ---------------------------------------------------------------------------------------------------
// Synthetic logs

TEST(DataflashReader, DecodesEveryFormatCharacter) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(10, "NUM", "QbBhHiIfdqM", "TimeUS,b,B,h,H,i,I,f,d,q,M");
  w.Fmt(11, "SCL", "QcCeELg", "TimeUS,c,C,e,E,L,g");
  w.Fmt(12, "STR", "QnNZaB", "TimeUS,n,N,Z,a,B");
  w.Message(10, {1000000, -128, 255, -32768, 65535, -2147483647 - 1, std::int64_t{4294967295}, 0.1, 1e300,
                 std::int64_t{-9007199254740993}, 7});
  w.Message(11, {2000000, -12345, 65535, -123456789, std::int64_t{4294967295}, -353456789, 0x3C00});
  std::vector<std::int16_t> array(32);
  for (int k = 0; k < 32; ++k) array[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(k * 1000 - 16000);
  w.Message(12, {3000000, "abcd", "sixteen chars ok", "a 64-byte text", array, 9});
  w.Message(11, {4000000, 0, 0, 0, 0, 0, 0xC000});
  const std::string& bytes = w.bytes();

  const Topic num = ReadTopic(bytes, "NUM");
  ASSERT_EQ(num.info.rows, 1);
  EXPECT_EQ(num.Column("b")->at(0), -128.0);
  EXPECT_EQ(num.Column("B")->at(0), 255.0);
  EXPECT_EQ(num.Column("h")->at(0), -32768.0);
  EXPECT_EQ(num.Column("H")->at(0), 65535.0);
  EXPECT_EQ(num.Column("i")->at(0), -2147483648.0);
  EXPECT_EQ(num.Column("I")->at(0), 4294967295.0);
  EXPECT_EQ(num.Column("f")->at(0), static_cast<double>(0.1f));
  EXPECT_EQ(num.Column("d")->at(0), 1e300);
  EXPECT_EQ(num.Column("q")->at(0), static_cast<double>(std::int64_t{-9007199254740993}));
  EXPECT_EQ(num.Column("M")->at(0), 7.0);
  EXPECT_EQ(num.time_s.at(0), 1.0);

  const Topic scl = ReadTopic(bytes, "SCL");
  ASSERT_EQ(scl.info.rows, 2);
  EXPECT_EQ(scl.Column("c")->at(0), -12345 / 100.0);
  EXPECT_EQ(scl.Column("C")->at(0), 655.35);
  EXPECT_EQ(scl.Column("e")->at(0), -123456789 / 100.0);
  EXPECT_EQ(scl.Column("E")->at(0), 4294967295 / 100.0);
  EXPECT_EQ(scl.Column("L")->at(0), -353456789 / 1e7);
  EXPECT_EQ(scl.Column("g")->at(0), 1.0);
  EXPECT_EQ(scl.Column("g")->at(1), -2.0);

  const Topic str = ReadTopic(bytes, "STR");
  std::vector<std::string> expected_fields = {"TimeUS"};
  for (int k = 0; k < 32; ++k) expected_fields.push_back("a[" + std::to_string(k) + "]");
  expected_fields.push_back("B");
  EXPECT_EQ(str.info.fields, expected_fields);  // n N Z are not fields; a is flattened
  for (int k = 0; k < 32; ++k) EXPECT_EQ(str.Column("a[" + std::to_string(k) + "]")->at(0), k * 1000 - 16000);
  EXPECT_EQ(str.Column("B")->at(0), 9.0);
}

TEST(DataflashReader, ScalesByFmtuMultipliersButLetsTheFormatCharacterDecideForScaledOnes) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Unit('n', "m/s").Unit('d', "deg").Unit('m', "m").Unit('-', "").Unit('#', "instance");
  w.Mult('B', static_cast<double>(0.01f)).Mult('C', static_cast<double>(0.001f)).Mult('-', 0.0).Mult('?', 1.0).Mult('2', 100.0);
  w.Fmt(20, "SPD", "Qhhhhch", "TimeUS,Cms,Raw,Unk,Hund,Roll,Mm");
  w.Fmtu(0, 20, "sn-nndm", "FB-?2CC");
  w.Message(20, {5000000, 1234, 1234, 1234, 3, 4500, 1500});
  const std::string& bytes = w.bytes();

  const Topic t = ReadTopic(bytes, "SPD");
  EXPECT_EQ(t.Column("Cms")->at(0), 12.34);   // raw cm/s × 1e-2 (a float 0.01 in MULT, read as 0.01)
  EXPECT_EQ(t.Column("Raw")->at(0), 1234.0);  // '-': none
  EXPECT_EQ(t.Column("Unk")->at(0), 1234.0);  // '?': 1
  EXPECT_EQ(t.Column("Hund")->at(0), 300.0);  // '2': × 100
  EXPECT_EQ(t.Column("Roll")->at(0), 45.0);   // c: raw / 100 whatever FMTU says (as pymavlink)
  EXPECT_EQ(t.Column("Mm")->at(0), 1.5);      // h, 1e-3: raw mm in m
  EXPECT_EQ(t.time_s.at(0), 5.0);
  EXPECT_EQ(t.Column("TimeUS")->at(0), 5.0);  // 'F' (1e-6) from ArduPilot's table: no MULT for it here
  EXPECT_EQ(t.info.units, (std::vector<std::string>{"", "m/s", "", "m/s", "m/s", "deg", "m"}));  // 's' has no UNIT here
}

TEST(DataflashReader, KeepsInstancesApartByTheColumnFmtuMarks) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(30, "ESC", "QBif", "TimeUS,Instance,RPM,Curr");
  w.Fmt(31, "BARE", "QBf", "TimeUS,I,Value");  // no FMTU: instance 0
  w.Message(30, {1000, 2, 2000, 1.0});         // before the FMTU: held back, then split
  w.Fmtu(1500, 30, "s#q-", "F---");
  for (int k = 0; k < 9; ++k) w.Message(30, {2000 + k, k % 3, 1000 * (k % 3), static_cast<double>(k)});
  w.Message(31, {3000, 5, 1.5});
  const std::string& bytes = w.bytes();

  const LogSummary s = Summary(bytes);
  ASSERT_NE(FindTopic(s, "ESC", 0), nullptr);
  EXPECT_EQ(FindTopic(s, "ESC", 0)->rows, 3);
  EXPECT_EQ(FindTopic(s, "ESC", 1)->rows, 3);
  EXPECT_EQ(FindTopic(s, "ESC", 2)->rows, 4);
  EXPECT_EQ(FindTopic(s, "BARE", 0)->rows, 1);
  EXPECT_EQ(FindTopic(s, "BARE", 5), nullptr);

  const Topic esc2 = ReadTopic(bytes, "ESC", 2);
  EXPECT_EQ(*esc2.Column("Instance"), std::vector<double>(4, 2.0));
  EXPECT_EQ(*esc2.Column("RPM"), (std::vector<double>{2000, 2000, 2000, 2000}));
  EXPECT_EQ(*esc2.Column("Curr"), (std::vector<double>{1.0, 2.0, 5.0, 8.0}));
  EXPECT_EQ(esc2.time_s, (std::vector<double>{0.001, 0.002002, 0.002005, 0.002008}));
  EXPECT_THROW(ReadTopic(bytes, "ESC", 3), LogFormatError);
  EXPECT_THROW(ReadTopic(bytes, "NONE", 0), LogFormatError);
}

TEST(DataflashReader, TellsBootParametersFromParametersChangedInFlight) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(40, "RATE", "Qf", "TimeUS,R");
  w.Parm(100, "ATC_RAT_RLL_P", 0.135f, 0.135f);
  w.Parm(110, "ATC_RAT_RLL_I", 0.135f, 0.135f);
  w.Parm(120, "ATC_RAT_RLL_I", 0.2f, 0.135f);  // still the boot dump: the start value is 0.2
  w.Message(40, {1000000, 1.0});                  // data: from here a new value is a change
  w.Parm(1100000, "ATC_RAT_RLL_P", 0.135f, 0.135f);  // the same value again: no change
  w.Parm(1200000, "INS_GYRO_FILTER", 20.0f, 20.0f);  // a name not seen: a start value
  w.Parm(2500000, "ATC_RAT_RLL_P", 0.15f, 0.135f);
  w.Message(DataflashWriter::kMsg, {2600000, "Tuning saved"});
  const LogSummary s = Summary(w.bytes());

  ASSERT_EQ(s.parameters.size(), 3u);
  EXPECT_EQ(s.parameters[0].name, "ATC_RAT_RLL_I");
  EXPECT_EQ(s.parameters[0].value, static_cast<double>(0.2f));
  EXPECT_EQ(s.parameters[1].name, "ATC_RAT_RLL_P");
  EXPECT_EQ(s.parameters[1].value, static_cast<double>(0.135f));
  EXPECT_EQ(s.parameters[1].default_value, static_cast<double>(0.135f));
  EXPECT_EQ(s.parameters[2].name, "INS_GYRO_FILTER");
  ASSERT_EQ(s.parameter_changes.size(), 1u);
  EXPECT_EQ(s.parameter_changes[0].name, "ATC_RAT_RLL_P");
  EXPECT_EQ(s.parameter_changes[0].value, static_cast<double>(0.15f));
  EXPECT_EQ(s.parameter_changes[0].time_s, 2.5);
  ASSERT_EQ(s.messages.size(), 1u);
  EXPECT_EQ(s.messages[0].text, "Tuning saved");
  EXPECT_EQ(s.messages[0].time_s, 2.6);
}

TEST(DataflashReader, ReadsOldParmWithoutDefault) {
  DataflashWriter w;
  w.Fmt(128, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns");
  w.Fmt(32, "PARM", "QNf", "TimeUS,Name,Value");
  w.Message(32, {0, "SYSID_THISMAV", 1.0});
  const LogSummary s = Summary(w.bytes());
  ASSERT_EQ(s.parameters.size(), 1u);
  EXPECT_EQ(s.parameters[0].value, 1.0);
  EXPECT_FALSE(s.parameters[0].default_value.has_value());
}

TEST(DataflashReader, GivesMessagesWithoutTimeUsTheLastTimeUsSeen) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(50, "TICK", "Qf", "TimeUS,V");
  w.Fmt(51, "NOTM", "Bf", "Id,V");
  w.Message(51, {1, 0.5});  // before any TimeUS: 0
  w.Message(50, {5000000, 1.0});
  w.Message(51, {2, 0.5});
  w.Message(50, {7000000, 1.0});
  w.Message(51, {3, 0.5});
  const LogSummary s = Summary(w.bytes());
  EXPECT_EQ(FindTopic(s, "FMT")->first_time_s, 0.0);
  const Topic t = ReadTopic(w.bytes(), "NOTM");
  EXPECT_EQ(t.time_s, (std::vector<double>{0.0, 5.0, 7.0}));
  EXPECT_EQ(s.start_time_s, 5.0);
  EXPECT_EQ(s.end_time_s, 7.0);
}

TEST(DataflashReader, ResynchronisesAfterGarbageAndCountsTheSkippedBytes) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(60, "ATT", "Qf", "TimeUS,Roll");
  w.Message(60, {1000, 1.0});
  const std::size_t garbage_at = w.size();
  w.Raw(std::string("\x01\x02\xA3\x03\xA3\x95", 6) + std::string(11, '\xEE'));  // 17 bytes, two false starts
  w.Message(60, {2000, 2.0});
  w.Message(60, {3000, 3.0});
  const LogSummary s = Summary(w.bytes());
  EXPECT_EQ(FindTopic(s, "ATT")->rows, 3);
  ASSERT_EQ(s.warnings.size(), 1u) << (s.warnings.empty() ? "" : s.warnings[0]);
  EXPECT_NE(s.warnings[0].find("byte " + std::to_string(garbage_at) + ":"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("skipped 17 bytes"), std::string::npos) << s.warnings[0];
  EXPECT_FALSE(s.truncated_at_byte.has_value());
  EXPECT_EQ(*ReadTopic(w.bytes(), "ATT").Column("Roll"), (std::vector<double>{1.0, 2.0, 3.0}));
}

TEST(DataflashReader, SkipsAMessageOfATypeWithoutFmtAndWarnsWithItsOffset) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(60, "ATT", "Qf", "TimeUS,Roll");
  w.Message(60, {1000, 1.0});
  const std::size_t unknown_at = w.size();
  w.Raw(std::string("\xA3\x95\x4D", 3) + std::string(20, '\x00'));  // type 77: no FMT
  w.Message(60, {2000, 2.0});
  const LogSummary s = Summary(w.bytes());
  EXPECT_EQ(FindTopic(s, "ATT")->rows, 2);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("byte " + std::to_string(unknown_at) + ":"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("type 77"), std::string::npos) << s.warnings[0];
}

TEST(DataflashReader, RejectsHostileFmtNamingItsOffset) {
  const DataflashWriter header = DataflashWriter::WithHeader();
  const std::string at = "test.bin: byte " + std::to_string(header.size()) + ": ";
  auto error_of_fmt = [&](std::string_view format, std::string_view labels, int length) {
    DataflashWriter w = header;
    w.Fmt(70, "BAD", format, labels, length);
    return ErrorOf(w.bytes());
  };
  for (const int length : {0, 2}) {
    const std::string e = error_of_fmt("", "", length);
    EXPECT_EQ(e.rfind(at, 0), 0u) << e;
    EXPECT_NE(e.find("at least 3"), std::string::npos) << e;
  }
  std::string e = error_of_fmt("QQQ", "A,B,C", 20);  // format of 24 bytes + 3 in 20
  EXPECT_EQ(e.rfind(at, 0), 0u) << e;
  EXPECT_NE(e.find("expected length 27"), std::string::npos) << e;
  EXPECT_NE(e.find("found 20"), std::string::npos) << e;
  e = error_of_fmt("Qx", "A,B", 12);
  EXPECT_EQ(e.rfind(at, 0), 0u) << e;
  EXPECT_NE(e.find("found 'x'"), std::string::npos) << e;
  e = error_of_fmt("QB", "TimeUS", 12);
  EXPECT_EQ(e.rfind(at, 0), 0u) << e;
  EXPECT_NE(e.find("expected 2 column labels"), std::string::npos) << e;
  e = error_of_fmt("QB", "TimeUS,B", 12);
  EXPECT_EQ(e, "no error");

  DataflashWriter redefined = header;
  redefined.Fmt(70, "GOOD", "QB", "TimeUS,B").Fmt(70, "GOOD", "QH", "TimeUS,H");
  e = ErrorOf(redefined.bytes());
  EXPECT_EQ(e.rfind("test.bin: byte " + std::to_string(header.size() + 89) + ": ", 0), 0u) << e;

  DataflashWriter fmt_of_fmt;
  fmt_of_fmt.Fmt(128, "FMT", "BBnN", "Type,Length,Name,Format");
  e = ErrorOf(fmt_of_fmt.bytes());
  EXPECT_EQ(e.rfind("test.bin: byte 0: ", 0), 0u) << e;

  DataflashWriter long_message = header;
  long_message.Fmt(71, "BIG", "ZZZ", "A,B,C");
  ReadLimits small;
  small.max_message_bytes = 100;
  EXPECT_THROW(Summary(long_message.bytes(), small), LogFormatError);
  EXPECT_NO_THROW(Summary(long_message.bytes()));
}

TEST(DataflashReader, RejectsAFileThatIsNotDataflash) {
  EXPECT_EQ(ErrorOf("ULog\x01\x12\x35\x01"), "test.bin: byte 0: expected a DataFlash log (0xA3 0x95 0x80, a FMT message), found 0x55 0x4C 0x6F");
  EXPECT_NE(ErrorOf("").find("empty file"), std::string::npos);
}

TEST(DataflashReader, ReadsACutSyntheticLogUpToItsLastCompleteMessage) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(60, "ATT", "Qf", "TimeUS,Roll");
  w.Message(60, {1000, 1.0});
  const std::size_t cut_message_at = w.size();
  w.Message(60, {2000, 2.0});
  const std::string cut = w.bytes().substr(0, cut_message_at + 7);
  const LogSummary s = Summary(cut);
  EXPECT_EQ(FindTopic(s, "ATT")->rows, 1);
  EXPECT_EQ(s.truncated_at_byte, cut_message_at);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("ATT message (7 of 15 bytes)"), std::string::npos) << s.warnings[0];
  EXPECT_EQ(ReadTopic(cut, "ATT").info.rows, 1);
}

// A log larger than the reader's 1 MiB block, of messages whose length (37) does not divide it, read
// through a stream buffer that holds 4093 bytes at a time: messages straddle every kind of boundary.
class TrickleBuffer : public std::streambuf {
 public:
  explicit TrickleBuffer(const std::string& bytes) : bytes_(bytes) {}

 protected:
  int_type underflow() override {
    if (at_ >= bytes_.size()) return traits_type::eof();
    const std::size_t n = std::min<std::size_t>(4093, bytes_.size() - at_);
    char* begin = const_cast<char*>(bytes_.data()) + at_;
    setg(begin, begin, begin + n);
    at_ += n;
    return traits_type::to_int_type(*begin);
  }

 private:
  const std::string& bytes_;
  std::size_t at_ = 0;
};

TEST(DataflashReader, ReadsMessagesAcrossBlockBoundariesOfAStream) {
  DataflashWriter w = DataflashWriter::WithHeader();
  w.Fmt(80, "RATE", "QBffffff", "TimeUS,I,R,P,Y,RO,PO,YO");  // 3 + 8 + 1 + 24 = 36: +1 to be odd
  w.Fmt(81, "TICK", "QH", "TimeUS,N");
  w.Fmtu(0, 80, "s#kkk---", "F-000---");
  const int rows = 100000;
  for (int k = 0; k < rows; ++k) {
    w.Message(80, {static_cast<std::int64_t>(k) * 2500, k % 2, k * 0.5, 1.0, 2.0, 3.0, 4.0, 5.0});
    if (k % 10 == 0) w.Message(81, {static_cast<std::int64_t>(k) * 2500, k});
  }
  ASSERT_GT(w.size(), std::size_t{3} << 20);
  TrickleBuffer buffer(w.bytes());
  std::istream in(&buffer);
  const Topic t = ReadDataflashTopic(in, "trickle.bin", "RATE", 1);
  ASSERT_EQ(t.info.rows, rows / 2);
  for (int r = 0; r < rows / 2; ++r) {
    const int k = 2 * r + 1;
    ASSERT_EQ(t.Column("R")->at(static_cast<std::size_t>(r)), k * 0.5) << r;
    ASSERT_EQ(t.time_s[static_cast<std::size_t>(r)], k * 2500 / 1e6) << r;
  }
  const LogSummary s = Summary(w.bytes());
  EXPECT_EQ(FindTopic(s, "TICK")->rows, rows / 10);
  EXPECT_TRUE(s.warnings.empty());
}

}  // namespace
}  // namespace quadtune::logs
