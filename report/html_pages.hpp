// The report.html of each command (report/html_report builds the page): what the run was, every table it
// printed or wrote, every figure it drew, and what it wrote (manifest, gains, airframe or motor files).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "report/compare_tables.hpp"
#include "report/tune_report.hpp"
#include "study/claims.hpp"

namespace quadtune {

/// An input file of a run, shown with the SHA-256 of its bytes (what a manifest would record).
struct HtmlInput {
  std::string role;  ///< e.g. "gains", "airframe", "log"
  std::filesystem::path path;
};

/// One figure of a page: its caption and the SVG text gnuplot drew.
struct HtmlFigure {
  std::string caption;
  std::string svg;
};

/// tune: the summary of the search, the parameters (bounds, initial, tuned), the firmware's values, the
/// before/after figures, the margin check, the figures, then gains.yaml and manifest.yaml as written.
[[nodiscard]] std::string TuneHtml(const TuneReport& report, const TunerSummary& summary,
                                   const std::string& command_line, const std::vector<HtmlFigure>& figures,
                                   const std::string& gains_yaml, const std::string& manifest_yaml);

/// compare: every table, the claims, the figures, the text report, and the inputs and program (provenance).
[[nodiscard]] std::string CompareHtml(const std::string& command_line, const std::vector<HtmlInput>& inputs,
                                      const std::vector<Table>& tables,
                                      const std::vector<std::pair<std::string, const std::vector<Claim>*>>& claims,
                                      const std::vector<HtmlFigure>& figures, const std::string& report_text);

/// A page of a command with a summary, tables and figures, and files shown as text (analyze, identify).
struct HtmlTable {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric;  ///< per column; {} = none
};
struct HtmlText {
  std::string heading;  ///< e.g. "motor.yaml"
  std::string text;
};
struct HtmlPage {
  std::string title, command_line;
  std::vector<std::pair<std::string, std::string>> summary;
  std::vector<std::string> notes;  ///< paragraphs after the summary (warnings, how to read the page)
  std::vector<HtmlTable> tables;
  std::vector<HtmlFigure> figures;
  std::vector<HtmlText> texts;
  std::vector<HtmlInput> inputs;  ///< listed with their SHA-256 under "Provenance", beside the program
};
[[nodiscard]] std::string PageHtml(const HtmlPage& page);

}  // namespace quadtune
