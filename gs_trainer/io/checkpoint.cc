#include "gs_trainer/io/checkpoint.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

// Version 2 added the pose state, version 3 the intrinsics state, version 4 the held-out poses,
// the track points and the sampler state, version 5 the logs and timings (older files still
// read, without what they lack).
constexpr char kMagic[8] = {'S', 'G', 'S', 'C', 'K', 'P', 'T', '5'};
constexpr char kMagicVersion4[8] = {'S', 'G', 'S', 'C', 'K', 'P', 'T', '4'};
constexpr char kMagicVersion3[8] = {'S', 'G', 'S', 'C', 'K', 'P', 'T', '3'};
constexpr char kMagicVersion2[8] = {'S', 'G', 'S', 'C', 'K', 'P', 'T', '2'};

class Writer {
 public:
  explicit Writer(std::ofstream* out) : out_(out) {}
  template <typename T>
  void Pod(const T& v) { out_->write(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <typename T>
  void Vector(const std::vector<T>& v) {
    Pod<uint64_t>(v.size());
    out_->write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void String(const std::string& s) { Vector(std::vector<char>(s.begin(), s.end())); }
  void Params(const GaussianParams& p) {
    Pod<int32_t>(p.sh_degree);
    Vector(p.means); Vector(p.log_scales); Vector(p.quats); Vector(p.opacity_logits); Vector(p.sh);
  }

 private:
  std::ofstream* out_;
};

// Reads the blocks of a checkpoint of `size` bytes; every count is checked against what is
// left, so a corrupt count is an error, never a giant allocation.
class Reader {
 public:
  Reader(std::istream* in, uint64_t size, const std::string& path) : in_(in), left_(size), path_(path) {}
  template <typename T>
  T Pod() {
    T v;
    Take(sizeof(T));
    in_->read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!*in_) THROW_ERROR("Checkpoint " << path_ << " is truncated");
    return v;
  }
  template <typename T>
  std::vector<T> Vector() {
    const uint64_t n = Pod<uint64_t>();
    if (n > left_ / sizeof(T)) THROW_ERROR("Checkpoint " << path_ << " is truncated or corrupt (block of " << n << ")");
    Take(n * sizeof(T));
    std::vector<T> v(n);
    in_->read(reinterpret_cast<char*>(v.data()), n * sizeof(T));
    if (!*in_) THROW_ERROR("Checkpoint " << path_ << " is truncated");
    return v;
  }
  void ExpectEnd() const {
    if (left_ != 0) THROW_ERROR("Checkpoint " << path_ << " has " << left_ << " bytes after its end");
  }
  std::string String() {
    const std::vector<char> c = Vector<char>();
    return std::string(c.begin(), c.end());
  }
  GaussianParams Params() {
    GaussianParams p;
    p.sh_degree = Pod<int32_t>();
    p.means = Vector<float>(); p.log_scales = Vector<float>(); p.quats = Vector<float>();
    p.opacity_logits = Vector<float>(); p.sh = Vector<float>();
    p.CheckShapes();
    return p;
  }

 private:
  void Take(uint64_t bytes) {
    if (bytes > left_) THROW_ERROR("Checkpoint " << path_ << " is truncated");
    left_ -= bytes;
  }
  std::istream* in_;
  uint64_t left_;
  std::string path_;
};

TrainingCheckpoint ParseCheckpointStream(std::istream* in, uint64_t size, const std::string& path) {
  char magic[8];
  if (size < sizeof(magic) || !in->read(magic, sizeof(magic)))
    THROW_ERROR(path << " is not a gs_train checkpoint (or one of another version)");
  const std::string m(magic, 8);
  const int version = m == std::string(kMagic, 8)         ? 5
                      : m == std::string(kMagicVersion4, 8) ? 4
                      : m == std::string(kMagicVersion3, 8) ? 3
                      : m == std::string(kMagicVersion2, 8) ? 2
                                                            : 0;
  if (version == 0) THROW_ERROR(path << " is not a gs_train checkpoint (or one of another version)");
  Reader r(in, size - sizeof(magic), path);
  TrainingCheckpoint c;
  c.iteration = r.Pod<int32_t>();
  c.num_train_views = r.Pod<int32_t>();
  c.params = r.Params();
  c.optimizer.m = r.Params();
  c.optimizer.v = r.Params();
  for (int64_t& s : c.optimizer.steps) s = r.Pod<int64_t>();
  c.rng_state = r.String();
  c.image_order = r.Vector<int>();
  c.order_position = r.Pod<int32_t>();
  c.pose_state = r.Vector<double>();
  if (version >= 3) c.intrinsics_state = r.Vector<double>();
  if (version >= 4) {
    c.scene_fingerprint = r.String();
    c.held_out_pose_state = r.Vector<double>();
    c.track_points.xyz = r.Vector<float>();
    c.track_points.m = r.Vector<float>();
    c.track_points.v = r.Vector<float>();
    c.track_points.steps = r.Pod<int64_t>();
    c.sampler_state.values = r.Vector<float>();
    c.sampler_state.rng = r.String();
    if (c.track_points.m.size() != c.track_points.xyz.size() || c.track_points.v.size() != c.track_points.xyz.size())
      THROW_ERROR("Checkpoint " << path << " is inconsistent (track point moments)");
  }
  if (version >= 5) {
    c.train_seconds = r.Pod<double>();
    c.iterations_trained = r.Pod<int64_t>();
    for (CheckpointRecords* records : {&c.training_log, &c.eval_log}) {
      records->record_size = r.Pod<uint32_t>();
      records->bytes = r.Vector<char>();
      if (records->record_size == 0 ? !records->bytes.empty() : records->bytes.size() % records->record_size != 0)
        THROW_ERROR("Checkpoint " << path << " is inconsistent (log records)");
    }
    if (!std::isfinite(c.train_seconds) || c.train_seconds < 0 || c.iterations_trained < 0)
      THROW_ERROR("Checkpoint " << path << " is corrupt (training time)");
  }
  r.ExpectEnd();
  if (c.optimizer.m.Size() != c.params.Size() || c.optimizer.v.Size() != c.params.Size() ||
      c.optimizer.m.sh_degree != c.params.sh_degree || c.optimizer.v.sh_degree != c.params.sh_degree)
    THROW_ERROR("Checkpoint " << path << " is inconsistent (moments vs parameters)");
  if (c.iteration < 0 || c.num_train_views < 0 || c.order_position < 0)
    THROW_ERROR("Checkpoint " << path << " is corrupt (negative counters)");
  return c;
}

}  // namespace

void WriteCheckpoint(const std::string& path, const TrainingCheckpoint& c) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) THROW_ERROR("Cannot write checkpoint " << path);
    out.write(kMagic, sizeof(kMagic));
    Writer w(&out);
    w.Pod<int32_t>(c.iteration);
    w.Pod<int32_t>(c.num_train_views);
    w.Params(c.params);
    w.Params(c.optimizer.m);
    w.Params(c.optimizer.v);
    for (int64_t s : c.optimizer.steps) w.Pod<int64_t>(s);
    w.String(c.rng_state);
    w.Vector(c.image_order);
    w.Pod<int32_t>(c.order_position);
    w.Vector(c.pose_state);
    w.Vector(c.intrinsics_state);
    w.String(c.scene_fingerprint);
    w.Vector(c.held_out_pose_state);
    w.Vector(c.track_points.xyz);
    w.Vector(c.track_points.m);
    w.Vector(c.track_points.v);
    w.Pod<int64_t>(c.track_points.steps);
    w.Vector(c.sampler_state.values);
    w.String(c.sampler_state.rng);
    w.Pod<double>(c.train_seconds);
    w.Pod<int64_t>(c.iterations_trained);
    for (const CheckpointRecords* records : {&c.training_log, &c.eval_log}) {
      w.Pod<uint32_t>(records->record_size);
      w.Vector(records->bytes);
    }
    out.flush();
    if (!out) THROW_ERROR("Failed writing checkpoint " << path << " (disk full?)");
  });
}

TrainingCheckpoint ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) THROW_ERROR("Cannot open checkpoint " << path << " (nothing to resume)");
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  return ParseCheckpointStream(&in, size, path);
}

TrainingCheckpoint ParseCheckpoint(const std::string& bytes, const std::string& source) {
  std::istringstream in(bytes);
  return ParseCheckpointStream(&in, bytes.size(), source);
}

}  // namespace salientgs
