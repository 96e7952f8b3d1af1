#pragma once
// Disjoint sets over 0..n-1 with path halving. The smaller index becomes the root, so the
// component ids that callers derive from find() do not depend on the order of the joins.

#include <algorithm>
#include <numeric>
#include <vector>

namespace ph {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(static_cast<size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[size_t(x)] != x) x = parent_[size_t(x)] = parent_[size_t(parent_[size_t(x)])];
    return x;
  }
  // Returns true when a and b were in different sets.
  bool join(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent_[size_t(std::max(a, b))] = std::min(a, b);
    return true;
  }
  int size() const { return int(parent_.size()); }

 private:
  std::vector<int> parent_;
};

}  // namespace ph
