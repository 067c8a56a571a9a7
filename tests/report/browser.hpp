// A real browser's look at a report.html, for any test that writes one: headless Chromium (Debian package
// chromium) loads a copy of the page with a small harness script of the test's own, which reports through
// console.log where each <figure>'s graphic is and how tall the page is; the page's own console messages
// and failed loads count as errors. A screenshot of the whole page height (decoded with libpng) then shows
// whether each figure drew anything.
//
//   TEST(Tune, ReportShowsInABrowser) {
//     QUADTUNE_REQUIRE_BROWSER();
//     ... write report.html ...
//     const auto page = quadtune::test::LoadInBrowser(dir / "report.html");
//     quadtune::test::ExpectReadable(page);
//   }
//
// Chromium runs as root here, hence --no-sandbox; it gets a fresh profile and no network (every host is
// unresolvable and every request goes to a closed proxy port), and is killed after kBrowserTimeout_s.
#pragma once

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#if QUADTUNE_HAVE_PNG
#include <png.h>
#endif

namespace quadtune::test {

inline constexpr double kBrowserTimeout_s = 60.0;
inline constexpr int kBrowserWidth_px = 1000;
// Chromium's compositor does not draw taller pages in one screenshot: a taller page is shot in tiles of
// this height and the tiles stacked.
inline constexpr int kMaxScreenshotHeight_px = 16000;
// Tiles at most, i.e. pages up to 8 × 16000 px.
inline constexpr int kMaxScreenshotTiles = 8;

/// Chromium's executable on PATH ("chromium", or "chromium-browser" elsewhere), or nullopt.
inline std::optional<std::filesystem::path> FindChromium() {
  const char* path = std::getenv("PATH");
  std::istringstream folders(path == nullptr ? "" : path);
  std::string folder;
  while (std::getline(folders, folder, ':')) {
    for (const char* name : {"chromium", "chromium-browser"}) {
      const std::filesystem::path candidate = std::filesystem::path(folder.empty() ? "." : folder) / name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  return std::nullopt;
}

/// Why a browser test cannot run here ("" = it can).
inline std::string BrowserMissing() {
  if (!FindChromium()) return "chromium not on PATH (install the Debian package chromium: scripts/install-deps.sh)";
#if !QUADTUNE_HAVE_PNG
  return "built without libpng, which reads the screenshot (install libpng-dev and reconfigure)";
#else
  return "";
#endif
}

}  // namespace quadtune::test

/// Skips the current test (GTEST_SKIP returns from the test body) when chromium or libpng is missing.
#define QUADTUNE_REQUIRE_BROWSER()                                                          \
  do {                                                                                      \
    if (const std::string missing = ::quadtune::test::BrowserMissing(); !missing.empty()) { \
      GTEST_SKIP() << missing;                                                              \
    }                                                                                       \
  } while (false)

namespace quadtune::test {

/// Where a figure's graphic (its <svg>, <img> or <canvas>; the <figure> itself if none) is on the page.
struct FigureBox {
  int x_px = 0, y_px = 0, width_px = 0, height_px = 0;
};

/// An RGB screenshot, row by row.
struct Screenshot {
  int width_px = 0, height_px = 0;
  std::vector<unsigned char> rgb;
};

/// What the browser made of a page.
struct BrowserPage {
  std::string error;                          ///< "" if Chromium ran; else why not (timeout, crash, no harness output)
  std::vector<std::string> console_messages;  ///< the page's own: console output, script errors, failed loads
  std::vector<FigureBox> figures;             ///< in document order
  int document_height_px = 0;
  Screenshot screenshot;  ///< the whole page (up to kMaxScreenshotTiles tiles of kMaxScreenshotHeight_px)
  double seconds = 0.0;   ///< wall time of all Chromium runs
};

/// How much a figure's rectangle of the screenshot shows.
struct Ink {
  double non_background_fraction = 0.0;  ///< pixels not of the rectangle's most common colour
  std::size_t colours = 0;               ///< distinct colours in the rectangle
};

namespace browser_detail {

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Prefix of the harness's own console lines; everything else on the console is the page's.
inline constexpr const char* kTag = "quadtune-harness: ";

// Runs before the page's content (and before its Content-Security-Policy, which would forbid it). It
// reports loads that failed (Chromium does not print those) and, once the page has loaded, the page
// height and each figure's graphic in page coordinates.
inline constexpr const char* kHarness = R"js(<script>(function () {
  var tag = 'quadtune-harness: ';
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && t.outerHTML) console.log('failed to load: ' + t.outerHTML.slice(0, 200));
  }, true);
  window.addEventListener('load', function () {
    var d = document.documentElement;
    console.log(tag + 'document ' + Math.ceil(d.scrollHeight));
    var figures = document.querySelectorAll('figure');
    for (var i = 0; i < figures.length; ++i) {
      var g = figures[i].querySelector('svg, img, canvas') || figures[i];
      var r = g.getBoundingClientRect();
      console.log(tag + 'figure ' + Math.round(r.left + scrollX) + ' ' + Math.round(r.top + scrollY) + ' ' +
                  Math.round(r.width) + ' ' + Math.round(r.height));
    }
    // A tile of a tall page (#tile=Y): the page moved up by Y px for the screenshot (scrolling leaves
    // a headless screenshot blank; a transform moves what is drawn, not the layout measured above).
    var tile = /tile=(\d+)/.exec(location.hash);
    if (tile) d.style.transform = 'translateY(-' + tile[1] + 'px)';
  });
})();</script>)js";

// `html` with the harness after its <meta charset> (which must stay in the first 1024 bytes), else after
// <head>, else first.
inline std::string WithHarness(std::string html) {
  std::string lower = html;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::size_t at = 0;
  if (const std::size_t meta = lower.find("<meta charset"); meta != std::string::npos) {
    at = lower.find('>', meta) + 1;
  } else if (const std::size_t head = lower.find("<head>"); head != std::string::npos) {
    at = head + 6;
  }
  return html.insert(at, kHarness);
}

// Runs `argv` with stdout and stderr into files, killed after `timeout_s`; returns "" or why it failed.
// Chromium starts helper processes: it gets its own process group, so that a hung run is killed with all
// of them.
inline std::string Run(const std::vector<std::string>& argv, const std::filesystem::path& out,
                       const std::filesystem::path& err, double timeout_s) {
  const std::string name = std::filesystem::path(argv.at(0)).filename().string();
  std::vector<char*> args;  // built before fork(): the child only calls what is safe there
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return "fork failed";
  if (pid == 0) {
    ::setpgid(0, 0);
    const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (out_fd < 0 || err_fd < 0 || null_fd < 0) ::_exit(126);
    ::dup2(null_fd, 0);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: whichever of parent and child runs first
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0) return "waitpid failed";
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      std::ostringstream why;
      why << name << " did not finish within " << timeout_s << " s (killed); its log: " << err.string();
      return why.str();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-pid, SIGKILL);  // helpers left behind, if any
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return name + " failed (" +
           (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                              : "signal " + std::to_string(WTERMSIG(status))) +
           "); its log: " + err.string();
  }
  return "";
}

// The console lines of Chromium's log (--enable-logging=stderr), as
//   [pid:tid:time:INFO:CONSOLE:12] "message", source: file:///…/report.html (12)
// — every console method logs at INFO, so the level says nothing; what matters is whose line it is.
inline std::vector<std::string> ConsoleMessages(const std::string& log) {
  std::vector<std::string> messages;
  std::istringstream lines(log);
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t console = line.find(":CONSOLE");
    if (console == std::string::npos) continue;
    const std::size_t open = line.find("] \"", console);
    const std::size_t close = line.rfind("\", source: ");
    messages.push_back(open != std::string::npos && close != std::string::npos && close > open
                           ? line.substr(open + 3, close - open - 3)
                           : line.substr(console));
  }
  return messages;
}

#if QUADTUNE_HAVE_PNG
inline std::string ReadPng(const std::filesystem::path& path, Screenshot& shot) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&image, path.c_str()) == 0)
    return "cannot read " + path.string() + ": " + image.message;
  image.format = PNG_FORMAT_RGB;
  shot.width_px = static_cast<int>(image.width);
  shot.height_px = static_cast<int>(image.height);
  shot.rgb.resize(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, shot.rgb.data(), 0, nullptr) == 0) {
    return "cannot decode " + path.string() + ": " + image.message;
  }
  return "";
}
#else
inline std::string ReadPng(const std::filesystem::path&, Screenshot&) { return "built without libpng"; }
#endif

// One Chromium run: the page at kBrowserWidth_px × height_px, screenshot into `png`.
inline std::string Shoot(const std::filesystem::path& chromium, const std::filesystem::path& page,
                         const std::filesystem::path& dir, int height_px, const std::filesystem::path& png,
                         std::string& log, int tile_offset_px = 0) {
  const std::filesystem::path profile = dir / "profile";
  std::filesystem::remove_all(profile);
  const std::vector<std::string> argv = {
      chromium.string(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--no-default-browser-check",
      "--user-data-dir=" + profile.string(),
      // No network: nothing resolves, and what needs no resolving goes to a closed port.
      "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
      "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-extensions",
      "--disable-breakpad", "--mute-audio",
      // A container's /dev/shm may be too small for a tall page: shared memory from /tmp instead.
      "--disable-dev-shm-usage",
      // The console on stderr; pixels = CSS pixels; no scrollbar to narrow the page between the two runs.
      "--enable-logging=stderr", "--v=0", "--force-device-scale-factor=1", "--hide-scrollbars",
      "--window-size=" + std::to_string(kBrowserWidth_px) + "," + std::to_string(height_px),
      "--screenshot=" + png.string(),
      "file://" + page.string() + (tile_offset_px > 0 ? "#tile=" + std::to_string(tile_offset_px) : "")};
  const std::string failed = Run(argv, dir / "stdout.txt", dir / "stderr.txt", kBrowserTimeout_s);
  log = ReadAll(dir / "stderr.txt");
  return failed;
}

}  // namespace browser_detail

/// Loads `report` (a copy of it, beside it in a temporary folder with the harness added) in headless
/// Chromium: once to find the page height, then again at that height for the screenshot. Check
/// BrowserMissing() first.
inline BrowserPage LoadInBrowser(const std::filesystem::path& report) {
  namespace detail = browser_detail;
  BrowserPage page;
  const auto chromium = FindChromium();
  if (!chromium) {
    page.error = BrowserMissing();
    return page;
  }
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("quadtune-browser-" + std::to_string(::getpid()) + "-" + std::to_string(start.time_since_epoch().count()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path copy = dir / "report.html";
  std::ofstream(copy, std::ios::binary) << detail::WithHarness(detail::ReadAll(report));

  int height_px = 1000;
  for (int run = 0; run < 2 && page.error.empty(); ++run) {
    std::string log;
    const std::filesystem::path png = dir / "screenshot.png";
    page.error = detail::Shoot(*chromium, copy, dir, height_px, png, log);
    if (!page.error.empty()) break;
    page.console_messages.clear();
    page.figures.clear();
    page.document_height_px = 0;
    for (const std::string& message : detail::ConsoleMessages(log)) {
      if (message.rfind(detail::kTag, 0) != 0) {
        page.console_messages.push_back(message);
        continue;
      }
      std::istringstream words(message.substr(std::string(detail::kTag).size()));
      std::string what;
      words >> what;
      if (what == "document") words >> page.document_height_px;
      if (FigureBox box; what == "figure" && words >> box.x_px >> box.y_px >> box.width_px >> box.height_px) {
        page.figures.push_back(box);
      }
    }
    if (page.document_height_px <= 0) {
      page.error =
          "the harness reported nothing (did the page load?); chromium's log: " + (dir / "stderr.txt").string();
      break;
    }
    page.error = detail::ReadPng(png, page.screenshot);
    const int needed_px = std::min(page.document_height_px, kMaxScreenshotHeight_px);
    if (needed_px <= height_px) break;  // the whole page is in the screenshot
    height_px = needed_px;
  }
  // The rest of a page taller than one screenshot, tile by tile below the first, stacked onto it.
  const int page_px = std::min(page.document_height_px, kMaxScreenshotTiles * kMaxScreenshotHeight_px);
  for (int offset = kMaxScreenshotHeight_px; page.error.empty() && offset < page_px; offset += kMaxScreenshotHeight_px) {
    std::string log;
    const std::filesystem::path png = dir / "tile.png";
    page.error = detail::Shoot(*chromium, copy, dir, std::min(kMaxScreenshotHeight_px, page_px - offset), png, log,
                               offset);
    if (!page.error.empty()) break;
    for (const std::string& message : detail::ConsoleMessages(log)) {
      if (message.rfind(detail::kTag, 0) != 0) page.console_messages.push_back(message);
    }
    Screenshot tile;
    page.error = detail::ReadPng(png, tile);
    if (page.error.empty() && tile.width_px != page.screenshot.width_px) {
      page.error = "a tile of the screenshot is " + std::to_string(tile.width_px) + " px wide, the first " +
                   std::to_string(page.screenshot.width_px);
    }
    if (!page.error.empty()) break;
    page.screenshot.rgb.insert(page.screenshot.rgb.end(), tile.rgb.begin(), tile.rgb.end());
    page.screenshot.height_px += tile.height_px;
  }
  page.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (page.error.empty()) std::filesystem::remove_all(dir);  // kept for a look when something failed
  return page;
}

/// The ink of `box` in the screenshot (the part of it inside the screenshot).
inline Ink InkIn(const Screenshot& shot, const FigureBox& box) {
  Ink ink;
  std::map<unsigned, std::size_t> counts;
  std::size_t total = 0;
  for (int y = std::max(box.y_px, 0); y < std::min(box.y_px + box.height_px, shot.height_px); ++y) {
    for (int x = std::max(box.x_px, 0); x < std::min(box.x_px + box.width_px, shot.width_px); ++x) {
      const unsigned char* p = &shot.rgb[3 * (static_cast<std::size_t>(y) * shot.width_px + x)];
      ++counts[(unsigned{p[0]} << 16) | (unsigned{p[1]} << 8) | p[2]];
      ++total;
    }
  }
  if (total == 0) return ink;
  std::size_t background = 0;
  for (const auto& [colour, count] : counts) background = std::max(background, count);
  ink.non_background_fraction = 1.0 - static_cast<double>(background) / static_cast<double>(total);
  ink.colours = counts.size();
  return ink;
}

/// A plot of axes, ticks and one curve covers a few percent of its rectangle; an empty one, none.
inline constexpr double kMinInkFraction = 0.005;

/// Whether figure `index` of `page` drew something: "" if so, else what the screenshot shows.
inline std::string BlankFigure(const BrowserPage& page, std::size_t index) {
  const FigureBox& box = page.figures.at(index);
  if (box.width_px <= 0 || box.height_px <= 0) return "figure " + std::to_string(index + 1) + " has no size";
  if (box.y_px + box.height_px > page.screenshot.height_px) {
    return "figure " + std::to_string(index + 1) + " is below the screenshot (page taller than " +
           std::to_string(kMaxScreenshotTiles * kMaxScreenshotHeight_px) + " px)";
  }
  const Ink ink = InkIn(page.screenshot, box);
  if (ink.colours > 1 && ink.non_background_fraction >= kMinInkFraction) return "";
  std::ostringstream why;
  why << "figure " << index + 1 << " (" << box.width_px << "x" << box.height_px << " px at " << box.x_px << ","
      << box.y_px << ") is blank: " << ink.colours << " colour(s), " << 100.0 * ink.non_background_fraction
      << "% of it not background (at least " << 100.0 * kMinInkFraction << "% expected)";
  return why.str();
}

/// The whole check: Chromium loaded the page without console messages, and every figure drew something.
/// `expected_figures` < 0 = any number.
inline void ExpectReadable(const BrowserPage& page, int expected_figures = -1) {
  ASSERT_EQ(page.error, "");
  for (const std::string& message : page.console_messages) ADD_FAILURE() << "console: " << message;
  if (expected_figures >= 0) {
    EXPECT_EQ(page.figures.size(), static_cast<std::size_t>(expected_figures));
  }
  for (std::size_t i = 0; i < page.figures.size(); ++i) EXPECT_EQ(BlankFigure(page, i), "");
}

}  // namespace quadtune::test
