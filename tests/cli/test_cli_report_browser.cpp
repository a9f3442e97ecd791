// The pipeline's report renders in a real browser: headless Chromium (Debian's chromium, run as
// the issue states: --headless --no-sandbox --disable-gpu --disable-background-networking) loads
// report.html from disk, and
//  - the screenshot is not blank (enough non-white pixels, and dark ones: text and plot lines),
//  - the rendered DOM holds the joint-angle plots (inline <svg class="plot">, with polylines),
//  - the browser logs no console error (the report has no scripts and loads nothing, so any
//    console message at error level is a defect in the page).
// Skipped with a message when chromium is not installed (scripts/install-deps.sh installs it).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "mbk/io/atomic_file.hpp"
#include "mbk/io/png.hpp"
#include "support/run_cli.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

std::string find_chromium() {
  for (const char* name : {"chromium", "chromium-browser"}) {
    const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return {};
}

/// Runs chromium headless on `page` with extra arguments; stdout and stderr go to files.
int run_chromium(const std::string& exe, const fs::path& page, const std::string& args, const fs::path& out, const fs::path& err) {
  using mbk::test::shell_quote;
  const std::string cmd = "timeout 120 " + exe +
                          " --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run"
                          " --disable-dev-shm-usage --enable-logging=stderr --v=0 " +
                          args + " " + shell_quote("file://" + fs::absolute(page).string()) + " >" + shell_quote(out.string()) +
                          " 2>" + shell_quote(err.string());
  return std::system(cmd.c_str());
}

}  // namespace

TEST_CASE("report.html renders in headless Chromium: non-blank, plots present, no console errors", "[cli][pipeline][browser]") {
  const std::string chromium = find_chromium();
  if (chromium.empty()) {
    WARN("skipped: chromium is not installed (scripts/install-deps.sh installs it)");
    return;
  }
  const fs::path dir = mbk::test::temp_dir("report-browser");
  const fs::path trial = dir / "lean";
  auto r = mbk::test::run_cli({"synth", "--out", trial.string(), "--task", "lean", "--duration", "2", "--no-masks", "--seed", "2"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  r = mbk::test::run_cli({"pipeline", trial.string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const fs::path page = trial / "report.html";
  REQUIRE(fs::exists(page));

  const fs::path shot = dir / "shot.png";
  const fs::path profile = dir / "profile";
  const std::string common = "--user-data-dir=" + mbk::test::shell_quote(profile.string());
  CHECK(run_chromium(chromium, page, common + " --window-size=1280,2400 --screenshot=" + mbk::test::shell_quote(shot.string()),
                     dir / "shot.out", dir / "shot.err") == 0);
  REQUIRE(fs::exists(shot));
  const auto img = mbk::io::read_png(shot);
  REQUIRE(img.width() == 1280);
  long non_white = 0, dark = 0;
  for (mbk::index_t y = 0; y < img.height(); ++y)
    for (mbk::index_t x = 0; x < img.width(); ++x) {
      const int v = img(x, y);
      non_white += v < 245;
      dark += v < 100;
    }
  const double pixels = double(img.width()) * double(img.height());
  CAPTURE(non_white, dark, pixels);
  CHECK(double(non_white) / pixels > 0.01);
  CHECK(dark > 2000);

  CHECK(run_chromium(chromium, page, common + " --dump-dom", dir / "dom.html", dir / "dom.err") == 0);
  const std::string dom = mbk::io::read_file(dir / "dom.html");
  std::size_t plots = 0;
  for (auto p = dom.find("<svg class=\"plot\""); p != std::string::npos; p = dom.find("<svg class=\"plot\"", p + 1)) ++plots;
  CHECK(plots >= 5);
  CHECK(dom.find("<path class=\"series\"") != std::string::npos);

  for (const fs::path& log : {dir / "shot.err", dir / "dom.err"}) {
    const std::string text = mbk::io::read_file(log);
    INFO(log.string() << ":\n" << text);
    // Chromium prints page console messages as "CONSOLE(line)" / ":CONSOLE(" with the source.
    CHECK(text.find("CONSOLE") == std::string::npos);
    CHECK(text.find("Uncaught") == std::string::npos);
  }
  fs::remove_all(dir);
}
