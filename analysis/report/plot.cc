#include "analysis/report/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/io.h"

namespace fs = std::filesystem;

namespace janus {
namespace {

// A string for gnuplot as a single-quoted literal, so it is data gnuplot cannot evaluate:
// gnuplot substitutes `backquoted` shell commands and @macros in double-quoted strings and
// in bare words, never inside single quotes, where '' is the only escape. Control
// characters become spaces (a newline would end the command and start another). In the
// enhanced-text terminals a single backslash makes the next markup character literal.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) {
      out += ' ';
    } else if (c == '\'') {
      out += "''";
    } else {
      if (c == '_' || c == '@' || c == '^' || c == '&' || c == '~' || c == '{' || c == '}' ||
          c == '\\')
        out += '\\';
      out += static_cast<char>(c);
    }
  }
  return out + "'";
}

// A file name for gnuplot: single-quoted, no escapes (a quote is doubled). A control
// character in an output path is refused rather than passed on.
std::string QuotePath(const std::string& s) {
  std::string out = "'";
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f)
      JANUS_INPUT_ERROR("figure path '" << s << "' holds a control character");
    out += (c == '\'' ? std::string("''") : std::string(1, static_cast<char>(c)));
  }
  return out + "'";
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

struct Target {
  std::string terminal;
  std::string extension;
};

std::vector<Target> Targets(const PlotFormats& f, int w, int h) {
  std::vector<Target> t;
  if (f.png)
    t.push_back({"pngcairo size " + std::to_string(w) + "," + std::to_string(h) +
                     " enhanced font 'Sans,10'",
                 ".png"});
  if (f.pdf)
    t.push_back({"pdfcairo size " + Num(w / 100.0) + "in," + Num(h / 100.0) +
                     "in enhanced font 'Sans,8'",
                 ".pdf"});
  if (f.svg)
    t.push_back({"svg size " + std::to_string(w) + "," + std::to_string(h) +
                     " enhanced font 'Sans,10' background '#ffffff'",
                 ".svg"});
  return t;
}

// Renders `body` (which uses the datablocks in `data`) into each format atomically.
void Render(const std::string& data, const std::string& body, const fs::path& stem,
            const PlotFormats& formats, int w, int h) {
  if (stem.has_parent_path()) fs::create_directories(stem.parent_path());
  for (const auto& t : Targets(formats, w, h)) {
    fs::path final_path = stem;
    final_path += t.extension;
    WriteAtomicWith(final_path, [&](const fs::path& tmp) {
      std::ostringstream s;
      s << data << "set terminal " << t.terminal << "\n"
        << "set output " << QuotePath(tmp.string()) << "\n"
        << body << "\nset output\n";
      RunGnuplot(s.str(), tmp.parent_path());
      if (!fs::exists(tmp) || fs::file_size(tmp) == 0)
        JANUS_FAILURE("gnuplot wrote no " << t.extension << " for " << stem.string());
    });
  }
}

}  // namespace

void RunGnuplot(const std::string& script, const fs::path& work_dir) {
  // The script goes through a temporary file in `work_dir` (next to the figures, named
  // like every other janus temporary so a later run removes it if this process is killed);
  // gnuplot runs without a shell, its stderr captured for the error message.
  const fs::path dir = work_dir.empty() ? fs::temp_directory_path() : work_dir;
  fs::create_directories(dir);
  std::string pattern =
      (dir / (".janus_gnuplot.tmp." + std::to_string(::getpid()) + ".XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) JANUS_FAILURE(dir.string() << ": cannot create a temporary gnuplot script");
  const std::string script_path = pattern;
  const std::string err_path = script_path + ".err";
  struct Cleanup {
    std::string a, b;
    ~Cleanup() {
      std::remove(a.c_str());
      std::remove(b.c_str());
    }
  } cleanup{script_path, err_path};
  const char* p = script.data();
  for (size_t left = script.size(); left > 0;) {
    const ssize_t n = ::write(fd, p, left);
    if (n <= 0) {
      ::close(fd);
      JANUS_FAILURE(script_path << ": cannot write the gnuplot script");
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  ::close(fd);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  char arg0[] = "gnuplot";
  std::string arg1 = script_path;
  char* argv[] = {arg0, arg1.data(), nullptr};
  pid_t pid = 0;
  const int spawn_rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_rc != 0) JANUS_FAILURE("cannot run gnuplot: " << std::strerror(spawn_rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string err;
  try {
    err = ReadFile(err_path);
  } catch (...) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (err.size() > 600) err = err.substr(err.size() - 600);
    for (char& c : err)
      if (c == '\n' || c == '\r') c = ' ';
    JANUS_FAILURE("gnuplot failed (" << (WIFEXITED(status)
                                             ? "exit " + std::to_string(WEXITSTATUS(status))
                                             : "signal " + std::to_string(WTERMSIG(status)))
                                     << "): " << err);
  }
}

void PlotLines(const LinePlot& p, const fs::path& stem, const PlotFormats& formats) {
  std::ostringstream data, body;
  for (size_t i = 0; i < p.series.size(); ++i) {
    data << "$s" << i << " << EOD\n";
    const auto& s = p.series[i];
    for (size_t j = 0; j < s.x.size() && j < s.y.size(); ++j)
      data << Num(s.x[j]) << " " << Num(s.y[j]) << "\n";
    data << "EOD\n";
  }
  body << "set title " << Quote(p.title) << "\n"
       << "set xlabel " << Quote(p.xlabel) << "\nset ylabel " << Quote(p.ylabel) << "\n"
       << "set grid\nset key outside right top box\n";
  if (p.ymin < p.ymax) body << "set yrange [" << Num(p.ymin) << ":" << Num(p.ymax) << "]\n";
  body << "plot ";
  for (size_t i = 0; i < p.series.size(); ++i) {
    if (i) body << ", ";
    body << "$s" << i << " using 1:2 with " << (p.points ? "linespoints" : "lines")
         << " lw 2 pt " << (i % 7 + 1) << " title " << Quote(p.series[i].title);
  }
  if (p.series.empty()) body << "NaN notitle";
  Render(data.str(), body.str(), stem, formats, 800, 500);
}

std::pair<int, int> BestCell(const GridPlot& g) {
  std::pair<int, int> best{-1, -1};
  double bv = 0;
  for (size_t iy = 0; iy < g.values.size(); ++iy)
    for (size_t ix = 0; ix < g.values[iy].size(); ++ix) {
      const double v = g.values[iy][ix];
      if (!std::isfinite(v)) continue;
      if (best.first < 0 || (g.best_is_max ? v > bv : v < bv)) {
        bv = v;
        best = {static_cast<int>(iy), static_cast<int>(ix)};
      }
    }
  return best;
}

namespace {
// Tic labels at integer positions; every `stride`-th label when there are many.
std::string Tics(const std::vector<std::string>& labels, size_t stride = 1) {
  std::ostringstream s;
  s << "(";
  bool first = true;
  for (size_t i = 0; i < labels.size(); i += stride) {
    s << (first ? "" : ", ") << Quote(labels[i]) << " " << i;
    first = false;
  }
  s << ")";
  return s.str();
}
}  // namespace

void PlotHeatmap(const GridPlot& g, const fs::path& stem, const PlotFormats& formats) {
  std::ostringstream data, body;
  data << "$grid << EOD\n";
  for (size_t iy = 0; iy < g.values.size(); ++iy)
    for (size_t ix = 0; ix < g.values[iy].size(); ++ix)
      data << ix << " " << iy << " " << Num(g.values[iy][ix]) << "\n";
  data << "EOD\n";
  const int nx = static_cast<int>(g.xtics.size()), ny = static_cast<int>(g.ytics.size());
  body << "set title " << Quote(g.title) << "\n"
       << "set xlabel " << Quote(g.xlabel) << "\nset ylabel " << Quote(g.ylabel) << "\n"
       << "set cblabel " << Quote(g.zlabel) << "\n"
       << "set xtics " << Tics(g.xtics) << "\nset ytics " << Tics(g.ytics) << "\n"
       << "set xrange [-0.5:" << nx - 0.5 << "]\nset yrange [-0.5:" << ny - 0.5 << "]\n"
       << "set cbrange [" << Num(g.zmin) << ":" << Num(g.zmax) << "]\n"
       << "set palette defined (0 '#313695', 0.25 '#74add1', 0.5 '#ffffbf', 0.75 '#f46d43', 1 '#a50026')\n"
       << "unset key\nset tics out nomirror\n";
  const auto best = BestCell(g);
  if (best.first >= 0)
    body << "set object 1 rect from " << best.second - 0.5 << "," << best.first - 0.5 << " to "
         << best.second + 0.5 << "," << best.first + 0.5
         << " front fillstyle empty border lc rgb 'black' lw 3\n";
  const int font = (nx > 14 || ny > 14) ? 6 : 8;
  body << "plot $grid using 1:2:3 with image, "
       << "$grid using 1:2:($3 == $3 ? sprintf('%.2f', $3) : '') with labels font 'Sans," << font
       << "' tc rgb 'black'";
  Render(data.str(), body.str(), stem, formats, 40 * std::max(nx, 8) + 260,
         30 * std::max(ny, 8) + 160);
}

void PlotSurface(const GridPlot& g, const fs::path& stem, const PlotFormats& formats) {
  std::ostringstream data, body;
  data << "$grid << EOD\n";
  for (size_t iy = 0; iy < g.values.size(); ++iy) {
    for (size_t ix = 0; ix < g.values[iy].size(); ++ix)
      data << ix << " " << iy << " " << Num(g.values[iy][ix]) << "\n";
    data << "\n";
  }
  data << "EOD\n";
  body << "set title " << Quote(g.title) << "\n"
       << "set xlabel " << Quote(g.xlabel) << "\nset ylabel " << Quote(g.ylabel) << "\n"
       << "set zlabel " << Quote(g.zlabel) << " rotate parallel\n"
       << "set xtics " << Tics(g.xtics, g.xtics.size() > 10 ? 2 : 1) << " offset 0,-0.5\nset ytics "
       << Tics(g.ytics, g.ytics.size() > 10 ? 2 : 1) << "\n"
       << "set zrange [" << Num(g.zmin) << ":" << Num(g.zmax) << "]\n"
       << "set cbrange [" << Num(g.zmin) << ":" << Num(g.zmax) << "]\n"
       << "set palette defined (0 '#313695', 0.25 '#74add1', 0.5 '#ffffbf', 0.75 '#f46d43', 1 '#a50026')\n"
       << "set view 55, 35\nset pm3d depthorder border lc rgb '#444444' lw 0.5\nset hidden3d\n"
       << "unset key\nset ticslevel 0\n"
       << "splot $grid using 1:2:3 with pm3d";
  Render(data.str(), body.str(), stem, formats, 800, 600);
}

}  // namespace janus
