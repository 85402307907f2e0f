// Figures drawn with gnuplot (Debian's gnuplot-nox), driven from C++ with the data inline.
// Every figure is written as <stem>.png (pngcairo), <stem>.pdf (pdfcairo) and <stem>.svg,
// each atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace janus {

struct Series {
  std::string title;       // Legend entry.
  std::vector<double> x;   // Abscissae.
  std::vector<double> y;   // Ordinates (NaN = gap).
};

struct LinePlot {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  std::vector<Series> series;
  double ymin = 0, ymax = 1;   // y range (ymin >= ymax: automatic).
  bool points = true;          // Draw markers as well as lines.
};

// A grid of values: values[iy][ix] at (xtics[ix], ytics[iy]).
struct GridPlot {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  std::string zlabel;               // Colour-bar / z-axis label.
  std::vector<std::string> xtics;   // Column labels (e.g. l values).
  std::vector<std::string> ytics;   // Row labels (e.g. d values).
  std::vector<std::vector<double>> values;
  double zmin = 0, zmax = 1;        // Colour range.
  bool best_is_max = true;          // Box the maximum (else the minimum) cell.
};

// Which formats to write.
struct PlotFormats {
  bool png = true;
  bool pdf = true;
  bool svg = true;
};

// Curves with legend and labelled axes.
void PlotLines(const LinePlot& plot, const std::filesystem::path& stem,
               const PlotFormats& formats = {});
// Heatmap with the value printed in every cell and the best cell boxed.
void PlotHeatmap(const GridPlot& grid, const std::filesystem::path& stem,
                 const PlotFormats& formats = {});
// 3-D surface like the paper's grids, tics at the real grid values.
void PlotSurface(const GridPlot& grid, const std::filesystem::path& stem,
                 const PlotFormats& formats = {});

// Index (iy, ix) of the best cell (NaNs ignored); {-1, -1} if all NaN.
std::pair<int, int> BestCell(const GridPlot& grid);

// Runs gnuplot (no shell) on a script written to a temporary file in `work_dir` (the
// system temp folder when empty); throws Failure with gnuplot's stderr on error. Every
// string the functions above put in a script is a single-quoted literal (see Quote in
// plot.cc): titles and labels are data, never commands.
void RunGnuplot(const std::string& script, const std::filesystem::path& work_dir = {});

}  // namespace janus
