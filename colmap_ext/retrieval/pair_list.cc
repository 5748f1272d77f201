#include "colmap_ext/retrieval/pair_list.h"

#include <fstream>
#include <sstream>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

void CheckPairListName(const std::string& name) {
  if (name.empty()) THROW_ERROR("An image has an empty name; it cannot be written to a pair list");
  for (char c : name) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      THROW_ERROR("Image name \"" << name << "\" contains whitespace, which COLMAP's pair list "
                                  << "(NAME1 NAME2) cannot express; rename the image");
    }
  }
}

void WritePairList(const std::string& path, const std::vector<ImageNamePair>& pairs) {
  for (const auto& [a, b] : pairs) {
    CheckPairListName(a);
    CheckPairListName(b);
  }
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) THROW_ERROR("Cannot write the pair list " << path << " (is the folder writable?)");
    for (const auto& [a, b] : pairs) out << a << ' ' << b << '\n';
    out.close();
    if (!out) THROW_ERROR("Writing the pair list " << path << " failed (disk full?)");
  });
}

std::vector<ImageNamePair> ReadPairList(const std::string& path) {
  std::ifstream in(path);
  if (!in) THROW_ERROR("Cannot read the pair list " << path);
  std::vector<ImageNamePair> pairs;
  std::string line;
  while (std::getline(in, line)) {
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> tokens = Split(line, " ", false);
    if (tokens.size() < 2 || tokens[0].empty() || tokens[1].empty()) {
      THROW_ERROR("Malformed line in pair list " << path << ": \"" << line << "\"");
    }
    pairs.emplace_back(tokens[0], tokens[1]);
  }
  return pairs;
}

}  // namespace salientgs
