#include "report/html_report.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "io/manifest.hpp"
#include "io/utf8.hpp"

namespace quadtune {
namespace {

// Generic font families only (a named web font would be a fetch); numbers in tables line up with tabular
// digits; the SVG background is white because gnuplot's is transparent and its axes are black.
constexpr const char* kCss = R"css(
:root { color-scheme: light; }
body { font-family: system-ui, sans-serif; line-height: 1.45; color: #1a1a1a; background: #fff;
       max-width: 60rem; margin: 1.5rem auto; padding: 0 1rem; }
h1 { font-size: 1.6rem; margin: 0 0 .3rem; }
h2 { font-size: 1.25rem; margin: 1.8rem 0 .6rem; border-bottom: 1px solid #ddd; padding-bottom: .2rem; }
code, pre { font-family: ui-monospace, monospace; font-size: .9rem; }
.command { color: #444; overflow-wrap: anywhere; }
nav.toc { background: #f6f6f6; padding: .4rem 1rem; }
nav.toc h2 { border: 0; margin: .4rem 0; font-size: 1rem; }
nav.toc ol { margin: .2rem 0 .4rem; }
a { color: #0645ad; }
dl.summary { display: grid; grid-template-columns: max-content auto; gap: .15rem 1.2rem; }
dl.summary dt { font-weight: 600; }
dl.summary dd { margin: 0; overflow-wrap: anywhere; }
.table-wrap { overflow-x: auto; margin: .6rem 0 1.2rem; }
table { border-collapse: collapse; }
caption { text-align: left; font-weight: 600; padding: .3rem 0; }
th, td { border-bottom: 1px solid #ccc; padding: .2rem .7rem; text-align: left; vertical-align: top; }
th { border-bottom: 2px solid #888; }
.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
figure { margin: 1rem 0 1.4rem; }
figure svg { display: block; width: 100%; height: auto; background: #fff; }
figcaption { font-size: .95rem; color: #333; margin-top: .3rem; }
pre { background: #f6f6f6; padding: .6rem .8rem; white-space: pre-wrap; overflow-wrap: anywhere; }
@page { margin: 15mm; }
@media print {
  body { max-width: none; margin: 0; padding: 0; font-size: 10pt; }
  a { color: inherit; text-decoration: none; }
  nav.toc, pre { background: none; border: 1px solid #ccc; }
  figure, table, dl, pre { break-inside: avoid; }
  h2 { break-after: avoid; }
  .table-wrap { overflow: visible; }
}
)css";

// The browser enforces what AddFigure checks: nothing may be fetched and no script may run, even if
// something slipped through.
constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; style-src 'unsafe-inline'; base-uri 'none'; form-action 'none'";

std::string Lower(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower;
}

bool StartsWith(std::string_view text, std::string_view prefix) { return text.substr(0, prefix.size()) == prefix; }

// What an attribute name may be made of in what gnuplot writes (letters, digits, xlink:href, stroke-width).
constexpr const char* kNameCharacters = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789:_.-";

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f'; }

// "s2-step-responses": the section's number keeps ids unique; the words keep links readable.
std::string SectionId(int number, const std::string& heading) {
  std::string slug;
  for (const char c : heading) {
    if (std::isalnum(static_cast<unsigned char>(c)) && static_cast<unsigned char>(c) < 0x80) {
      slug += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!slug.empty() && slug.back() != '-') {
      slug += '-';
    }
    if (slug.size() >= 40) break;
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  return "s" + std::to_string(number) + (slug.empty() ? "" : "-" + slug);
}

// Inlines one SVG element by element. Checks the markup, not a rendering: what it refuses is what could
// run (script, event attributes, javascript: URLs) or fetch (any href, src or url() not inside the SVG).
class SvgInliner {
 public:
  SvgInliner(std::string_view svg, int figure_number, const std::string& name)
      : svg_(svg), prefix_("f" + std::to_string(figure_number) + "-"), name_(name) {}

  std::string Run() {
    std::size_t i = 0;
    while (i < svg_.size()) {
      if (svg_[i] != '<') {
        const std::size_t next = std::min(svg_.find('<', i), svg_.size());
        Text(svg_.substr(i, next - i));
        i = next;
      } else if (StartsWith(svg_.substr(i), "<!--")) {
        i = After(i, "-->");  // comments dropped: nothing to show, and smaller
      } else if (StartsWith(svg_.substr(i), "<![CDATA[")) {
        const std::size_t end = After(i, "]]>");
        Text(svg_.substr(i, end - i));
        i = end;
      } else if (StartsWith(svg_.substr(i), "<?") || StartsWith(svg_.substr(i), "<!")) {
        i = After(i, ">");  // a processing instruction or a DOCTYPE inside: meaningless in HTML
      } else {
        i = Tag(i);
      }
    }
    return out_;
  }

 private:
  [[noreturn]] void Refuse(const std::string& what) const {
    throw std::invalid_argument("figure '" + name_ + "': the SVG has " + what +
                                "; a report runs no script and fetches nothing");
  }
  [[noreturn]] void RefuseScript(const std::string& what) const {
    Refuse(what + " (gnuplot's 'set terminal svg mouse' adds scripts and event handlers: plot without 'mouse')");
  }

  std::size_t After(std::size_t at, std::string_view end) const {
    const std::size_t found = svg_.find(end, at);
    if (found == std::string_view::npos) {
      throw std::invalid_argument("figure '" + name_ + "': the SVG is cut short (no '" + std::string(end) + "')");
    }
    return found + end.size();
  }

  void Text(std::string_view text) {
    // A stylesheet inside the SVG may fetch through url() or @import.
    if (in_style_) {
      CheckCss(text, "<style>");
      if (text.find('\\') != std::string_view::npos || text.find('&') != std::string_view::npos) {
        Refuse("a CSS escape or character reference in <style>");
      }
    }
    out_ += text;
  }

  void CheckCss(std::string_view css, const std::string& where) {
    const std::string lower = Lower(css);
    if (lower.find("@import") != std::string::npos) Refuse("an @import in " + where);
    for (std::size_t at = lower.find("url("); at != std::string::npos; at = lower.find("url(", at + 4)) {
      std::size_t target = at + 4;
      while (target < lower.size() && (IsSpace(lower[target]) || lower[target] == '\'' || lower[target] == '"')) {
        ++target;
      }
      if (target >= lower.size() || lower[target] != '#') {
        Refuse("a reference outside itself in " + where + ": " + std::string(css.substr(at, 60)));
      }
    }
  }

  // url(#x) → url(#f1-x), after CheckCss.
  std::string PrefixUrls(std::string value) const {
    for (std::size_t at = value.find('#'); at != std::string::npos; at = value.find('#', at + 1 + prefix_.size())) {
      const std::size_t open = value.rfind("url(", at);
      if (open != std::string::npos && value.find(')', open) > at) value.insert(at + 1, prefix_);
    }
    return value;
  }

  // One start or end tag from `at` (its '<'); returns the index after its '>'.
  std::size_t Tag(std::size_t at) {
    std::size_t i = at + 1;
    const bool closing = i < svg_.size() && svg_[i] == '/';
    if (closing) ++i;
    const std::size_t name_start = i;
    while (i < svg_.size() && !IsSpace(svg_[i]) && svg_[i] != '>' && svg_[i] != '/') ++i;
    const std::string name(svg_.substr(name_start, i - name_start));
    std::string local = Lower(name);
    if (const std::size_t colon = local.find(':'); colon != std::string::npos) local.erase(0, colon + 1);
    if (local == "script") RefuseScript("a <script> element");
    if (local == "foreignobject") Refuse("a <foreignObject> element (HTML inside the figure)");
    if (closing) {
      if (local == "style") in_style_ = false;
      const std::size_t end = After(i, ">");
      out_ += svg_.substr(at, end - at);
      return end;
    }
    out_ += "<" + name;
    const bool is_root = !seen_root_;
    seen_root_ = true;
    bool has_view_box = false;
    std::string width, height;
    while (true) {
      while (i < svg_.size() && IsSpace(svg_[i])) ++i;
      if (i >= svg_.size()) After(i, ">");  // throws: cut short
      if (svg_[i] == '>' || StartsWith(svg_.substr(i), "/>")) break;
      const std::size_t attribute_start = i;
      while (i < svg_.size() && !IsSpace(svg_[i]) && svg_[i] != '=' && svg_[i] != '>' && svg_[i] != '/') ++i;
      const std::string attribute(svg_.substr(attribute_start, i - attribute_start));
      if (attribute.empty() || attribute.find_first_not_of(kNameCharacters) != std::string::npos) {
        throw std::invalid_argument("figure '" + name_ + "': the SVG is malformed near '" +
                                    std::string(svg_.substr(at, std::min<std::size_t>(i - at + 10, 60))) + "'");
      }
      while (i < svg_.size() && IsSpace(svg_[i])) ++i;
      std::string value;
      bool has_value = false;
      if (i < svg_.size() && svg_[i] == '=') {
        has_value = true;
        ++i;
        while (i < svg_.size() && IsSpace(svg_[i])) ++i;
        if (i < svg_.size() && (svg_[i] == '"' || svg_[i] == '\'')) {
          const char quote = svg_[i];
          const std::size_t end = After(i + 1, std::string_view(&quote, 1));
          value = std::string(svg_.substr(i + 1, end - i - 2));
          i = end;
        } else {
          const std::size_t value_start = i;
          while (i < svg_.size() && !IsSpace(svg_[i]) && svg_[i] != '>') ++i;
          value = std::string(svg_.substr(value_start, i - value_start));
        }
      }
      out_ += " " + Attribute(attribute, value, has_value);
      const std::string lower = Lower(attribute);
      if (lower == "viewbox") has_view_box = true;
      if (lower == "width") width = value;
      if (lower == "height") height = value;
    }
    // Without a viewBox an SVG does not scale with its width: give it the one its size implies.
    if (is_root && !has_view_box && IsPlainNumber(width) && IsPlainNumber(height)) {
      out_ += " viewBox=\"0 0 " + StripPx(width) + " " + StripPx(height) + "\"";
    }
    if (local == "style" && svg_[i] == '>') in_style_ = true;
    const std::size_t end = After(i, ">");
    out_ += svg_.substr(i, end - i);
    return end;
  }

  std::string Attribute(const std::string& attribute, const std::string& value, bool has_value) {
    const std::string lower = Lower(attribute);
    const std::string shown = attribute + "=\"" + value.substr(0, 60) + "\"";
    if (StartsWith(lower, "on")) RefuseScript("an event attribute " + shown);
    if (Lower(value).find("javascript:") != std::string::npos) Refuse("a javascript: URL in " + shown);
    // The browser decodes character references in values, and CSS escapes in styles, after this check
    // has looked: neither may hide a url( or a scheme from it. gnuplot writes neither.
    if (value.find('\\') != std::string::npos) Refuse("a backslash (a CSS escape) in " + shown);
    for (std::size_t amp = value.find('&'); amp != std::string::npos; amp = value.find('&', amp + 1)) {
      const std::string_view rest = std::string_view(value).substr(amp);
      if (!StartsWith(rest, "&amp;") && !StartsWith(rest, "&lt;") && !StartsWith(rest, "&gt;") &&
          !StartsWith(rest, "&quot;") && !StartsWith(rest, "&apos;")) {
        Refuse("a character reference other than &amp; &lt; &gt; &quot; &apos; in " + shown);
      }
    }
    if (!has_value) return attribute;
    std::string inlined = value;
    if (lower == "id") {
      inlined = prefix_ + value;  // gnuplot names the same ids (gpPt0, gnuplot_canvas) in every figure
    } else if (lower == "href" || lower == "src" || (lower.size() > 5 && lower.ends_with(":href"))) {
      if (!StartsWith(value, "#")) Refuse("a reference outside itself: " + shown);
      inlined = "#" + prefix_ + value.substr(1);
    } else if (Lower(value).find("url(") != std::string::npos) {
      CheckCss(value, "attribute " + attribute);
      inlined = PrefixUrls(value);
    }
    // Re-quoted with ", so a " inside a value quoted with ' must become an entity.
    std::string quoted;
    for (const char c : inlined) quoted += c == '"' ? std::string("&quot;") : std::string(1, c);
    return attribute + "=\"" + quoted + "\"";
  }

  static std::string StripPx(const std::string& length) {
    return length.ends_with("px") ? length.substr(0, length.size() - 2) : length;
  }
  static bool IsPlainNumber(const std::string& length) {
    const std::string number = StripPx(length);
    return !number.empty() && number.find_first_not_of("0123456789.") == std::string::npos;
  }

  std::string_view svg_;
  std::string prefix_, name_;
  std::string out_;
  bool seen_root_ = false, in_style_ = false;
};

// The start of the <svg> start tag (not <svgfoo>), or npos.
std::size_t FindSvgStart(const std::string& lower, std::size_t from) {
  for (std::size_t at = lower.find("<svg", from); at != std::string::npos; at = lower.find("<svg", at + 4)) {
    const std::size_t after = at + 4;
    if (after < lower.size() && (IsSpace(lower[after]) || lower[after] == '>' || lower[after] == '/')) return at;
  }
  return std::string::npos;
}

}  // namespace

std::string HtmlEscaped(const std::string& text) {
  const std::string valid = ValidUtf8(text);
  std::string escaped;
  for (std::size_t i = 0; i < valid.size(); ++i) {
    const char c = valid[i];
    const auto byte = static_cast<unsigned char>(c);
    // HTML forbids the C0 controls but tab and line breaks, DEL, and the C1 controls (UTF-8 C2 80..C2 9F).
    const bool c1 = byte == 0xC2 && i + 1 < valid.size() && static_cast<unsigned char>(valid[i + 1]) < 0xA0;
    if ((byte < 0x20 && c != '\t' && c != '\n' && c != '\r') || byte == 0x7F || c1) {
      escaped += "\xEF\xBF\xBD";  // U+FFFD
      if (c1) ++i;
      continue;
    }
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      case '\'': escaped += "&#39;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

std::string InlineSvg(const std::string& svg_text, int figure_number, const std::string& name) {
  const std::string svg = ValidUtf8(svg_text);
  const std::string lower = Lower(svg);
  // What comes before the element (the <?xml …?> prolog, a DOCTYPE naming an external DTD) has no
  // meaning inside HTML.
  const std::size_t start = FindSvgStart(lower, 0);
  const std::size_t end = lower.rfind("</svg>");
  if (start == std::string::npos || end == std::string::npos || end < start) {
    throw std::invalid_argument("figure '" + name + "': not an SVG (no <svg> … </svg> element)");
  }
  return SvgInliner(std::string_view(svg).substr(start, end + 6 - start), figure_number, name).Run();
}

HtmlReport::HtmlReport(std::string title, std::string subtitle)
    : title_(std::move(title)), subtitle_(std::move(subtitle)) {}

void HtmlReport::AddSection(const std::string& heading) {
  if (!section_ids_.empty()) body_ += "</section>\n";
  section_ids_.push_back(SectionId(static_cast<int>(section_ids_.size()) + 1, heading));
  section_headings_.push_back(heading);
  body_ += "<section id=\"" + section_ids_.back() + "\">\n<h2>" + HtmlEscaped(heading) + "</h2>\n";
}

void HtmlReport::AddParagraph(const std::string& text) { body_ += "<p>" + HtmlEscaped(text) + "</p>\n"; }

void HtmlReport::AddPreformatted(const std::string& text) { body_ += "<pre>" + HtmlEscaped(text) + "</pre>\n"; }

void HtmlReport::AddSummary(const std::vector<std::pair<std::string, std::string>>& items) {
  body_ += "<dl class=\"summary\">\n";
  for (const auto& [key, value] : items)
    body_ += "<dt>" + HtmlEscaped(key) + "</dt><dd>" + HtmlEscaped(value) + "</dd>\n";
  body_ += "</dl>\n";
}

void HtmlReport::AddTable(const std::string& caption, const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows, const std::vector<bool>& numeric_columns) {
  const auto refuse = [&](const std::string& what) {
    throw std::invalid_argument("table '" + caption + "': " + what + ", expected one per header column (" +
                                std::to_string(header.size()) + ")");
  };
  if (!numeric_columns.empty() && numeric_columns.size() != header.size()) {
    refuse(std::to_string(numeric_columns.size()) + " numeric-column flags");
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != header.size())
      refuse("row " + std::to_string(r + 1) + " has " + std::to_string(rows[r].size()) + " cells");
  }
  const auto cell = [&](const char* tag, std::size_t column, const std::string& text) {
    const bool numeric = !numeric_columns.empty() && numeric_columns[column];
    return std::string("<") + tag + (numeric ? " class=\"num\">" : ">") + HtmlEscaped(text) + "</" + tag + ">";
  };
  body_ += "<div class=\"table-wrap\"><table>\n<caption>Table " + std::to_string(++tables_) + ": " +
           HtmlEscaped(caption) + "</caption>\n<thead><tr>";
  for (std::size_t c = 0; c < header.size(); ++c) body_ += cell("th", c, header[c]);
  body_ += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    body_ += "<tr>";
    for (std::size_t c = 0; c < row.size(); ++c) body_ += cell("td", c, row[c]);
    body_ += "</tr>\n";
  }
  body_ += "</tbody>\n</table></div>\n";
}

void HtmlReport::AddFigure(const std::string& caption, const std::string& svg_text) {
  const int number = figures_ + 1;
  const std::string svg = InlineSvg(svg_text, number, caption);  // throws before anything is added
  figures_ = number;
  body_ += "<figure id=\"figure-" + std::to_string(number) + "\">\n" + svg + "\n<figcaption>Figure " +
           std::to_string(number) + ": " + HtmlEscaped(caption) + "</figcaption>\n</figure>\n";
}

void HtmlReport::AddFigureFile(const std::string& caption, const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) throw std::invalid_argument("figure '" + caption + "': cannot read " + path.string());
  AddFigure(caption, text.str());
}

std::string HtmlReport::Render() const {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta http-equiv=\"Content-Security-Policy\" content=\"" + std::string(kContentSecurityPolicy) + "\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<meta name=\"generator\" content=\"quadtune " + HtmlEscaped(QuadtuneVersion()) + "\">\n";
  html += "<title>" + HtmlEscaped(title_) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
  html += "<header>\n<h1>" + HtmlEscaped(title_) + "</h1>\n";
  if (!subtitle_.empty()) html += "<p class=\"command\"><code>" + HtmlEscaped(subtitle_) + "</code></p>\n";
  html += "</header>\n";
  if (!section_ids_.empty()) {
    html += "<nav class=\"toc\">\n<h2>Contents</h2>\n<ol>\n";
    for (std::size_t s = 0; s < section_ids_.size(); ++s) {
      html += "<li><a href=\"#" + section_ids_[s] + "\">" + HtmlEscaped(section_headings_[s]) + "</a></li>\n";
    }
    html += "</ol>\n</nav>\n";
  }
  html += "<main>\n" + body_ + (section_ids_.empty() ? "" : "</section>\n") + "</main>\n</body>\n</html>\n";
  return html;
}

}  // namespace quadtune
