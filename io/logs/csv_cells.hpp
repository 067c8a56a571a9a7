// The one CSV cell splitter of quadtune's readers (motor logs, command CSVs, blackbox extracts): RFC 4180
// quoting (a cell in double quotes may hold commas, and "" for a quote), blanks (space, tab, CR) around cells
// dropped, a trailing comma giving a last empty cell. Zero-copy: cells are views into the line.
// In io/logs/ (which stands alone) so that the flight-log readers and io/'s readers share it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune {

inline bool IsCsvBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

inline std::string_view TrimCsvBlanks(std::string_view text) {
  while (!text.empty() && IsCsvBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsCsvBlank(text.back())) text.remove_suffix(1);
  return text;
}

struct CsvCell {
  std::size_t index;      ///< 0-based cell number
  std::string_view text;  ///< trimmed; a quoted cell's text between its quotes, "" still doubled
  bool quoted;
  std::size_t start;      ///< 0-based offset in the line where the cell begins (after the comma)
};

struct CsvLineSplit {
  std::size_t cells = 0;
  bool bad_quote = false;  ///< a quote left open, or text after a closing quote
};

/// Calls on_cell(const CsvCell&) for each cell of `line`, in order.
template <class OnCell>
CsvLineSplit ForEachCsvCell(std::string_view line, OnCell&& on_cell) {
  CsvLineSplit split;
  const std::size_t n = line.size();
  std::size_t pos = 0;
  for (;;) {
    const std::size_t start = pos;
    while (pos < n && IsCsvBlank(line[pos])) ++pos;
    std::string_view cell;
    bool quoted = false;
    if (pos < n && line[pos] == '"') {
      quoted = true;
      std::size_t close = pos + 1;
      for (;;) {
        close = line.find('"', close);
        if (close == std::string_view::npos || close + 1 >= n || line[close + 1] != '"') break;
        close += 2;
      }
      if (close == std::string_view::npos) {
        split.bad_quote = true;
        close = n;
      }
      cell = line.substr(pos + 1, close - pos - 1);
      pos = close + 1 < n ? close + 1 : n;
      while (pos < n && IsCsvBlank(line[pos])) ++pos;
      if (pos < n && line[pos] != ',') {
        split.bad_quote = true;
        const std::size_t comma = line.find(',', pos);
        pos = comma < n ? comma : n;
      }
    } else {
      const std::size_t found = line.find(',', pos);
      const std::size_t comma = found < n ? found : n;
      cell = TrimCsvBlanks(line.substr(pos, comma - pos));
      pos = comma;
    }
    on_cell(CsvCell{.index = split.cells, .text = cell, .quoted = quoted, .start = start});
    ++split.cells;
    if (pos >= n) break;
    ++pos;  // past the comma
  }
  return split;
}

/// A cell's text with "" inside quotes made one quote, trimmed again (" a " in quotes is "a").
inline std::string CsvCellText(const CsvCell& cell) {
  if (!cell.quoted) return std::string(cell.text);
  std::string text;
  text.reserve(cell.text.size());
  for (std::size_t i = 0; i < cell.text.size(); ++i) {
    text += cell.text[i];
    if (cell.text[i] == '"' && i + 1 < cell.text.size() && cell.text[i + 1] == '"') ++i;
  }
  return std::string(TrimCsvBlanks(text));
}

/// The cells of a line (a header, or a row read as text), as CsvCellText gives them; `bad_quote` (when given)
/// tells whether the quoting was broken.
inline std::vector<std::string> SplitCsvCells(std::string_view line, bool* bad_quote = nullptr) {
  std::vector<std::string> cells;
  const CsvLineSplit split = ForEachCsvCell(line, [&](const CsvCell& cell) { cells.push_back(CsvCellText(cell)); });
  if (bad_quote != nullptr) *bad_quote = split.bad_quote;
  return cells;
}

}  // namespace quadtune
