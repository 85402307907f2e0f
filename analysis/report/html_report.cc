#include "analysis/report/html_report.h"

#include <sstream>

#include "core/io.h"

namespace fs = std::filesystem;

namespace janus {

std::string HtmlReport::Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void HtmlReport::Section(const std::string& heading) {
  body_ += "<h2>" + Escape(heading) + "</h2>\n";
}

void HtmlReport::Paragraph(const std::string& text) { body_ += "<p>" + Escape(text) + "</p>\n"; }

void HtmlReport::Figure(const fs::path& dir, const std::string& stem, const std::string& caption) {
  std::string links;
  for (const char* ext : {".pdf", ".svg"})
    if (fs::exists(dir / (stem + ext)))
      links += " <a href=\"" + Escape(stem + ext) + "\">" + std::string(ext + 1) + "</a>";
  body_ += "<figure><a href=\"" + Escape(stem + ".png") + "\"><img src=\"" +
           Escape(stem + ".png") + "\" alt=\"" + Escape(caption) + "\"></a><figcaption>" +
           Escape(caption) + links + "</figcaption></figure>\n";
}

void HtmlReport::Table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream s;
  s << "<table><thead><tr>";
  for (const auto& h : header) s << "<th>" << Escape(h) << "</th>";
  s << "</tr></thead><tbody>\n";
  for (const auto& r : rows) {
    s << "<tr>";
    for (const auto& c : r) s << "<td>" << Escape(c) << "</td>";
    s << "</tr>\n";
  }
  s << "</tbody></table>\n";
  body_ += s.str();
}

void HtmlReport::Preformatted(const std::string& text) {
  body_ += "<pre>" + Escape(text) + "</pre>\n";
}

void HtmlReport::Write(const fs::path& path) const {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << Escape(title_)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}"
       "figure{display:inline-block;margin:0.5em;vertical-align:top}"
       "figure img{max-width:560px;border:1px solid #ccc}"
       "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px "
       "6px;font-size:90%}pre{background:#f4f4f4;padding:0.5em;overflow:auto}</style>"
       "</head><body>\n<h1>"
    << Escape(title_) << "</h1>\n"
    << body_ << "</body></html>\n";
  WriteFileAtomic(path, s.str());
}

}  // namespace janus
