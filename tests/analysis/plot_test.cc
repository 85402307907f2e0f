#include "analysis/report/plot.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "analysis/report/html_report.h"
#include "core/error.h"
#include "core/io.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;

GridPlot ExampleGrid() {
  GridPlot g;
  g.title = "recall at 30 m";
  g.xlabel = "sequence length l";
  g.ylabel = "depth threshold d (m)";
  g.zlabel = "recall";
  g.xtics = {"1", "2", "4"};
  g.ytics = {"5", "10"};
  g.values = {{0.1, 0.5, 0.3}, {0.2, std::nan(""), 0.9}};
  return g;
}

TEST(Plot, BestCellIgnoresNan) {
  GridPlot g = ExampleGrid();
  EXPECT_EQ(BestCell(g), std::make_pair(1, 2));
  g.best_is_max = false;
  EXPECT_EQ(BestCell(g), std::make_pair(0, 0));
}

TEST(Plot, WritesPngPdfSvgForEveryKind) {
  TempDir tmp;
  LinePlot lines;
  lines.title = "recall vs radius";
  lines.xlabel = "radius (m)";
  lines.ylabel = "recall";
  lines.series = {{"seq2single_l12", {0, 10, 20}, {0.1, 0.5, 0.8}}, {"NetVLAD", {0, 10, 20}, {0.0, 0.2, 0.3}}};
  PlotLines(lines, tmp.path() / "lines");
  PlotHeatmap(ExampleGrid(), tmp.path() / "heat");
  PlotSurface(ExampleGrid(), tmp.path() / "surf");
  for (const char* stem : {"lines", "heat", "surf"}) {
    for (const char* ext : {".png", ".pdf", ".svg"}) {
      const fs::path p = tmp.path() / (std::string(stem) + ext);
      ASSERT_TRUE(fs::exists(p)) << p;
      EXPECT_GT(fs::file_size(p), 1000u) << p;
    }
    const cv::Mat png = cv::imread((tmp.path() / (std::string(stem) + ".png")).string());
    EXPECT_FALSE(png.empty());
  }
  // The SVG carries the curve titles and the heatmap its cell values.
  EXPECT_THAT(ReadFile(tmp.path() / "lines.svg"), ::testing::HasSubstr("NetVLAD"));
  EXPECT_THAT(ReadFile(tmp.path() / "heat.svg"), ::testing::HasSubstr("0.90"));
  EXPECT_THAT(ReadFile(tmp.path() / "heat.svg"), ::testing::HasSubstr("0.50"));
}

TEST(Plot, ReportEscapesAndLinksFigures) {
  TempDir tmp;
  PlotHeatmap(ExampleGrid(), tmp.path() / "heat");
  HtmlReport r("a <report>");
  r.Section("grid");
  r.Figure(tmp.path(), "heat", "d x l");
  r.Table({"a", "b"}, {{"1", "<2>"}});
  r.Write(tmp.path() / "index.html");
  const std::string html = ReadFile(tmp.path() / "index.html");
  EXPECT_THAT(html, ::testing::HasSubstr("a &lt;report&gt;"));
  EXPECT_THAT(html, ::testing::HasSubstr("href=\"heat.pdf\""));
  EXPECT_THAT(html, ::testing::HasSubstr("<td>&lt;2&gt;</td>"));
}

TEST(Plot, GnuplotErrorIsReported) {
  EXPECT_THROW(RunGnuplot("this is not gnuplot\n"), Failure);
}

// gnuplot runs `backquoted` text in double-quoted strings as a shell
// command, and a newline would start a new gnuplot command (system(...)). Every title,
// label and tic is data: no file appears, the figures are drawn, the text survives.
TEST(Plot, TitlesAreNeverExecuted) {
  TempDir tmp;
  const fs::path marker = tmp.path() / "pwned";
  const std::string m = marker.string();
  const std::vector<std::string> evil = {
      "overcast`touch " + m + "`_0.5",
      "a\"`touch " + m + "`\"b",
      "a'`touch " + m + "`'b",
      "x\nsystem('touch " + m + "')\n",
      "x'\nsystem(\"touch " + m + "\")\nprint '",
      "@evil $(touch " + m + ") \\",
  };
  for (size_t i = 0; i < evil.size(); ++i) {
    LinePlot lines;
    lines.title = evil[i];
    lines.xlabel = evil[i];
    lines.ylabel = "recall";
    lines.series = {{evil[i], {0, 10}, {0.1, 0.5}}};
    PlotFormats svg_only{false, false, true};
    const fs::path stem = tmp.path() / ("lines" + std::to_string(i));
    PlotLines(lines, stem, svg_only);
    GridPlot g = ExampleGrid();
    g.title = g.xlabel = g.ylabel = g.zlabel = evil[i];
    g.xtics = {evil[i], "2", "4"};
    PlotHeatmap(g, tmp.path() / ("heat" + std::to_string(i)), svg_only);
    PlotSurface(g, tmp.path() / ("surf" + std::to_string(i)), svg_only);
    EXPECT_FALSE(fs::exists(marker)) << "executed: " << evil[i];
    fs::path svg = stem;
    svg += ".svg";
    EXPECT_THAT(ReadFile(svg), ::testing::HasSubstr("touch")) << evil[i];
  }
}

// The gnuplot script lives next to the figures and is removed.
TEST(Plot, GnuplotScriptLivesInTheOutputFolderAndIsRemoved) {
  TempDir tmp;
  EXPECT_THROW(RunGnuplot("this is not gnuplot\n", tmp.path()), Failure);
  RunGnuplot("print 1\n", tmp.path());
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

}  // namespace
}  // namespace janus
