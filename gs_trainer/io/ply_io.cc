#include "gs_trainer/io/ply_io.h"

#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

std::vector<std::string> PropertyNames(int K) {
  std::vector<std::string> names = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
  for (int j = 0; j < 3 * (K - 1); ++j) names.push_back("f_rest_" + std::to_string(j));
  names.push_back("opacity");
  for (int j = 0; j < 3; ++j) names.push_back("scale_" + std::to_string(j));
  for (int j = 0; j < 4; ++j) names.push_back("rot_" + std::to_string(j));
  return names;
}

}  // namespace

void WriteGaussianPly(const std::string& path, const GaussianParams& params) {
  params.CheckShapes();
  const int K = params.K();
  const std::vector<std::string> names = PropertyNames(K);
  const size_t n = params.Size();
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) THROW_ERROR("Cannot write " << path);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex " << n << "\n";
    for (const std::string& name : names) out << "property float " << name << "\n";
    out << "end_header\n";
    std::vector<float> row(names.size());
    for (size_t i = 0; i < n; ++i) {
      size_t c = 0;
      for (int a = 0; a < 3; ++a) row[c++] = params.means[i * 3 + a];
      for (int a = 0; a < 3; ++a) row[c++] = 0.f;
      for (int a = 0; a < 3; ++a) row[c++] = params.sh[(i * K) * 3 + a];
      for (int ch = 0; ch < 3; ++ch)  // channel-major f_rest
        for (int k = 1; k < K; ++k) row[c++] = params.sh[(i * K + k) * 3 + ch];
      row[c++] = params.opacity_logits[i];
      for (int a = 0; a < 3; ++a) row[c++] = params.log_scales[i * 3 + a];
      for (int a = 0; a < 4; ++a) row[c++] = params.quats[i * 4 + a];
      out.write(reinterpret_cast<const char*>(row.data()), row.size() * sizeof(float));
    }
    if (!out) THROW_ERROR("Failed writing " << path << " (disk full?)");
  });
}

GaussianParams ReadGaussianPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) THROW_ERROR("Cannot open PLY file " << path);
  std::string line;
  std::getline(in, line);
  if (line != "ply") THROW_ERROR(path << " is not a PLY file");
  int64_t n = -1;
  std::vector<std::string> props;
  bool binary_le = false;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (word == "format") {
      std::string fmt;
      ss >> fmt;
      binary_le = fmt == "binary_little_endian";
    } else if (word == "element") {
      std::string what;
      ss >> what >> n;
      if (what != "vertex") THROW_ERROR(path << ": unexpected element '" << what << "'");
    } else if (word == "property") {
      std::string type, name;
      ss >> type >> name;
      if (type != "float") THROW_ERROR(path << ": property " << name << " is " << type << ", expected float");
      props.push_back(name);
    } else if (word == "end_header") {
      break;
    }
  }
  if (!binary_le) THROW_ERROR(path << ": only binary_little_endian PLY files are supported");
  if (n < 0) THROW_ERROR(path << ": no vertex element");
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < props.size(); ++i) col[props[i]] = i;
  int num_rest = 0;
  while (col.count("f_rest_" + std::to_string(num_rest))) ++num_rest;
  GaussianParams p;
  p.sh_degree = -1;
  for (int d = 0; d <= 3; ++d)
    if (3 * (NumShCoeffs(d) - 1) == num_rest) p.sh_degree = d;
  if (p.sh_degree < 0) THROW_ERROR(path << ": " << num_rest << " f_rest properties match no SH degree");
  auto need = [&](const std::string& name) {
    auto it = col.find(name);
    if (it == col.end()) THROW_ERROR(path << ": missing property " << name);
    return it->second;
  };
  const int K = p.K();
  p.Resize(n);
  std::vector<float> row(props.size());
  // Column of every value, looked up by name.
  std::vector<size_t> c_mean(3), c_dc(3), c_scale(3), c_rot(4), c_rest(num_rest);
  const char* xyz[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    c_mean[a] = need(xyz[a]);
    c_dc[a] = need("f_dc_" + std::to_string(a));
    c_scale[a] = need("scale_" + std::to_string(a));
  }
  for (int a = 0; a < 4; ++a) c_rot[a] = need("rot_" + std::to_string(a));
  for (int j = 0; j < num_rest; ++j) c_rest[j] = need("f_rest_" + std::to_string(j));
  const size_t c_opacity = need("opacity");
  for (int64_t i = 0; i < n; ++i) {
    in.read(reinterpret_cast<char*>(row.data()), row.size() * sizeof(float));
    if (!in) THROW_ERROR(path << " is truncated at vertex " << i << " of " << n);
    for (int a = 0; a < 3; ++a) {
      p.means[i * 3 + a] = row[c_mean[a]];
      p.sh[(i * K) * 3 + a] = row[c_dc[a]];
      p.log_scales[i * 3 + a] = row[c_scale[a]];
    }
    for (int ch = 0; ch < 3; ++ch)
      for (int k = 1; k < K; ++k) p.sh[(i * K + k) * 3 + ch] = row[c_rest[ch * (K - 1) + (k - 1)]];
    p.opacity_logits[i] = row[c_opacity];
    for (int a = 0; a < 4; ++a) p.quats[i * 4 + a] = row[c_rot[a]];
  }
  return p;
}

}  // namespace salientgs
