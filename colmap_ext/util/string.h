// Small string helpers shared by parsers.
#pragma once

#include <string>
#include <vector>

namespace salientgs {

std::string Trim(const std::string& s);
// Splits on any of `delims`; empty fields are kept unless skip_empty.
std::vector<std::string> Split(const std::string& s, const std::string& delims, bool skip_empty = false);
bool StartsWith(const std::string& s, const std::string& prefix);
bool EndsWith(const std::string& s, const std::string& suffix);
std::string ToLower(std::string s);
// Formats a duration in seconds as "1h02m", "3m05s" or "4.2s".
std::string FormatDuration(double seconds);

}  // namespace salientgs
