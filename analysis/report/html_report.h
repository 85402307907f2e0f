// A self-contained HTML report: sections of figures (PNG with links to PDF/SVG), tables,
// preformatted text (the resolved configuration) and timings. Written atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace janus {

class HtmlReport {
 public:
  explicit HtmlReport(std::string title) : title_(std::move(title)) {}

  void Section(const std::string& heading);
  void Paragraph(const std::string& text);  // Escaped.
  // A figure: `stem` relative to the report's folder (stem.png shown; .pdf/.svg linked
  // when present next to it).
  void Figure(const std::filesystem::path& report_dir, const std::string& stem,
              const std::string& caption);
  void Table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows);
  void Preformatted(const std::string& text);
  void Write(const std::filesystem::path& path) const;

  static std::string Escape(const std::string& s);

 private:
  std::string title_;
  std::string body_;
};

}  // namespace janus
