// CSV as janus writes and reads it (poses.csv, matches.csv, ground_truth_*.csv, the depth
// quality tables) and the separated lists inside single fields: fields are separated by one
// character, nothing is quoted (no janus field holds its separator), a line may end in
// "\r\n". The one place where such text is split.
//
// Usage:
//   CsvReader csv(ReadFile(path));
//   while (csv.Next())
//     if (csv.fields().size() != 12) Fail(path, csv.line_number(), "expected 12 fields");
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace janus {

// The fields of `text` split at `sep`, none dropped: n separators give n + 1 fields, so
// "a,,b," has four ("a", "", "b", "") and "" has one ("").
std::vector<std::string> SplitFields(std::string_view text, char sep = ',');

// Reads CSV text one line at a time, skipping empty lines (after a trailing '\r' is removed).
class CsvReader {
 public:
  explicit CsvReader(std::string text, char sep = ',');
  // Advances to the next non-empty line; false when there is none.
  bool Next();
  // 1-based line number of the current line in the text (empty lines counted).
  int line_number() const { return line_number_; }
  // The current line without its line end.
  const std::string& line() const { return line_; }
  // The current line's fields (SplitFields).
  const std::vector<std::string>& fields() const { return fields_; }

 private:
  std::string text_;
  char sep_;
  size_t pos_ = 0;  // Start of the next line in text_.
  int line_number_ = 0;
  std::string line_;
  std::vector<std::string> fields_;
};

}  // namespace janus
