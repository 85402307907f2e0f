// Number formatting shared by result tables, file names and reports.
#pragma once

#include <string>

namespace janus {

// The shortest text that reads back (strtod) as exactly `v`; integral values below 1e15
// without exponent or decimal point ("50", not "5e+01"); "nan", "inf", "-inf".
std::string ShortestDouble(double v);

// `s` as a JSON string literal: quoted, with ", \ and control characters escaped.
std::string JsonQuote(const std::string& s);

}  // namespace janus
