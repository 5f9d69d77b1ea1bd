#pragma once
/// @file A small ROS-free 2D raster (origin, resolution, size, row-major cells, x fastest) for
/// the map's 2D layers; the nodelet converts it to nav_msgs/OccupancyGrid (same conventions:
/// cell (ix, iy) covers origin + [ix, ix + 1) * resolution, data[iy * size_x + ix]).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace vegetation_nav {

template <typename T>
class Grid2D {
 public:
  Grid2D() = default;
  Grid2D(double origin_x, double origin_y, double resolution, int size_x, int size_y, T fill)
      : origin_x_(origin_x), origin_y_(origin_y), resolution_(resolution), size_x_(size_x),
        size_y_(size_y), fill_(fill),
        data_(static_cast<std::size_t>(std::max(0, size_x)) * std::max(0, size_y), fill) {}

  double originX() const { return origin_x_; }  ///< [m] lower-left corner
  double originY() const { return origin_y_; }  ///< [m]
  double resolution() const { return resolution_; }  ///< [m] cell edge
  int sizeX() const { return size_x_; }
  int sizeY() const { return size_y_; }
  T fillValue() const { return fill_; }
  bool empty() const { return data_.empty(); }

  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < size_x_ && iy < size_y_; }
  /// Cell of a metric point; false if outside.
  bool cellOf(double x, double y, int* ix, int* iy) const {
    if (!(resolution_ > 0)) return false;
    const double fx = std::floor((x - origin_x_) / resolution_);
    const double fy = std::floor((y - origin_y_) / resolution_);
    if (!(fx >= 0 && fy >= 0 && fx < size_x_ && fy < size_y_)) return false;
    *ix = static_cast<int>(fx);
    *iy = static_cast<int>(fy);
    return true;
  }
  double cellCenterX(int ix) const { return origin_x_ + (ix + 0.5) * resolution_; }
  double cellCenterY(int iy) const { return origin_y_ + (iy + 0.5) * resolution_; }

  T& at(int ix, int iy) { return data_[static_cast<std::size_t>(iy) * size_x_ + ix]; }
  const T& at(int ix, int iy) const { return data_[static_cast<std::size_t>(iy) * size_x_ + ix]; }
  /// The cell's value, or the fill value outside the grid.
  T get(int ix, int iy) const { return inside(ix, iy) ? at(ix, iy) : fill_; }
  const std::vector<T>& data() const { return data_; }
  std::vector<T>& data() { return data_; }

  /// Changes the geometry to (origin, size) keeping every cell that lies in both (cells are
  /// matched by position, so the new origin must be the old one plus whole cells: dx, dy).
  void reshape(int dx_cells, int dy_cells, int size_x, int size_y) {
    std::vector<T> nd(static_cast<std::size_t>(std::max(0, size_x)) * std::max(0, size_y), fill_);
    for (int iy = 0; iy < size_y_; ++iy) {
      const int ny = iy - dy_cells;
      if (ny < 0 || ny >= size_y) continue;
      for (int ix = 0; ix < size_x_; ++ix) {
        const int nx = ix - dx_cells;
        if (nx < 0 || nx >= size_x) continue;
        nd[static_cast<std::size_t>(ny) * size_x + nx] = at(ix, iy);
      }
    }
    origin_x_ += dx_cells * resolution_;
    origin_y_ += dy_cells * resolution_;
    size_x_ = size_x;
    size_y_ = size_y;
    data_.swap(nd);
  }
  void setGeometry(double origin_x, double origin_y, double resolution, int size_x, int size_y) {
    *this = Grid2D(origin_x, origin_y, resolution, size_x, size_y, fill_);
  }
  void setFill(T fill) { fill_ = fill; }
  void clear() { std::fill(data_.begin(), data_.end(), fill_); }

 private:
  double origin_x_ = 0.0, origin_y_ = 0.0, resolution_ = 0.0;
  int size_x_ = 0, size_y_ = 0;
  T fill_ = T();
  std::vector<T> data_;
};

}  // namespace vegetation_nav
