// report/html_report: escaping and UTF-8 repair, what an inlined SVG may not contain, and the page's
// structure — self-contained (no script, no URL but the SVG namespace names), every table with its rows.
#include "report/html_report.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace quadtune {
namespace {

const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD

// A gnuplot-like SVG: prolog, namespaces, defs with an id referenced by <use>, a plotted polyline.
const std::string kPlotSvg = R"svg(<?xml version="1.0" encoding="utf-8"  standalone="no"?>
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">
<svg
 width="400" height="200"
 viewBox="0 0 400 200"
 xmlns="http://www.w3.org/2000/svg"
 xmlns:xlink="http://www.w3.org/1999/xlink"
>
<title>Gnuplot</title>
<!-- a comment -->
<defs><circle id='gpDot' r='0.5'/><clipPath id="clip1"><rect width="400" height="200"/></clipPath></defs>
<g clip-path="url(#clip1)"><use xlink:href='#gpDot' x="5" y="5"/>
<path stroke='rgb(148,   0, 211)' fill='none' d='M10,190 L100,20 L200,150 L390,10'/></g>
<text x="20" y="20">x &lt; 1 m</text>
</svg>
)svg";

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// What AddFigure threw, or "" if it accepted the SVG.
std::string Refusal(const std::string& svg) {
  HtmlReport report("t");
  try {
    report.AddFigure("step response", svg);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(HtmlReport, TextIsEscaped) {
  EXPECT_EQ(HtmlEscaped("a < b && c > \"d\" 'e'"), "a &lt; b &amp;&amp; c &gt; &quot;d&quot; &#39;e&#39;");
  HtmlReport report("<script>alert(1)</script>", "quadtune tune --out 'a&b'");
  report.AddSection("<h2>");
  report.AddParagraph("</p><script>");
  report.AddPreformatted("key: <value>\n  nested: & more\n");
  report.AddSummary({{"<k>", "<v>"}});
  report.AddTable("<caption>", {"<th>"}, {{"<td>"}});
  const std::string html = report.Render();
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("<title>&lt;script&gt;alert(1)&lt;/script&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("quadtune tune --out &#39;a&amp;b&#39;"), std::string::npos);
  EXPECT_NE(html.find("<pre>key: &lt;value&gt;\n  nested: &amp; more\n</pre>"), std::string::npos);
  EXPECT_NE(html.find("&lt;/p&gt;&lt;script&gt;"), std::string::npos);
  EXPECT_NE(html.find("<dt>&lt;k&gt;</dt><dd>&lt;v&gt;</dd>"), std::string::npos);
  EXPECT_NE(html.find("&lt;td&gt;"), std::string::npos);
}

TEST(HtmlReport, TextIsRepairedToValidUtf8WithoutControlCharacters) {
  EXPECT_EQ(HtmlEscaped("caf\xC3\xA9 \xE2\x82\xAC"), "caf\xC3\xA9 \xE2\x82\xAC");  // valid text stays
  EXPECT_EQ(HtmlEscaped("a\x80"
                        "b"),
            "a" + kReplacement + "b");                                                 // a lone continuation byte
  EXPECT_EQ(HtmlEscaped("\xC3"), kReplacement);                                        // a truncated sequence
  EXPECT_EQ(HtmlEscaped("\xED\xA0\x80"), kReplacement + kReplacement + kReplacement);  // a surrogate
  // Controls HTML does not allow (C0 but tab and line breaks, DEL, C1 U+0085) → U+FFFD; tab, LF, CR stay.
  EXPECT_EQ(HtmlEscaped(std::string("\x01\x7F\xC2\x85\t\n\r", 7)),
            kReplacement + kReplacement + kReplacement + "\t\n\r");
  HtmlReport report("run \xFF");
  report.AddParagraph("latin-1 \xE9t\xE9");
  std::string svg = kPlotSvg;
  svg.replace(svg.find("x &lt; 1 m"), 10, "x \xFF m");
  report.AddFigure("figure \xFE", svg);
  const std::string html = report.Render();
  EXPECT_NE(html.find("run " + kReplacement), std::string::npos);
  EXPECT_NE(html.find("latin-1 " + kReplacement + "t" + kReplacement), std::string::npos);
  EXPECT_NE(html.find("figure " + kReplacement), std::string::npos);
  EXPECT_NE(html.find("x " + kReplacement + " m"), std::string::npos);
  EXPECT_EQ(html.find('\xFF'), std::string::npos);
  EXPECT_EQ(html.find('\xFE'), std::string::npos);
}

TEST(HtmlReport, FigureDropsTheProlog_KeepsTheSvgAndMakesItsIdsUnique) {
  HtmlReport report("t");
  report.AddFigure("first", kPlotSvg);
  report.AddFigure("second", kPlotSvg);
  const std::string html = report.Render();
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_EQ(html.find("DOCTYPE svg"), std::string::npos);
  EXPECT_EQ(html.find("svg11.dtd"), std::string::npos);
  EXPECT_EQ(html.find("a comment"), std::string::npos);
  EXPECT_EQ(Count(html, "<svg"), 2u);
  EXPECT_EQ(Count(html, "</svg>"), 2u);
  EXPECT_EQ(Count(html, "viewBox=\"0 0 400 200\""), 2u);
  EXPECT_NE(html.find("<path stroke=\"rgb(148,   0, 211)\" fill=\"none\" d=\"M10,190 L100,20 L200,150 L390,10\"/>"),
            std::string::npos);
  EXPECT_NE(html.find("x &lt; 1 m"), std::string::npos);
  // gnuplot names the same ids in every figure; each reference follows its figure's id.
  EXPECT_NE(html.find("id=\"f1-gpDot\""), std::string::npos);
  EXPECT_NE(html.find("id=\"f2-gpDot\""), std::string::npos);
  EXPECT_NE(html.find("xlink:href=\"#f2-gpDot\""), std::string::npos);
  EXPECT_NE(html.find("clip-path=\"url(#f2-clip1)\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"gpDot\""), std::string::npos);
  EXPECT_NE(html.find("<figcaption>Figure 2: second</figcaption>"), std::string::npos);
}

TEST(HtmlReport, SvgWithoutViewBoxGetsTheOneItsSizeImplies) {
  const std::string svg =
      InlineSvg(R"(<svg width="640px" height="480" xmlns="http://www.w3.org/2000/svg"></svg>)", 1, "f");
  EXPECT_NE(svg.find("viewBox=\"0 0 640 480\""), std::string::npos) << svg;
}

TEST(HtmlReport, SvgThatRunsOrFetchesIsRefusedNamingTheFigure) {
  const std::string open = R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">)";
  const std::string refused[] = {
      open + "<script>alert(1)</script></svg>",
      open + "<SCRIPT type=\"text/javascript\"><![CDATA[x()]]></SCRIPT></svg>",
      open + "<svg:script>x()</svg:script></svg>",
      R"svg(<svg onload="init(evt)" xmlns="http://www.w3.org/2000/svg"></svg>)svg",
      open + "<rect onmousemove='f()' width='1' height='1'/></svg>",
      open + "<rect ONCLICK=f() width='1'/></svg>",
      open + "<image href=\"https://example.org/a.png\"/></svg>",
      open + "<image xlink:href=\"http://example.org/a.png\"/></svg>",
      open + "<image href=\"data:image/png;base64,AAAA\"/></svg>",
      open + "<a href=\"javascript:f()\"><text>x</text></a></svg>",
      open + "<use href=\"other.svg#dot\"/></svg>",
      open + "<rect fill=\"url(http://example.org/p.svg#g)\"/></svg>",
      open + "<rect style=\"fill: url( 'a.svg#g' )\"/></svg>",
      open + "<style>@import 'x.css';</style></svg>",
      open + "<style>rect { fill: url(https://example.org/p) }</style></svg>",
      open + "<foreignObject><p>html</p></foreignObject></svg>",
      // What the browser decodes after the check: character references and CSS escapes.
      open + "<rect style=\"fill: u&#114;l(http://example.org/p)\"/></svg>",
      open + "<rect style=\"fill: u&lpar;\"/></svg>",
      open + "<rect style=\"fill: \\75 rl(http://example.org/p)\"/></svg>",
      open + "<style>rect { fill: \\75 rl(http://example.org/p) }</style></svg>",
  };
  for (const std::string& svg : refused) {
    const std::string message = Refusal(svg);
    EXPECT_NE(message.find("figure 'step response'"), std::string::npos) << svg << "\n -> " << message;
  }
  // gnuplot's own 'mouse' output: both its event attributes and its script.
  EXPECT_NE(Refusal(R"svg(<svg  onload="if (typeof(gnuplot_svg)!='undefined') gnuplot_svg.Init(evt)" >
<script type="text/javascript" > <![CDATA[ var x; ]]></script></svg>)svg")
                .find("mouse"),
            std::string::npos);
  // Local references are fine, and so is a word that merely starts with "on" inside text.
  EXPECT_EQ(
      Refusal(open + "<rect fill=\"url(#g)\" data-x=\"a &amp; b\"/><use href=\"#g\"/><text>onset=2 s</text></svg>"),
      "");
  EXPECT_EQ(Refusal(kPlotSvg), "");
}

TEST(HtmlReport, WhatIsNotAnSvgIsRefused) {
  for (const std::string text : {"", "plain text", "<svgx></svgx>", "<svg viewBox='0 0 1 1'><g>",
                                 "<svg viewBox='0 0 1 1'><rect width='1'</svg>"}) {
    EXPECT_NE(Refusal(text).find("figure 'step response'"), std::string::npos) << text;
  }
}

TEST(HtmlReport, RefusedFigureAddsNothing) {
  HtmlReport report("t");
  EXPECT_THROW(report.AddFigure("bad", "<svg onload='x()'></svg>"), std::invalid_argument);
  report.AddFigure("good", kPlotSvg);
  const std::string html = report.Render();
  EXPECT_EQ(Count(html, "<figure"), 1u);
  EXPECT_NE(html.find("Figure 1: good"), std::string::npos);
}

TEST(HtmlReport, FigureFromFile) {
  const auto path =
      std::filesystem::temp_directory_path() / ("quadtune-html-figure-" + std::to_string(::getpid()) + ".svg");
  std::ofstream(path) << kPlotSvg;
  HtmlReport report("t");
  report.AddFigureFile("from file", path);
  std::filesystem::remove(path);
  EXPECT_NE(report.Render().find("id=\"f1-gpDot\""), std::string::npos);
  try {
    report.AddFigureFile("missing", path);
    ADD_FAILURE() << "a missing file was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("figure 'missing': cannot read " + path.string()), std::string::npos)
        << e.what();
  }
}

TEST(HtmlReport, PageIsSelfContained) {
  HtmlReport report("Tune report", "quadtune tune p.yaml");
  report.AddSection("Figures");
  report.AddFigure("plot", kPlotSvg);
  report.AddParagraph("see https://example.org");  // text is shown, not fetched, but still checked below
  const std::string html = report.Render();
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("base64"), std::string::npos);
  EXPECT_NE(html.find("Content-Security-Policy\" content=\"default-src 'none'"), std::string::npos);
  // Every URL is one of the two namespace names (names, not fetches), as the value of an xmlns attribute —
  // except the one the caller wrote in a paragraph.
  std::size_t urls = 0;
  for (const std::string scheme : {"http://", "https://"}) {
    for (std::size_t at = html.find(scheme); at != std::string::npos; at = html.find(scheme, at + 1)) {
      ++urls;
      const std::string rest = html.substr(at);
      const bool svg_namespace =
          rest.starts_with("http://www.w3.org/2000/svg\"") && html.rfind("xmlns=\"", at) == at - 7;
      const bool xlink_namespace =
          rest.starts_with("http://www.w3.org/1999/xlink\"") && html.rfind("xmlns:xlink=\"", at) == at - 13;
      const bool paragraph = rest.starts_with("https://example.org</p>");
      EXPECT_TRUE(svg_namespace || xlink_namespace || paragraph) << html.substr(at, 60);
    }
  }
  EXPECT_EQ(urls, 3u);
}

TEST(HtmlReport, StructureHasEveryTableRowAndSectionInTheContents) {
  HtmlReport report("t");
  report.AddSummary({{"best cost", "0.0123"}, {"evaluations", "400"}});
  report.AddSection("Step responses");
  report.AddTable("gains", {"gain", "initial", "tuned"},
                  {{"kp", "1.0", "2.5"}, {"ki", "0.1", "-0.25"}, {"kd", "0", "0.01"}}, {false, true, true});
  report.AddSection("Run & manifest");
  report.AddTable("empty", {"a"}, {});
  const std::string html = report.Render();
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">"));
  EXPECT_TRUE(html.ends_with("</html>\n"));
  EXPECT_EQ(Count(html, "<table>"), 2u);
  EXPECT_EQ(Count(html, "</table>"), 2u);
  EXPECT_EQ(Count(html, "<tr>"), 3u + 1u + 1u);  // the rows and one header row per table
  EXPECT_NE(html.find("<caption>Table 1: gains</caption>"), std::string::npos);
  EXPECT_NE(html.find("<caption>Table 2: empty</caption>"), std::string::npos);
  EXPECT_NE(html.find("<tr><td>ki</td><td class=\"num\">0.1</td><td class=\"num\">-0.25</td></tr>"), std::string::npos);
  EXPECT_NE(html.find("<th>gain</th><th class=\"num\">initial</th>"), std::string::npos);
  EXPECT_NE(html.find("<dt>evaluations</dt><dd>400</dd>"), std::string::npos);
  // The contents link to each section, which is closed before the next one opens.
  EXPECT_NE(html.find("<a href=\"#s1-step-responses\">Step responses</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#s2-run-manifest\">Run &amp; manifest</a>"), std::string::npos);
  EXPECT_NE(html.find("<section id=\"s2-run-manifest\">"), std::string::npos);
  EXPECT_EQ(Count(html, "<section"), 2u);
  EXPECT_EQ(Count(html, "</section>"), 2u);
  EXPECT_LT(html.find("<nav class=\"toc\">"), html.find("<main>"));
}

TEST(HtmlReport, NoSectionsNoContents) {
  HtmlReport report("t");
  report.AddParagraph("only text");
  const std::string html = report.Render();
  EXPECT_EQ(html.find("<nav"), std::string::npos);
  EXPECT_EQ(html.find("<section"), std::string::npos);
  EXPECT_NE(html.find("<p>only text</p>"), std::string::npos);
}

TEST(HtmlReport, TableWithTheWrongNumberOfCellsIsRefusedNamingIt) {
  HtmlReport report("t");
  try {
    report.AddTable("gains", {"gain", "value"}, {{"kp", "1"}, {"ki"}});
    ADD_FAILURE() << "a short row was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "table 'gains': row 2 has 1 cells, expected one per header column (2)");
  }
  EXPECT_THROW(report.AddTable("gains", {"gain", "value"}, {}, {true}), std::invalid_argument);
  EXPECT_EQ(report.Render().find("<table"), std::string::npos);
}

}  // namespace
}  // namespace quadtune
