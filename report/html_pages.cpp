#include "report/html_pages.hpp"

#include <cmath>

#include "core/format.hpp"
#include "io/manifest.hpp"
#include "io/number_text.hpp"
#include "io/sha256.hpp"
#include "report/html_report.hpp"

namespace quadtune {
namespace {

std::string Number(double v) { return std::isfinite(v) ? Format("%.6g", v) : ShortestText(v); }

std::string Change(double initial, double tuned) {
  if (initial == tuned) return "=";
  if (!(std::isfinite(initial) && std::isfinite(tuned)) || initial == 0.0) return "";
  return Format("%+.1f %%", 100.0 * (tuned - initial) / std::abs(initial));
}

void AddFigures(HtmlReport& html, const std::vector<HtmlFigure>& figures) {
  if (figures.empty()) return;
  html.AddSection("Figures");
  for (const HtmlFigure& f : figures) html.AddFigure(f.caption, f.svg);
}

// What a manifest records of a run that has none: the inputs with the SHA-256 of their bytes and the program.
void AddProvenance(HtmlReport& html, const std::vector<HtmlInput>& inputs) {
  html.AddSection("Provenance");
  std::vector<std::vector<std::string>> rows;
  for (const HtmlInput& in : inputs) {
    std::string hash;
    try {
      hash = FileSha256Hex(in.path);
    } catch (const std::exception&) {
      hash = "(not readable)";
    }
    rows.push_back({in.role, in.path.string(), hash});
  }
  if (!rows.empty()) html.AddTable("the inputs", {"role", "file", "SHA-256"}, rows);
  html.AddSummary({{"quadtune", QuadtuneVersion() + " (git " + GitDescribe() + ")"},
                   {"compiler", CompilerDescription() + ", " + BuildType()}});
}

}  // namespace

std::string TuneHtml(const TuneReport& r, const TunerSummary& summary, const std::string& command_line,
                     const std::vector<HtmlFigure>& figures, const std::string& gains_yaml,
                     const std::string& manifest_yaml) {
  HtmlReport html("quadtune tune: " + r.problem_name + " (" + r.family + " on " + r.airframe_name + ")", command_line);
  html.AddSection("Summary");
  std::vector<std::pair<std::string, std::string>> items = {
      {"problem", r.problem_name + " (" + r.problem_file + ")"},
      {"airframe", r.airframe_name + " (" + r.airframe_file + ")"},
      {"controller", r.family + ", initial gains " + r.initial_gains_file},
      {"firmware", r.firmware},
      {"cost", Number(summary.initial_cost) + " -> " + Number(summary.best_cost) + " (" +
                   Change(summary.initial_cost, summary.best_cost) + ")"},
      {"evaluations", std::to_string(summary.evaluations) + " in " + Format("%.1f s", summary.wall_time_s)},
      {"feasible", summary.best_violation <= 1e-6 ? "yes" : "no (violation " + Number(summary.best_violation) + ")"},
      {"tuned gains fly every run", r.check.flies() ? "yes" : "no: " + std::to_string(r.check.diverged.size()) +
                                                                 " runs diverge"}};
  if (r.check.margins.enabled) items.push_back({"margin limits (full sweep)", r.check.margins.hold() ? "met" : "NOT met"});
  if (r.resumed) items.push_back({"resumed", std::to_string(r.resumed_evaluations) + " evaluations from the checkpoint"});
  if (r.interrupted) items.push_back({"interrupted", "yes: the best point found before the stop"});
  html.AddSummary(items);
  if (!r.description.empty()) html.AddParagraph(r.description);
  for (const std::string& note : r.notes) html.AddParagraph("note: " + note);
  for (const std::string& d : r.check.diverged) html.AddParagraph("diverges: " + d);
  for (const std::string& v : r.check.margins.violations) html.AddParagraph("margin limit broken: " + v);

  html.AddSection("Parameters");
  std::vector<std::vector<std::string>> rows;
  for (const ParameterRow& p : r.parameters) {
    rows.push_back({p.name, p.unit, p.leader.empty() ? Number(p.lower) : "tied to " + p.leader,
                    p.leader.empty() ? Number(p.upper) : "", p.log_scale ? "log" : "linear", Number(p.initial),
                    Number(p.tuned), Change(p.initial, p.tuned)});
  }
  html.AddTable("the searched parameters", {"parameter", "unit", "lower", "upper", "scale", "initial", "tuned", "change"},
                rows, {false, false, true, true, false, true, true, true});
  if (!r.firmware_values.empty()) {
    rows.clear();
    for (const FirmwareRow& f : r.firmware_values) {
      rows.push_back({f.name, f.unit, Number(f.initial), Number(f.tuned), Number(f.min), Number(f.max)});
    }
    html.AddTable("the " + r.firmware + " parameters export writes", {"parameter", "unit", "initial", "tuned", "min", "max"},
                  rows, {false, false, true, true, true, true});
  }

  html.AddSection("Before and after");
  rows.clear();
  for (const MetricRow& m : r.before_after) {
    rows.push_back({m.scenario, m.metric, m.axis, m.unit, Number(m.initial), Number(m.tuned), Change(m.initial, m.tuned)});
  }
  html.AddTable("every figure of every scenario on the nominal airframe, initial vs tuned gains (before_after.csv)",
                {"scenario", "metric", "axis", "unit", "initial", "tuned", "change"}, rows,
                {false, false, false, false, true, true, true});
  if (!r.check.responses.empty()) {
    html.AddSection("Loop margins");
    rows.clear();
    auto margins = [](const LoopMargins& m) -> std::vector<std::string> {
      if (!m.valid) return {"not measured", "", ""};
      return {Format("%.1f", m.gain_margin_db), Format("%.1f", m.phase_margin_deg), Format("%.2f", m.peak_sensitivity)};
    };
    for (const LoopResponses& l : r.check.responses) {
      std::vector<std::string> row = {LoopName(l.loop), l.full_sweep ? "full" : "coarse"};
      for (const std::string& cell : margins(l.initial)) row.push_back(cell);
      for (const std::string& cell : margins(l.tuned)) row.push_back(cell);
      rows.push_back(std::move(row));
    }
    html.AddTable("gain margin GM [dB], phase margin PM [deg] and peak sensitivity Ms at hover, initial vs tuned "
                  "(inf: no crossover in the swept range; the Bode and Nyquist figures below)",
                  {"loop", "sweep", "GM initial", "PM initial", "Ms initial", "GM tuned", "PM tuned", "Ms tuned"}, rows,
                  {false, false, true, true, true, true, true, true});
  }
  AddFigures(html, figures);
  html.AddSection("Files");
  html.AddParagraph("gains.yaml");
  html.AddPreformatted(gains_yaml);
  html.AddParagraph("manifest.yaml");
  html.AddPreformatted(manifest_yaml);
  return html.Render();
}

std::string CompareHtml(const std::string& command_line, const std::vector<HtmlInput>& inputs,
                        const std::vector<Table>& tables,
                        const std::vector<std::pair<std::string, const std::vector<Claim>*>>& claims,
                        const std::vector<HtmlFigure>& figures, const std::string& report_text) {
  HtmlReport html("quadtune compare: DCLIPID, cascade PID and PID beside the paper's numbers", command_line);
  html.AddSection("Tables");
  for (const Table& t : tables) {
    std::vector<std::string> header = {"metric", "axis", "unit"};
    std::vector<bool> numeric = {false, false, false};
    for (const TableColumn& c : t.columns) {
      header.push_back(c.header);
      numeric.push_back(true);
    }
    header.push_back("best");
    numeric.push_back(false);
    std::vector<std::vector<std::string>> rows;
    for (const TableRow& row : t.rows) {
      std::vector<std::string> cells = {row.label, row.axis, row.unit};
      for (const TableCell& c : row.cells) cells.push_back(CellText(c, row.decimals));
      cells.push_back(row.best);
      rows.push_back(std::move(cells));
    }
    html.AddTable(t.title, header, rows, numeric);
    for (const std::string& note : t.notes) html.AddParagraph(note);
  }
  html.AddSection("The paper's claims");
  for (const auto& [title, list] : claims) {
    std::vector<std::vector<std::string>> rows;
    for (const Claim& c : *list) rows.push_back({c.verdict, c.statement, c.source, c.simulated});
    html.AddTable(title, {"reproduces", "claim", "source", "simulated"}, rows);
  }
  AddFigures(html, figures);
  html.AddSection("Report");
  html.AddPreformatted(report_text);
  AddProvenance(html, inputs);
  return html.Render();
}

std::string PageHtml(const HtmlPage& page) {
  HtmlReport html(page.title, page.command_line);
  html.AddSection("Summary");
  html.AddSummary(page.summary);
  for (const std::string& note : page.notes) html.AddParagraph(note);
  if (!page.tables.empty()) {
    html.AddSection("Tables");
    for (const HtmlTable& t : page.tables) html.AddTable(t.caption, t.header, t.rows, t.numeric);
  }
  AddFigures(html, page.figures);
  if (!page.texts.empty()) {
    html.AddSection("Files");
    for (const HtmlText& t : page.texts) {
      html.AddParagraph(t.heading);
      html.AddPreformatted(t.text);
    }
  }
  AddProvenance(html, page.inputs);
  return html.Render();
}

}  // namespace quadtune
