// A voxel hash grid over a subset of a cloud's points: points sorted by cell (counting sort), an
// open-addressing table from integer cell coordinates to the cell's range. The spatial index of
// segmentation/ (k nearest neighbours for normals, radius queries for growth and merging).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace scenelab::detail {

class VoxelGrid {
 public:
  /// Indexes xyz[i] for i in `points` (all finite) with cubic cells of side `cell` (> 0).
  void build(const std::vector<Eigen::Vector3f>& xyz, const std::vector<std::uint32_t>& points,
             float cell) {
    cell_ = cell;
    inv_cell_ = 1.0f / cell;
    const std::size_t n = points.size();
    std::size_t capacity = 64;
    while (capacity < 2 * n + 2) capacity *= 2;
    // The number of cells is not known beforehand: start at 2n slots (at most n cells).
    keys_.assign(capacity, kEmpty);
    values_.assign(capacity, 0);
    mask_ = capacity - 1;
    std::vector<std::uint32_t> cell_of_input(n);
    std::vector<std::uint32_t> count;
    count.reserve(n / 4 + 16);
    cell_keys_.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint64_t key = key_of(xyz[points[k]]);
      std::size_t slot = hash(key) & mask_;
      while (true) {
        if (keys_[slot] == key) break;
        if (keys_[slot] == kEmpty) {
          keys_[slot] = key;
          values_[slot] = static_cast<std::uint32_t>(count.size());
          count.push_back(0);
          cell_keys_.push_back(key);
          break;
        }
        slot = (slot + 1) & mask_;
      }
      const std::uint32_t c = values_[slot];
      cell_of_input[k] = c;
      ++count[c];
    }
    const std::size_t cells = count.size();
    cell_begin_.assign(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) cell_begin_[c + 1] = cell_begin_[c] + count[c];
    std::vector<std::uint32_t> fill(cell_begin_.begin(), cell_begin_.end() - 1);
    order_.resize(n);
    pos_.resize(n);
    cell_of_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t c = cell_of_input[k];
      const std::uint32_t at = fill[c]++;
      order_[at] = points[k];
      pos_[at] = xyz[points[k]];
      cell_of_[at] = c;
    }
  }

  float cell() const { return cell_; }
  std::size_t size() const { return order_.size(); }
  std::size_t num_cells() const { return cell_begin_.empty() ? 0 : cell_begin_.size() - 1; }
  /// Original point index at sorted position s.
  std::uint32_t original(std::size_t s) const { return order_[s]; }
  const Eigen::Vector3f& position(std::size_t s) const { return pos_[s]; }
  std::uint32_t cell_of(std::size_t s) const { return cell_of_[s]; }
  std::uint32_t cell_begin(std::uint32_t c) const { return cell_begin_[c]; }
  std::uint32_t cell_end(std::uint32_t c) const { return cell_begin_[c + 1]; }
  const std::vector<std::uint32_t>& order() const { return order_; }

  /// Cell id at integer coordinates, or -1 when the cell holds no point.
  std::int64_t find(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
    const std::uint64_t key = pack(ix, iy, iz);
    std::size_t slot = hash(key) & mask_;
    while (true) {
      const std::uint64_t k = keys_[slot];
      if (k == key) return values_[slot];
      if (k == kEmpty) return -1;
      slot = (slot + 1) & mask_;
    }
  }

  std::int64_t coord(float v) const { return static_cast<std::int64_t>(std::floor(v * inv_cell_)); }

  /// Calls f(cell id) for every non-empty cell meeting the box [lo, hi].
  template <class F>
  void for_each_cell(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, F&& f) const {
    const std::int64_t x0 = coord(lo.x()), x1 = coord(hi.x());
    const std::int64_t y0 = coord(lo.y()), y1 = coord(hi.y());
    const std::int64_t z0 = coord(lo.z()), z1 = coord(hi.z());
    for (std::int64_t x = x0; x <= x1; ++x)
      for (std::int64_t y = y0; y <= y1; ++y)
        for (std::int64_t z = z0; z <= z1; ++z) {
          const std::int64_t c = find(x, y, z);
          if (c >= 0) f(static_cast<std::uint32_t>(c));
        }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static constexpr std::int64_t kBias = std::int64_t{1} << 20;

  static std::uint64_t pack(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
    // 21 bits per axis: cells within +-2^20 of the origin (1 cm cells: +-10 km).
    const auto u = [](std::int64_t v) {
      return static_cast<std::uint64_t>(std::clamp<std::int64_t>(v + kBias, 0, 2 * kBias - 1));
    };
    return (u(ix) << 42) | (u(iy) << 21) | u(iz);
  }
  std::uint64_t key_of(const Eigen::Vector3f& p) const {
    return pack(coord(p.x()), coord(p.y()), coord(p.z()));
  }
  static std::size_t hash(std::uint64_t key) {
    key ^= key >> 31;
    key *= 0x9E3779B97F4A7C15ull;
    key ^= key >> 29;
    return static_cast<std::size_t>(key);
  }

  float cell_ = 1.0f;
  float inv_cell_ = 1.0f;
  std::size_t mask_ = 0;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::vector<std::uint64_t> cell_keys_;
  std::vector<std::uint32_t> cell_begin_;
  std::vector<std::uint32_t> order_;
  std::vector<Eigen::Vector3f> pos_;
  std::vector<std::uint32_t> cell_of_;
};

}  // namespace scenelab::detail
