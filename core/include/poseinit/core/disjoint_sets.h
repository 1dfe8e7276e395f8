// Copyright poseinit authors. Disjoint sets (union-find) as a vector of
// parent links, for the components of trees, meshes and voxel runs.
#pragma once

#include <vector>

namespace poseinit {

/// The root of element `x` in the forest of parent links `parent` (a root is
/// its own parent), halving the path from `x` on the way (each element on it
/// is linked to its grandparent). The roots do not change.
/// `x` converts to the vector's index type (it is not deduced from it).
template <typename Index>
Index FindRoot(std::vector<Index>& parent, typename std::vector<Index>::value_type x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace poseinit
