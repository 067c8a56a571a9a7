#include "study/claims.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string_view>

#include "study/paper_numbers.hpp"


namespace quadtune {
namespace {

const ControllerResults* Find(const std::vector<ControllerResults>& set, std::string_view family) {
  for (const ControllerResults& r : set) {
    if (r.controller.family == family) return &r;
  }
  return nullptr;
}

std::string Num(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char format[16], buffer[64];
  std::snprintf(format, sizeof format, "%%.%df", decimals);
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string Triple(const double (&v)[3], int decimals) {
  return "(" + Num(v[0], decimals) + ", " + Num(v[1], decimals) + ", " + Num(v[2], decimals) + ")";
}

std::string Diverged(const ExperimentRun& run) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "diverged at t = %.1f s", run.figures.result.end_time_s);
  return buffer;
}

// a < b at `decimals` printed decimals (equal there is not "less"); NaN (not reached, diverged) ranks last.
bool Less(double a, double b, int decimals) {
  const double q = std::pow(10.0, decimals);
  const double ra = std::isfinite(a) ? std::round(a * q) : INFINITY, rb = std::isfinite(b) ? std::round(b * q) : INFINITY;
  return ra < rb;
}

std::string Verdict(int held, int of) {
  if (held == of) return "yes";
  return held > 0 ? "partly" : "no";
}

// "DCLIPID beats cascade on every axis" for a per-axis figure of one run.
Claim PerAxis(std::string id, std::string statement, std::string source, const ControllerResults& d,
              const ControllerResults& c, const ExperimentRun ControllerResults::*run,
              const std::function<double(const ControllerResults&, int)>& value, int decimals, const char* unit) {
  Claim claim{std::move(id), std::move(statement), std::move(source), "", ""};
  if ((d.*run).figures.result.diverged() || (c.*run).figures.result.diverged()) {
    claim.simulated = "DCLIPID " + ((d.*run).figures.result.diverged() ? Diverged(d.*run) : "completed") +
                      ", cascade " + ((c.*run).figures.result.diverged() ? Diverged(c.*run) : "completed");
    claim.verdict = (c.*run).figures.result.diverged() && !(d.*run).figures.result.diverged() ? "yes" : "no";
    return claim;
  }
  double dv[3], cv[3];
  int held = 0;
  double difference = 0.0;
  for (int i = 0; i < 3; ++i) {
    dv[i] = value(d, i);
    cv[i] = value(c, i);
    if (Less(dv[i], cv[i], decimals)) ++held;
    difference += (cv[i] - dv[i]) / 3.0;
  }
  claim.simulated = "DCLIPID " + Triple(dv, decimals) + " vs cascade " + Triple(cv, decimals) + " " + unit +
                    "; cascade - DCLIPID = " + Num(difference, decimals) + " " + unit + " on average";
  claim.verdict = Verdict(held, 3);
  return claim;
}

double LevelMax(const ControllerResults& r, std::size_t level, int axis) {
  const auto& h = r.hover.figures.hover;
  if (!h || level >= h->size()) return NAN;
  const SimulationResult& s = r.hover.figures.result;
  if (s.diverged() && s.end_time_s < (*h)[level].end_s) return NAN;
  return (*h)[level].max_error_m[axis];
}

bool DivergedBy(const ControllerResults& r, double time_s) {
  return r.hover.figures.result.diverged() && r.hover.figures.result.end_time_s <= time_s;
}

std::string LevelText(const ControllerResults& r, std::size_t level) {
  const auto& h = r.hover.figures.hover;
  const SimulationResult& s = r.hover.figures.result;
  if (h && level < h->size() && s.diverged() && s.end_time_s < (*h)[level].end_s) return Diverged(r.hover);
  double v[3];
  for (int i = 0; i < 3; ++i) v[i] = LevelMax(r, level, i);
  return Triple(v, 3) + " m";
}

// The paper's figure for (experiment, metric, axis, family), as study/paper_numbers holds it: the claims
// quote the paper through that table, so each reported number is written once.
const PaperNumber& Reported(std::string_view experiment, std::string_view metric, std::string_view axis,
                            std::string_view family) {
  const PaperNumber* n = FindPaperNumber(experiment, metric, axis, family);
  if (n == nullptr) {
    throw std::logic_error("claims: no paper number " + std::string(experiment) + "/" + std::string(metric) + "/" +
                           std::string(axis) + "/" + std::string(family));
  }
  return *n;
}

std::string ReportedText(std::string_view experiment, std::string_view metric, std::string_view axis,
                         std::string_view family) {
  return std::string(Reported(experiment, metric, axis, family).text);
}

// The x, y, z figures as the paper prints them, joined: "0.75/0.70/0.8" or, with ", ", "0.05, 0.08, 0.08".
std::string ReportedAxes(std::string_view experiment, std::string_view metric, std::string_view family,
                         const char* separator) {
  return ReportedText(experiment, metric, "x", family) + separator + ReportedText(experiment, metric, "y", family) +
         separator + ReportedText(experiment, metric, "z", family);
}

double ReportedValue(std::string_view experiment, std::string_view metric, std::string_view axis,
                     std::string_view family) {
  return Reported(experiment, metric, axis, family).low.value();
}

}  // namespace

std::vector<Claim> CheckClaims(const std::vector<ControllerResults>& results) {
  std::vector<Claim> claims;
  const ControllerResults* d = Find(results, "dclipid");
  const ControllerResults* c = Find(results, "cascade");
  const ControllerResults* p = Find(results, "pid");
  if (!d || !c || !p) return claims;

  claims.push_back(PerAxis("step_rise_time",
                           "DCLIPID rises faster than the cascade PID on x, y, z (" +
                               ReportedAxes("step", "rise_time_s", "dclipid", "/") + " s vs " +
                               ReportedAxes("step", "rise_time_s", "cascade", "/") +
                               " s; 0.50 s faster on average)",  // the average: the paper's words
                           "Fig. 8a-c", *d, *c, &ControllerResults::step,
                           [](const ControllerResults& r, int i) { return (*r.step.figures.step)[i].rise_time_s; }, 2,
                           "s"));
  {
    double reported_d = 0.0, reported_c = 0.0;
    for (const char* axis : {"x", "y", "z"}) {
      reported_d += ReportedValue("step", "oscillation_count", axis, "dclipid");
      reported_c += ReportedValue("step", "oscillation_count", axis, "cascade");
    }
    Claim claim{"step_oscillations",
                "DCLIPID oscillates less: " + Num(reported_d, 0) + " oscillations in total against the cascade's " +
                    Num(reported_c, 0),
                "Fig. 8a-c", "", ""};
    int total_d = 0, total_c = 0;
    for (int i = 0; i < 3; ++i) {
      total_d += (*d->step.figures.step)[i].oscillation_count;
      total_c += (*c->step.figures.step)[i].oscillation_count;
    }
    claim.simulated = "DCLIPID " + std::to_string(total_d) + ", cascade " + std::to_string(total_c);
    claim.verdict = total_d < total_c ? "yes" : "no";
    claims.push_back(claim);
  }
  claims.push_back(PerAxis("sine_delay",
                           "DCLIPID lags the sine less on x, y, z (" + ReportedAxes("sine", "delay_s", "dclipid", "/") +
                               " s vs " + ReportedAxes("sine", "delay_s", "cascade", "/") + " s)",
                           "Fig. 8d-f",
                           *d, *c, &ControllerResults::sine,
                           [](const ControllerResults& r, int i) { return (*r.sine.figures.sine)[i].delay_s; }, 2, "s"));
  claims.push_back(PerAxis("sine_max_error",
                           "DCLIPID tracks the sine with a smaller max error on x, y, z (" +
                               ReportedAxes("sine", "max_error_m", "dclipid", "/") + " vs " +
                               ReportedAxes("sine", "max_error_m", "cascade", "/") +
                               "; 0.056 smaller on average)",  // the average: the paper's words
                           "Fig. 8d-f", *d, *c, &ControllerResults::sine,
                           [](const ControllerResults& r, int i) { return (*r.sine.figures.sine)[i].max_error_m; }, 3,
                           "m"));
  {
    double reported_ratio[3];
    for (int i = 0; i < 3; ++i) {
      const char* axis = i == 0 ? "x" : i == 1 ? "y" : "z";
      reported_ratio[i] = ReportedValue("hover", "max_error_level1_m", axis, "dclipid") /
                          ReportedValue("hover", "max_error_level1_m", axis, "cascade");
    }
    Claim claim{"hover_level1_ranking",
                "level 1 (1 m/s): DCLIPID < cascade < PID on x, y, z: (" +
                    ReportedAxes("hover", "max_error_level1_m", "dclipid", ", ") + ") < (" +
                    ReportedAxes("hover", "max_error_level1_m", "cascade", ", ") + ") < (" +
                    ReportedAxes("hover", "max_error_level1_m", "pid", ", ") +
                    ") m; DCLIPID/cascade = " + Triple(reported_ratio, 2),
                "Table 4", "", ""};
    int held = 0;
    double ratio[3];
    for (int i = 0; i < 3; ++i) {
      const double a = LevelMax(*d, 0, i), b = LevelMax(*c, 0, i), e = LevelMax(*p, 0, i);
      if (Less(a, b, 3) && Less(b, e, 3)) ++held;
      ratio[i] = a / b;
    }
    claim.simulated = "DCLIPID " + LevelText(*d, 0) + ", cascade " + LevelText(*c, 0) + ", PID " + LevelText(*p, 0) +
                      "; DCLIPID/cascade = " + Triple(ratio, 2);
    claim.verdict = Verdict(held, 3);
    claims.push_back(claim);
  }
  {
    Claim claim{"hover_level2",
                "level 2 (2.5 m/s): DCLIPID < cascade on x, y, z: (" +
                    ReportedAxes("hover", "max_error_level2_m", "dclipid", ", ") + ") vs (" +
                    ReportedAxes("hover", "max_error_level2_m", "cascade", ", ") + ") m",
                "Table 4", "", ""};
    int held = 0;
    double ratio[3];
    for (int i = 0; i < 3; ++i) {
      const double a = LevelMax(*d, 1, i), b = LevelMax(*c, 1, i);
      if (Less(a, b, 3)) ++held;
      ratio[i] = a / b;
    }
    claim.simulated = "DCLIPID " + LevelText(*d, 1) + ", cascade " + LevelText(*c, 1) +
                      "; DCLIPID/cascade = " + Triple(ratio, 2);
    claim.verdict = Verdict(held, 3);
    claims.push_back(claim);
  }
  {
    Claim claim{"hover_level2_pid", "level 2 (2.5 m/s): the conventional PID starts to shake, the drone lands",
                "Table 4", "", ""};
    const SimulationResult& r = p->hover.figures.result;
    claim.simulated = "PID " + (DivergedBy(*p, 90.0) ? Diverged(p->hover) : "keeps hovering, max error " + LevelText(*p, 1));
    // It has to hold level 1 and fail in level 2; failing already in level 1 is only part of the claim.
    claim.verdict = !DivergedBy(*p, 90.0) ? "no" : (r.end_time_s >= 40.0 ? "yes" : "partly");
    if (claim.verdict == "partly") claim.simulated += " (already in level 1)";
    claims.push_back(claim);
  }
  {
    Claim claim{"hover_level3",
                "level 3 (3.6 m/s): the cascade PID starts to shake and lands; DCLIPID keeps hovering (" +
                    ReportedAxes("hover", "max_error_level3_m", "dclipid", ", ") + " m, Y starting to diverge)",
                "Table 4, Conclusion (3)", "", ""};
    const SimulationResult& r = c->hover.figures.result;
    const bool cascade_fails = r.diverged() && r.end_time_s >= 90.0;
    const bool dclipid_holds = !d->hover.figures.result.diverged();
    claim.simulated = "cascade " + (r.diverged() ? Diverged(c->hover) : "keeps hovering, max error " + LevelText(*c, 2)) +
                      "; DCLIPID " + (dclipid_holds ? "keeps hovering, max error " + LevelText(*d, 2) : Diverged(d->hover));
    claim.verdict = cascade_fails && dclipid_holds ? "yes" : (cascade_fails || dclipid_holds ? "partly" : "no");
    claims.push_back(claim);
  }
  auto arrival = [](const ControllerResults& r) {
    return r.waypoint.figures.arrival && !r.waypoint.figures.result.diverged() ? r.waypoint.figures.arrival->arrival_time_s
                                                                              : NAN;
  };
  auto less = [](double a, double b, int decimals) { return Less(a, b, decimals); };
  auto when = [](const ControllerResults& r, const std::string& text) {
    return r.waypoint.figures.result.diverged() ? Diverged(r.waypoint) : text;
  };
  {
    Claim claim{"waypoint_arrival",
                "DCLIPID reaches (5, 5, 5) m first, then the cascade, then the PID: " +
                    ReportedText("waypoint", "arrival_time_s", "", "dclipid") + " < " +
                    ReportedText("waypoint", "arrival_time_s", "", "cascade") + " < " +
                    ReportedText("waypoint", "arrival_time_s", "", "pid") + " s",
                "Fig. 11", "", ""};
    const double a = arrival(*d), b = arrival(*c), e = arrival(*p);
    claim.simulated = "DCLIPID " + when(*d, Num(a, 1) + " s") + ", cascade " + when(*c, Num(b, 1) + " s") + ", PID " +
                      when(*p, Num(e, 1) + " s");
    const int held = less(a, b, 1) + less(b, e, 1) + less(a, e, 1);
    claim.verdict = Verdict(held, 3);
    claims.push_back(claim);
  }
  {
    Claim claim{"waypoint_band",
                "after arrival the error band is smallest for DCLIPID and largest for the PID: " +
                    ReportedText("waypoint", "error_band_m", "", "dclipid") + " < " +
                    ReportedText("waypoint", "error_band_m", "", "cascade") + " < " +
                    ReportedText("waypoint", "error_band_m", "", "pid") + " m",
                "Fig. 11", "", ""};
    auto band = [&](const ControllerResults& r) {
      return when(r, Num(r.band.min_m, 2) + "-" + Num(r.band.max_m, 2) + " m");
    };
    auto top = [](const ControllerResults& r) { return r.waypoint.figures.result.diverged() ? NAN : r.band.max_m; };
    const double a = top(*d), b = top(*c), e = top(*p);
    claim.simulated = "DCLIPID " + band(*d) + ", cascade " + band(*c) + ", PID " + band(*p);
    claim.verdict = Verdict(less(a, b, 2) + less(b, e, 2) + less(a, e, 2), 3);
    claims.push_back(claim);
  }
  {
    Claim claim{"waypoint_error_reduction",
                "the trajectory error of DCLIPID is smaller than the cascade's on X, Y, Z (by " +
                    ReportedAxes("waypoint", "error_reduction_m", "dclipid", ", ") + " m)",
                "Abstract, Conclusion (3)", "", ""};
    double reduction[3];
    int held = 0;
    for (int i = 0; i < 3; ++i) {
      reduction[i] = c->band.max_axis_error_m[i] - d->band.max_axis_error_m[i];
      if (reduction[i] > 0.0) ++held;
    }
    claim.simulated = c->waypoint.figures.result.diverged() || d->waypoint.figures.result.diverged()
                          ? "cascade " + when(*c, "completed") + ", DCLIPID " + when(*d, "completed")
                          : "cascade - DCLIPID max |error| after arrival = " + Triple(reduction, 3) + " m";
    claim.verdict = Verdict(held, 3);
    claims.push_back(claim);
  }
  return claims;
}

void PrintClaims(std::ostream& out, const std::vector<Claim>& claims, const std::string& title) {
  out << title << "\n";
  for (const Claim& c : claims) {
    std::string verdict = c.verdict;
    verdict.resize(7, ' ');
    out << "  " << verdict << c.statement << " [" << c.source << "]\n"
        << "         sim: " << c.simulated << "\n";
  }
  out << "\n";
}

std::string ClaimsCsv(const std::vector<Claim>& claims) {
  auto field = [](const std::string& text) {
    std::string quoted = "\"";
    for (const char ch : text) {
      quoted += ch;
      if (ch == '"') quoted += '"';
    }
    return quoted + "\"";
  };
  std::string csv = "claim,source,paper,simulated,reproduces\n";
  for (const Claim& c : claims) {
    csv += c.id + "," + field(c.source) + "," + field(c.statement) + "," + field(c.simulated) + "," + c.verdict + "\n";
  }
  return csv;
}

void WriteClaimsJson(JsonWriter& j, const std::vector<Claim>& claims) {
  j.BeginArray();
  for (const Claim& c : claims) {
    j.BeginObject().Field("id", c.id).Field("paper", c.statement).Field("source", c.source);
    j.Field("simulated", c.simulated).Field("reproduces", c.verdict).EndObject();
  }
  j.EndArray();
}

}  // namespace quadtune
