// The pair list that COLMAP's `matches_importer --match_type pairs` reads:
// one `NAME1 NAME2` per line, a single ASCII space between the names
// (colmap_interface.md section 6.1).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace salientgs {

using ImageNamePair = std::pair<std::string, std::string>;

// Throws salientgs::Error when a name cannot be expressed in the format
// (empty, or containing whitespace: COLMAP splits on the space).
void CheckPairListName(const std::string& name);

// Writes the list atomically (temporary file, then rename); throws a clear
// error naming the path when it cannot be written.
void WritePairList(const std::string& path, const std::vector<ImageNamePair>& pairs);

// Reads a pair list as COLMAP does: trims lines, skips empty and '#' lines,
// takes the first two space-separated tokens.
std::vector<ImageNamePair> ReadPairList(const std::string& path);

}  // namespace salientgs
