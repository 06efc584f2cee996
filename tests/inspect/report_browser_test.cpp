// report.html in a real headless browser (Debian's chromium): no console message, every picture
// decodes and is not one flat colour (the page's own self-check writes that into body data-*
// attributes, which --dump-dom shows), the verdict and one row per defect are there. The console
// detector and the blank-picture check are first shown to fire on pages made to fail them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "inspect/report_fixture.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/inspect/report.hpp"

namespace inspect3d::inspect {
namespace {
namespace fs = std::filesystem;
using namespace report_fixture;

constexpr const char* kChromium = "/usr/bin/chromium";

struct BrowserRun {
  int rc = -1;
  std::string dom, log;
  [[nodiscard]] size_t console_lines() const {
    // Chromium 1xx logs every console message (log, error, uncaught exception) as
    // "...:INFO:CONSOLE:<line>] "text", source: ..." with --enable-logging=stderr; older ones
    // as "CONSOLE(<line>)". The page itself never logs, so any such line is an error.
    size_t n = 0;
    for (size_t at = log.find("CONSOLE"); at != std::string::npos; at = log.find("CONSOLE", at + 1))
      ++n;
    return n;
  }
  [[nodiscard]] std::string body_attribute(const std::string& name) const {
    std::smatch m;
    const std::regex re("<body[^>]*\\s" + name + "=\"([^\"]*)\"");
    return std::regex_search(dom, m, re) ? m[1].str() : "<absent>";
  }
};

fs::path scratch() {
  const fs::path dir =
      fs::temp_directory_path() / ("inspect3d_browser_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

BrowserRun open_in_chromium(const fs::path& html) {
  BrowserRun run;
  const fs::path dir = scratch();
  const std::string cmd =
      std::string("timeout 60 ") + kChromium +
      " --headless --disable-gpu --no-sandbox --user-data-dir=" + (dir / "profile").string() +
      " --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom "
      "'file://" +
      fs::absolute(html).string() + "' > '" + (dir / "dom.html").string() + "' 2> '" +
      (dir / "log.txt").string() + "'";
  run.rc = std::system(cmd.c_str());
  run.dom = read_text_file(dir / "dom.html");
  run.log = read_text_file(dir / "log.txt");
  return run;
}

class ReportBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kChromium))
        << kChromium << " is missing: install Debian's chromium (scripts/setup.sh installs it)";
  }
  void TearDown() override { fs::remove_all(scratch()); }
};

TEST_F(ReportBrowser, ConsoleDetectorSeesDeliberateErrors) {
  const fs::path page = scratch() / "fails.html";
  write_text_file(page,
                  "<!DOCTYPE html><html><head><meta charset=\"utf-8\"></head><body><script>"
                  "console.error(\"deliberate\"); undefined_function();</script></body></html>");
  const BrowserRun run = open_in_chromium(page);
  ASSERT_EQ(run.rc, 0) << run.log;
  EXPECT_EQ(run.console_lines(), 2u) << run.log;
}

TEST_F(ReportBrowser, BlankPicturesAreCounted) {
  // No measured points and no mesh: every overview is plain background.
  Synthetic s = make_synthetic(2.0, false);
  s.result.combined = PointCloud{};
  s.result.defects.clear();
  ReportParams rp;
  rp.picture_size_px = 64;
  const fs::path page = scratch() / "blank.html";
  write_text_file(page, report_html(s.result, s.reference, s.params, rp));
  const BrowserRun run = open_in_chromium(page);
  ASSERT_EQ(run.rc, 0) << run.log;
  EXPECT_EQ(run.console_lines(), 0u) << run.log;
  EXPECT_EQ(run.body_attribute("data-self-check"), "done");
  EXPECT_EQ(run.body_attribute("data-blank-images"), "6");
}

TEST_F(ReportBrowser, ReportLoadsCleanlyWithAllPictures) {
  const Synthetic s = make_synthetic(0.4, true);
  ReportParams rp;
  rp.picture_size_px = 200;
  rp.closeup_size_px = 120;
  const fs::path dir = scratch() / "report";
  fs::create_directories(dir);
  const ReportFiles files = write_report(dir, s.result, s.reference, s.params, rp);
  const std::string html = read_text_file(files.html);
  // Self-contained: nothing to fetch (the SVG namespace URI is a name, never loaded).
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);

  const BrowserRun run = open_in_chromium(files.html);
  ASSERT_EQ(run.rc, 0) << run.log;
  EXPECT_EQ(run.console_lines(), 0u) << run.log;
  EXPECT_EQ(run.body_attribute("data-self-check"), "done");
  EXPECT_EQ(run.body_attribute("data-images-total"), "8");  // 6 sides + 2 close-ups
  EXPECT_EQ(run.body_attribute("data-images-loaded"), "8");
  EXPECT_EQ(run.body_attribute("data-images-failed"), "0");
  EXPECT_EQ(run.body_attribute("data-blank-images"), "0");
  EXPECT_NE(run.dom.find(">Does not conform</div>"), std::string::npos);
  EXPECT_NE(run.dom.find("data-verdict=\"does_not_conform\""), std::string::npos);
  EXPECT_NE(run.dom.find(s.result.verdict.reason), std::string::npos);
  const std::regex row("<tr class=\"defect-row\" id=\"defect-(\\d+)\"");
  std::vector<std::string> ids;
  for (auto it = std::sregex_iterator(run.dom.begin(), run.dom.end(), row);
       it != std::sregex_iterator(); ++it)
    ids.push_back((*it)[1]);
  EXPECT_EQ(ids, (std::vector<std::string>{"1", "2"}));
  EXPECT_NE(run.dom.find("view &lt;1&gt; &amp; \"quoted\""), std::string::npos);  // escaped
  EXPECT_NE(run.dom.find("class=\"histogram\""), std::string::npos);
  EXPECT_NE(run.dom.find("<tr class=\"artefact-row\"><td>3</td>"), std::string::npos);
}

}  // namespace
}  // namespace inspect3d::inspect
