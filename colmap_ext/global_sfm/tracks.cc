#include "colmap_ext/global_sfm/tracks.h"

#include <algorithm>
#include <array>

#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool TrackOptions::Check() const {
  CHECK_OPTION_ENUM(conflict_policy);
  CHECK_OPTION_GE(min_track_size, 2);
  return true;
}

namespace {

// Union-find whose sets remember their images (sorted), so a join that would
// put two keypoints of one image together can be refused. A singleton's list is
// left empty (its image is image_of[root]): most keypoints never join a set
// with more than one member, so this saves an allocation per keypoint.
class ConflictFreeUnionFind {
 public:
  explicit ConflictFreeUnionFind(const std::vector<int>& image_of)
      : uf_(image_of.size()), image_of_(image_of), images_(image_of.size()) {}
  size_t Find(size_t x) { return uf_.Find(x); }
  // Returns false when the sets conflict (and leaves them apart).
  bool UnionIfConsistent(size_t a, size_t b) {
    const size_t ra = uf_.Find(a), rb = uf_.Find(b);
    if (ra == rb) return true;
    std::vector<int>& ia = images_[ra];
    std::vector<int>& ib = images_[rb];
    std::vector<int> merged;
    if (ia.empty() && ib.empty()) {
      const int x = image_of_[ra], y = image_of_[rb];
      if (x == y) return false;
      merged = {std::min(x, y), std::max(x, y)};
    } else if (ia.empty() || ib.empty()) {
      std::vector<int>& list = ia.empty() ? ib : ia;
      const int image = image_of_[ia.empty() ? ra : rb];
      const auto pos = std::lower_bound(list.begin(), list.end(), image);
      if (pos != list.end() && *pos == image) return false;
      list.insert(pos, image);
      merged.swap(list);
    } else {
      // Two-pointer scan for a shared image.
      size_t p = 0, q = 0;
      while (p < ia.size() && q < ib.size()) {
        if (ia[p] == ib[q]) return false;
        ia[p] < ib[q] ? ++p : ++q;
      }
      merged.reserve(ia.size() + ib.size());
      std::merge(ia.begin(), ia.end(), ib.begin(), ib.end(), std::back_inserter(merged));
    }
    std::vector<int>().swap(ia);
    std::vector<int>().swap(ib);
    uf_.Union(ra, rb);
    images_[uf_.Find(ra)] = std::move(merged);
    return true;
  }

 private:
  UnionFind uf_;
  const std::vector<int>& image_of_;
  std::vector<std::vector<int>> images_;
};

}  // namespace

Tracks BuildTracks(const TrackOptions& options, ViewGraph* graph, TrackSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper track options");
  TrackSummary local;
  TrackSummary& s = summary ? *summary : local;
  s = TrackSummary();
  const int n = static_cast<int>(graph->images.size());
  std::vector<size_t> offset(n + 1, 0);
  for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + graph->images[i].keypoints.size();
  std::vector<int> image_of(offset[n]);
  for (int i = 0; i < n; ++i) std::fill(image_of.begin() + offset[i], image_of.begin() + offset[i + 1], i);
  const auto node = [&](int image, int kp) { return offset[image] + kp; };

  std::vector<int> used_pairs;
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    const ImagePair& pair = graph->pairs[p];
    if (graph->images[pair.image_idx1].registered && graph->images[pair.image_idx2].registered) used_pairs.push_back(p);
    graph->pairs[p].match_active.assign(pair.matches.size(), 0);
  }

  ConflictFreeUnionFind uf(image_of);
  if (options.conflict_policy == TrackConflictPolicy::kSplit) {
    // Best matches first: error buckets (an O(M) stand-in for a full sort).
    const std::array<float, 5> bucket_limits{{1e-3f, 3e-3f, 1e-2f, 3e-2f, 1e30f}};
    float lower = -1.0f;
    for (float upper : bucket_limits) {
      for (int p : used_pairs) {
        const ImagePair& pair = graph->pairs[p];
        const bool trusted = pair.valid_rotation;
        for (size_t k = 0; k < pair.matches.size(); ++k) {
          const float e = trusted ? pair.match_errors[k] : 1e29f;
          if (!(e > lower && e <= upper)) continue;
          if (!uf.UnionIfConsistent(node(pair.image_idx1, pair.matches[k](0)), node(pair.image_idx2, pair.matches[k](1)))) {
            ++s.num_refused_matches;
          }
        }
      }
      lower = upper;
    }
  }

  UnionFind plain(offset[n]);
  const bool drop = options.conflict_policy == TrackConflictPolicy::kDrop;
  if (drop) {
    for (int p : used_pairs) {
      const ImagePair& pair = graph->pairs[p];
      for (const Eigen::Vector2i& m : pair.matches) plain.Union(node(pair.image_idx1, m(0)), node(pair.image_idx2, m(1)));
    }
  }
  // Each keypoint's root once: the finds hop through a large array at random,
  // so the grouping below and the match masks read this table instead.
  std::vector<size_t> root(offset[n]);
  for (size_t x = 0; x < offset[n]; ++x) root[x] = drop ? plain.Find(x) : uf.Find(x);
  const auto root_of = [&](size_t x) { return root[x]; };

  // Group observations by root; keep nodes that are part of some match.
  std::vector<char> matched(offset[n], 0);
  for (int p : used_pairs) {
    const ImagePair& pair = graph->pairs[p];
    for (const Eigen::Vector2i& m : pair.matches) {
      matched[node(pair.image_idx1, m(0))] = 1;
      matched[node(pair.image_idx2, m(1))] = 1;
    }
  }
  std::vector<std::pair<size_t, size_t>> by_root;  // (root, node)
  for (size_t x = 0; x < offset[n]; ++x) {
    if (matched[x]) by_root.emplace_back(root_of(x), x);
  }
  std::sort(by_root.begin(), by_root.end());
  Tracks tracks;
  std::vector<char> kept_root(offset[n], 0);
  for (size_t a = 0; a < by_root.size();) {
    size_t b = a;
    while (b < by_root.size() && by_root[b].first == by_root[a].first) ++b;
    // A track with two keypoints of one image: its nodes sort by image, so they are neighbours.
    const auto group_end = by_root.begin() + static_cast<std::ptrdiff_t>(b);
    const bool conflict =
        std::adjacent_find(by_root.begin() + static_cast<std::ptrdiff_t>(a), group_end,
                           [&](const auto& x, const auto& y) { return image_of[x.second] == image_of[y.second]; }) !=
        group_end;
    if (conflict) ++s.num_dropped_tracks;
    if (!conflict && static_cast<int>(b - a) >= options.min_track_size) {
      for (size_t k = a; k < b; ++k) {
        const size_t x = by_root[k].second;
        tracks.observations.push_back({image_of[x], static_cast<int>(x - offset[image_of[x]])});
      }
      tracks.offsets.push_back(tracks.observations.size());
      kept_root[by_root[a].first] = 1;
    }
    a = b;
  }
  for (int p : used_pairs) {
    ImagePair& pair = graph->pairs[p];
    for (size_t k = 0; k < pair.matches.size(); ++k) {
      const size_t r1 = root_of(node(pair.image_idx1, pair.matches[k](0)));
      const size_t r2 = root_of(node(pair.image_idx2, pair.matches[k](1)));
      pair.match_active[k] = r1 == r2 && kept_root[r1];
      if (!pair.match_active[k]) ++s.num_inactive_matches;
    }
  }
  s.num_tracks = tracks.NumTracks();
  s.num_observations = tracks.NumObservations();
  return tracks;
}

}  // namespace salientgs
