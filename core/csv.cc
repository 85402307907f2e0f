#include "core/csv.h"

#include <utility>

namespace janus {

std::vector<std::string> SplitFields(std::string_view text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(sep, start);
    if (end == std::string_view::npos) {
      out.emplace_back(text.substr(start));
      return out;
    }
    out.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
}

CsvReader::CsvReader(std::string text, char sep) : text_(std::move(text)), sep_(sep) {}

bool CsvReader::Next() {
  while (pos_ < text_.size()) {
    const size_t end = text_.find('\n', pos_);
    const size_t stop = end == std::string::npos ? text_.size() : end;
    line_.assign(text_, pos_, stop - pos_);
    pos_ = end == std::string::npos ? text_.size() : end + 1;
    ++line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (line_.empty()) continue;
    fields_ = SplitFields(line_, sep_);
    return true;
  }
  return false;
}

}  // namespace janus
