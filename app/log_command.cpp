#include "app/log_command.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <istream>
#include <memory>
#include <optional>
#include <sstream>

#include <boost/program_options.hpp>

#include "app/cli.hpp"
#include "app/command_line.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/log_airframe.hpp"
#include "io/logs/log_file.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("topic", po::value<std::string>()->value_name("NAME[:I]"),
       "csv: the topic (ULog) or message (DataFlash) and its instance (ULog multi_id, DataFlash instance "
       "column; default 0); a blackbox CSV has the one topic 'blackbox'.")
      ("out", po::value<std::string>()->value_name("FILE"),
       "csv, airframe: write FILE (csv without --out: standard output).")
      ("json", po::bool_switch(), "info, params: print ONE JSON object on stdout.")
      ("force", po::bool_switch(), "overwrite an existing --out file (never done without it).")
      ("help,h", "this help.");
  return d;
}

struct Verb {
  std::string name;
  std::string file;
  std::vector<std::string> options;
};

/// "info FILE [options]": the verb, the log (the first argument that is not an option) and the rest.
Verb SplitVerb(const std::vector<std::string>& args) {
  Verb v;
  if (args.empty()) throw UsageError("expected a verb (info, csv, params, airframe) and a log file, found nothing");
  v.name = args.front();
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (v.file.empty() && (args[i] == "-" || !args[i].starts_with("-"))) {
      v.file = args[i];
    } else {
      v.options.push_back(args[i]);
    }
  }
  return v;
}

double MeanRateHz(const logs::TopicInfo& t) {
  const double span = t.last_time_s - t.first_time_s;
  return t.rows > 1 && span > 0.0 ? static_cast<double>(t.rows - 1) / span : NAN;
}

std::string Fixed(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string FieldList(const std::vector<std::string>& fields, std::size_t max_chars) {
  std::string text;
  std::size_t shown = 0;
  for (const std::string& f : fields) {
    if (text.size() + f.size() + 2 > max_chars) break;
    text += (shown > 0 ? ", " : "") + f;
    ++shown;
  }
  if (shown < fields.size()) text += " ... (" + std::to_string(fields.size() - shown) + " more)";
  return text;
}

std::string FormatTitle(const logs::LogSummary& s) {
  if (s.format == "ulog") return "PX4 ULog version " + std::to_string(s.version);
  if (s.format == "dataflash") return "ArduPilot DataFlash";
  if (s.format == "blackbox-csv") return "Betaflight blackbox CSV";
  return s.format;
}

void PrintInfo(std::ostream& out, const logs::LogSummary& s, const std::string& name) {
  double dropout_s = 0.0;
  for (const logs::Dropout& d : s.dropouts) dropout_s += d.duration_s;
  out << name << ": " << FormatTitle(s) << ", " << Fixed(s.end_time_s - s.start_time_s, 3) << " s (log time "
      << Fixed(s.start_time_s, 3) << " .. " << Fixed(s.end_time_s, 3) << " s)\n"
      << "parameters: " << s.parameters.size() << " (" << s.parameter_changes.size() << " changes during the log)"
      << "; logged messages: " << s.messages.size() << "; dropouts: " << s.dropouts.size();
  if (!s.dropouts.empty()) out << " (" << Fixed(dropout_s, 3) << " s in all)";
  out << "\n";
  if (s.truncated_at_byte) out << "cut: the file stops inside a message at byte " << *s.truncated_at_byte << "\n";
  out << "topics: " << s.topics.size() << "\n";
  std::size_t width = 5;
  for (const logs::TopicInfo& t : s.topics) width = std::max(width, t.name.size() + 1 + std::to_string(t.instance).size());
  std::string head = "topic:instance";
  head.resize(std::max(width, head.size()) + 2, ' ');
  out << "  " << head << "    rows  rate_Hz  fields\n";
  for (const logs::TopicInfo& t : s.topics) {
    std::string label = t.name + ":" + std::to_string(t.instance);
    label.resize(head.size(), ' ');
    char numbers[64];
    std::snprintf(numbers, sizeof numbers, "%7lld  %7s  ", static_cast<long long>(t.rows), Fixed(MeanRateHz(t), 1).c_str());
    out << "  " << label << numbers << t.fields.size() << ": " << FieldList(t.fields, 70) << "\n";
  }
  for (const logs::LoggedMessage& m : s.messages) {
    out << "message " << Fixed(m.time_s, 3) << " s" << (m.level >= 0 ? " level " + std::to_string(m.level) : "") << ": "
        << OneLine(m.text) << "\n";
  }
  for (const std::string& w : s.warnings) out << "warning: " << w << "\n";
  const LogAirframeHints hints = AirframeHintsFromLog(s);
  if (!hints.frame.empty()) out << "airframe: " << hints.frame << ", " << hints.rotors.size() << " rotors\n";
  if (hints.hover_throttle) {
    out << "hover throttle: " << ShortestText(static_cast<float>(*hints.hover_throttle)) << " ("
        << hints.hover_throttle_parameter << ")\n";
  }
  for (const auto& [parameter, value] : hints.filter_cutoffs_hz) {
    out << "filter: " << parameter << " = " << ShortestText(static_cast<float>(value)) << " Hz\n";
  }
}

void InfoJson(std::ostream& out, const logs::LogSummary& s, const std::string& name) {
  JsonWriter j(out);
  j.BeginDocument("log info").Field("log", name).Field("format", s.format);
  j.IntegerField("version", s.version).Field("start_time_s", s.start_time_s).Field("end_time_s", s.end_time_s);
  j.Field("duration_s", s.end_time_s - s.start_time_s);
  j.IntegerField("parameters", static_cast<std::int64_t>(s.parameters.size()));
  j.IntegerField("parameter_changes", static_cast<std::int64_t>(s.parameter_changes.size()));
  j.Key("truncated_at_byte");
  if (s.truncated_at_byte) j.Integer(static_cast<std::int64_t>(*s.truncated_at_byte)); else j.Null();
  j.Key("dropouts").BeginArray();
  for (const logs::Dropout& d : s.dropouts) j.BeginObject().Field("time_s", d.time_s).Field("duration_s", d.duration_s).EndObject();
  j.EndArray();
  j.Key("topics").BeginArray();
  for (const logs::TopicInfo& t : s.topics) {
    j.BeginObject().Field("name", t.name).IntegerField("instance", t.instance).IntegerField("rows", t.rows);
    j.Field("first_time_s", t.first_time_s).Field("last_time_s", t.last_time_s).Field("mean_rate_hz", MeanRateHz(t));
    j.Key("fields").BeginArray();
    for (const std::string& f : t.fields) j.String(f);
    j.EndArray();
    j.Key("units").BeginArray();
    for (const std::string& u : t.units) j.String(u);
    j.EndArray().EndObject();
  }
  j.EndArray();
  j.Key("messages").BeginArray();
  for (const logs::LoggedMessage& m : s.messages) {
    j.BeginObject().Field("time_s", m.time_s).IntegerField("level", m.level).Field("text", m.text).EndObject();
  }
  j.EndArray();
  j.Key("info").BeginObject();
  for (const auto& [key, value] : s.info) j.Field(key, value);
  j.EndObject();
  j.Key("warnings").BeginArray();
  for (const std::string& w : s.warnings) j.String(w);
  j.EndArray().EndObject();
  out << "\n";
}

/// A parameter's value as text: integers exactly, float32 parameters (what ULog and DataFlash store) at
/// float32 precision, the shortest text that reads back as the same float (0.121, not 0.12099999934).
std::string ParameterText(double value, bool is_integer) {
  if (is_integer || value != static_cast<double>(static_cast<float>(value))) return ShortestText(value);
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, static_cast<float>(value));
  return std::string(text, result.ptr);
}

/// The parameters as flown at the end of the log: the start values with the changes applied.
std::vector<logs::Parameter> FinalParameters(const logs::LogSummary& s) {
  std::vector<logs::Parameter> params = s.parameters;
  for (const logs::ParameterChange& c : s.parameter_changes) {
    for (logs::Parameter& p : params) {
      if (p.name == c.name) p.value = c.value;
    }
  }
  return params;
}

void PrintParams(std::ostream& out, const logs::LogSummary& s, bool json, const std::string& name) {
  const std::vector<logs::Parameter> params = FinalParameters(s);
  if (json) {
    JsonWriter j(out);
    j.BeginDocument("log params").Field("log", name).Key("parameters").BeginObject();
    // Numbers as JSON text at the parameter's own precision (float32: its shortest text).
    const auto number = [&](const std::string& key, double value, bool is_integer) {
      const std::string text = ParameterText(value, is_integer);
      if (std::isfinite(value)) j.Key(key).NumberText(text); else j.Key(key).Null();
    };
    for (const logs::Parameter& p : params) number(p.name, p.value, p.is_integer);
    j.EndObject().Key("defaults").BeginObject();
    for (const logs::Parameter& p : params) {
      if (p.default_value) number(p.name, *p.default_value, p.is_integer);
    }
    j.EndObject().Key("changes").BeginArray();
    for (const logs::ParameterChange& c : s.parameter_changes) {
      j.BeginObject().Field("time_s", c.time_s).Field("name", c.name).Field("value", c.value).EndObject();
    }
    j.EndArray().EndObject();
    out << "\n";
    return;
  }
  out << "# " << params.size() << " parameters of " << name << " as flown at the end of the log (name value [default])\n";
  for (const logs::Parameter& p : params) {
    out << p.name << " " << ParameterText(p.value, p.is_integer);
    if (p.default_value && *p.default_value != p.value) out << "  # default " << ParameterText(*p.default_value, p.is_integer);
    out << "\n";
  }
  for (const logs::ParameterChange& c : s.parameter_changes) {
    out << "# changed at " << Fixed(c.time_s, 3) << " s: " << c.name << " = " << ShortestText(c.value) << "\n";
  }
}

std::pair<std::string, int> TopicAndInstance(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) return {text, 0};
  const std::optional<double> instance = ParseNumber(text.substr(colon + 1));
  if (!instance || *instance < 0 || *instance != std::floor(*instance) || *instance > 255) {
    throw UsageError("--topic: expected NAME or NAME:INSTANCE with INSTANCE 0..255, found " + Quoted(text));
  }
  return {text.substr(0, colon), static_cast<int>(*instance)};
}

void WriteTopicCsv(std::ostream& out, const logs::Topic& topic) {
  out << "time_s";
  for (const std::string& f : topic.info.fields) out << "," << f;
  out << "\n";
  std::string line;
  for (std::size_t row = 0; row < topic.time_s.size(); ++row) {
    line = ShortestText(topic.time_s[row]);
    for (const std::vector<double>& column : topic.columns) {
      line += ',';
      if (!std::isnan(column[row])) line += ShortestText(column[row]);
    }
    line += '\n';
    out << line;
  }
}

}  // namespace

std::string LogHelp() {
  std::ostringstream h;
  h << "quadtune log: look into a flight log: PX4 ULog (.ulg), ArduPilot DataFlash (.bin) or a Betaflight\n"
       "blackbox CSV (blackbox_decode output), recognised from the file's first bytes. FILE may be '-' for\n"
       "standard input.\n\n"
       "Usage:\n"
       "  quadtune log info FILE [--json]       format, duration, dropouts, every topic with its instances, rows,\n"
       "                                        mean rate and fields; parameter and message counts\n"
       "  quadtune log csv FILE --topic NAME[:I] [--out F.csv]\n"
       "                                        one topic as CSV: time_s, then every field (as ulog2csv and\n"
       "                                        mavlogdump write them; arrays as control[0], esc[0].esc_rpm)\n"
       "  quadtune log params FILE [--json]     the parameters as flown at the end of the log, with defaults and\n"
       "                                        the changes made during it\n"
       "  quadtune log airframe FILE --out A.yaml\n"
       "                                        a draft airframe file of what the parameters determine (PX4\n"
       "                                        CA_ROTOR*, ArduPilot FRAME_CLASS/TYPE; hover throttle and filter\n"
       "                                        cut-offs as comments), every other value null, to be filled\n\n"
    << Options() << "\n"
       "Examples (the logs in ../shared/data beside the checkout):\n"
       "  quadtune log info ../shared/data/ulog/sample.ulg\n"
       "  quadtune log csv ../shared/data/ulog/sample.ulg --topic sensor_combined --out gyro.csv\n"
       "  quadtune log params ../shared/data/dataflash/backend_log_80k.bin | grep ATC_RAT_RLL\n"
       "  quadtune log airframe ../shared/data/ulog/sample_px4_events.ulg --out draft.yaml\n"
       "Units: ULog and blackbox fields as logged; DataFlash values with their FMTU multipliers applied (the\n"
       "units in --json). Time: the log's clock in seconds (ULog/DataFlash timestamps, blackbox 'time (us)').\n"
       "A cut file (power lost mid-write) is read up to its last complete message, with a warning.\n";
  return h.str();
}

int RunLog(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!args.empty() && (args.front() == "--help" || args.front() == "-h")) {
    out << LogHelp();
    return kExitOk;
  }
  const Verb verb = SplitVerb(args);
  const std::optional<po::variables_map> parsed = ParseCommandLine(verb.options, Options(), LogHelp(), out);
  if (!parsed) return kExitOk;
  const po::variables_map& vm = *parsed;
  if (verb.name != "info" && verb.name != "csv" && verb.name != "params" && verb.name != "airframe") {
    throw UsageError("expected a verb (info, csv, params, airframe), found " + Quoted(verb.name));
  }
  if (verb.file.empty()) throw UsageError(verb.name + ": expected the log file (or - for standard input), found none");
  const bool json = vm["json"].as<bool>(), force = vm["force"].as<bool>();
  if (json && verb.name != "info" && verb.name != "params") throw UsageError("--json: goes with info and params only");
  if (vm.count("topic") && verb.name != "csv") throw UsageError("--topic: goes with csv only");
  const bool from_stdin = verb.file == "-";
  const std::string name = from_stdin ? "<stdin>" : verb.file;

  if (verb.name == "csv") {
    if (!vm.count("topic")) throw UsageError("csv: expected --topic NAME[:INSTANCE] (quadtune log info lists them)");
    const auto [topic_name, instance] = TopicAndInstance(vm["topic"].as<std::string>());
    std::unique_ptr<OutputFile> file;
    if (vm.count("out")) file = std::make_unique<OutputFile>(vm["out"].as<std::string>(), force);
    const logs::Topic topic = from_stdin ? logs::ReadLogTopic(in, name, topic_name, instance)
                                         : logs::ReadLogTopic(std::filesystem::path(verb.file), topic_name, instance);
    WriteTopicCsv(file ? static_cast<std::ostream&>(file->stream()) : out, topic);
    if (file) {
      file->Commit();
      err << "log: wrote " << topic.time_s.size() << " rows of " << topic_name << ":" << instance << " ("
          << topic.columns.size() << " fields) to " << file->path().string() << "\n";
    }
    return kExitOk;
  }
  if (verb.name == "airframe" && !vm.count("out")) throw UsageError("airframe: expected --out A.yaml");
  std::unique_ptr<OutputFile> file;
  if (verb.name == "airframe") file = std::make_unique<OutputFile>(vm["out"].as<std::string>(), force);
  const logs::LogSummary summary =
      from_stdin ? logs::ReadLogSummary(in, name) : logs::ReadLogSummary(std::filesystem::path(verb.file));
  for (const std::string& w : summary.warnings) {
    if (verb.name != "info") err << "log: warning: " << w << "\n";
  }
  if (verb.name == "info") {
    if (json) InfoJson(out, summary, name); else PrintInfo(out, summary, name);
  } else if (verb.name == "params") {
    PrintParams(out, summary, json, name);
  } else {
    const LogAirframeHints hints = AirframeHintsFromLog(summary);
    file->stream() << AirframeDraftYaml(hints, name);
    file->Commit();
    err << "log: wrote the draft airframe " << file->path().string() << " (" << hints.rotors.size()
        << " rotors from the log" << (hints.frame.empty() ? "" : ", " + hints.frame) << "); fill every null\n";
    for (const std::string& note : hints.notes) err << "log: note: " << note << "\n";
  }
  return kExitOk;
}

}  // namespace quadtune::app
