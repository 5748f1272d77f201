// Union-find and connected components over image indices.
#pragma once

#include <numeric>
#include <utility>
#include <vector>

namespace salientgs {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0); }
  size_t Find(size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Returns false when already joined.
  bool Union(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }
  size_t Size(size_t x) { return size_[Find(x)]; }

 private:
  std::vector<size_t> parent_;
  std::vector<size_t> size_;
};

// Marks (1) the images of the largest connected component of `edges` among
// the images with active[i] != 0; returns its size.
inline int LargestComponent(int num_images, const std::vector<std::pair<int, int>>& edges,
                            const std::vector<char>& active, std::vector<char>* in_component) {
  UnionFind uf(num_images);
  for (const auto& [a, b] : edges) {
    if (active[a] && active[b]) uf.Union(a, b);
  }
  int best_root = -1;
  size_t best_size = 0;
  for (int i = 0; i < num_images; ++i) {
    if (active[i] && uf.Size(i) > best_size) {
      best_size = uf.Size(i);
      best_root = static_cast<int>(uf.Find(i));
    }
  }
  in_component->assign(num_images, 0);
  for (int i = 0; i < num_images; ++i) {
    (*in_component)[i] = active[i] && best_root >= 0 && static_cast<int>(uf.Find(i)) == best_root;
  }
  return static_cast<int>(best_size);
}

}  // namespace salientgs
