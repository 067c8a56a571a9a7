// report.html: one self-contained HTML page per run — a title and the command line, key/value summaries,
// tables, figures (gnuplot SVG inlined) and preformatted text (a manifest, a YAML), in sections listed in a
// table of contents. Inline CSS only: no script, no font, no link or reference outside the file, so that it
// reads the same offline, without JavaScript and on paper. Text is HTML-escaped and made valid UTF-8.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace quadtune {

class HtmlReport {
 public:
  /// `subtitle` is shown as code under the title: the command line of the run ("" = none).
  explicit HtmlReport(std::string title, std::string subtitle = "");

  /// Starts a new section (listed in the table of contents); what follows belongs to it.
  void AddSection(const std::string& heading);
  void AddParagraph(const std::string& text);
  /// Text shown as it is, in a monospace block (a manifest, a YAML file).
  void AddPreformatted(const std::string& text);
  /// A key/value list, e.g. {"best cost", "0.0123"}, {"evaluations", "400"}.
  void AddSummary(const std::vector<std::pair<std::string, std::string>>& items);

  /// A numbered table. `numeric_columns[i]` right-aligns column i with tabular digits; {} = none numeric.
  /// Throws std::invalid_argument (naming the table) if a row or `numeric_columns` does not have one entry
  /// per header column.
  void AddTable(const std::string& caption, const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows, const std::vector<bool>& numeric_columns = {});

  /// A numbered figure: `svg_text` (as gnuplot's svg terminal writes it) inlined, its XML prolog and
  /// DOCTYPE dropped, scaled to the page width, its ids made unique in the page. Throws
  /// std::invalid_argument naming the figure if there is no <svg> element, or if it has a script, an event
  /// attribute (on…=), a foreignObject or a reference outside itself (href, src or url() not starting
  /// with '#'): gnuplot adds scripts and event handlers with `set terminal svg mouse`, so plot without it.
  void AddFigure(const std::string& caption, const std::string& svg_text);
  /// AddFigure with the text of the SVG file at `path`; also throws std::invalid_argument if it cannot be read.
  void AddFigureFile(const std::string& caption, const std::filesystem::path& path);

  /// The whole page. A report of a few gnuplot figures is some tens of kB: every plotted point is text.
  [[nodiscard]] std::string Render() const;

 private:
  std::string title_, subtitle_;
  std::vector<std::string> section_ids_, section_headings_;
  std::string body_;  // the rendered blocks, in order
  int tables_ = 0, figures_ = 0;
};

/// `text` as HTML character data or attribute value: valid UTF-8, & < > " ' escaped, and control characters
/// other than tab and line breaks (not allowed in HTML) replaced by U+FFFD.
std::string HtmlEscaped(const std::string& text);

/// The <svg> element of `svg_text` made safe to inline as figure `figure_number` (what AddFigure does with
/// it); `name` is used in the error message. Exposed for the tests.
std::string InlineSvg(const std::string& svg_text, int figure_number, const std::string& name);

}  // namespace quadtune
