#pragma once
/// @file The map's 2D layers as files: PNG images and map_server's YAML (so that
/// `rosrun map_server map_server vegetation.yaml` serves them as nav_msgs/OccupancyGrid), plus
/// the colourised pictures of the report (the paper's Fig. 7 and Fig. 8). No image library:
/// the PNG writer stores its pixels in uncompressed deflate blocks (every PNG decoder reads
/// them; files are about one byte per cell and pixel channel), and the reader reads exactly
/// such files (it refuses compressed deflate blocks with a clear error).
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/map/grid2d.hpp"

namespace vegetation_nav {

/// An 8-bit image, `channels` 1 (gray) or 3 (RGB), rows top first, pixels interleaved.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<uint8_t> pixels;  ///< width * height * channels

  Image() = default;
  Image(int w, int h, int c, uint8_t fill = 0)
      : width(w), height(h), channels(c),
        pixels(static_cast<std::size_t>(w) * h * c, fill) {}
  uint8_t* at(int x, int y) { return &pixels[(static_cast<std::size_t>(y) * width + x) * channels]; }
  const uint8_t* at(int x, int y) const {
    return &pixels[(static_cast<std::size_t>(y) * width + x) * channels];
  }
};

/// PNG bytes of `img` (8-bit gray or RGB, no interlace, filter 0, stored deflate blocks).
/// Empty string if the image is malformed (size mismatch, channels not 1 or 3, empty).
std::string encodePng(const Image& img);
/// Decodes what encodePng writes (any PNG filter; gray, gray+alpha, RGB, RGBA are read, alpha
/// dropped; 8-bit only; stored deflate blocks only). False + *err otherwise.
bool decodePng(const std::string& data, Image* out, std::string* err);
bool writePng(const std::string& path, const Image& img, std::string* err);  ///< atomic
bool readPng(const std::string& path, Image* out, std::string* err);

/// What a map_server YAML holds (http://wiki.ros.org/map_server, "YAML format").
struct MapServerYaml {
  std::string image;        ///< relative to the YAML's directory, or absolute
  double resolution = 0.1;  ///< [m/pixel]
  double origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;  ///< [m, m, rad] lower-left pixel
  int negate = 0;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  std::string mode = "trinary";  ///< trinary | scale | raw
};

/// Writes `yaml_path` and the PNG beside it (same name, .png): map_server mode `raw`, one gray
/// pixel per cell holding the cell's value as a byte (0..100; -1 unknown = 255), the top image
/// row being the grid's highest y. map_server's raw mode gives back exactly the grid's int8
/// values (its OccupancyGrid data), so the round trip is lossless. `extra` lines (`key: value`,
/// ignored by map_server) are appended, e.g. the elevation's scale. Atomic writes.
bool writeMapServerGrid(const std::string& yaml_path, const Grid2D<int8_t>& grid,
                        const std::vector<std::pair<std::string, std::string>>& extra,
                        std::string* err);
/// Reads a map_server YAML + image into an int8 grid with map_server's rules (modes trinary,
/// scale and raw; negate; thresholds; p = (255 - gray) / 255). Only origin_yaw 0 is accepted.
/// False + *err naming the file on a missing key, a bad value or an unreadable image.
bool readMapServerGrid(const std::string& yaml_path, Grid2D<int8_t>* grid, std::string* err,
                       MapServerYaml* yaml = nullptr);

/// The elevation layer [m] as int8 0..100 over [z_min, z_max] (clamped), NaN -> -1 (the
/// VegetationMap nodelet's elevation OccupancyGrid uses the same scale).
Grid2D<int8_t> elevationToPercent(const Grid2D<float>& elevation, double z_min, double z_max);

/// A picture of the vegetation layer like the paper's Fig. 7: P(v) from blue (street, 0) to
/// green (vegetation, 100), unknown light gray, and cells whose `cost` is lethal (100) dark
/// gray (`cost` may be empty or of another geometry: then not drawn). `scale` pixels per cell.
Image vegetationPicture(const Grid2D<int8_t>& vegetation, const Grid2D<int8_t>& cost, int scale = 1);
/// Draws a polyline of metric points (grid frame) onto a picture made from a grid of that
/// geometry (vegetationPicture with the same `scale`), `width` pixels wide.
void drawPath(Image* img, const Grid2D<int8_t>& geometry, int scale,
              const std::vector<std::pair<double, double>>& path, const uint8_t rgb[3], int width = 3);

}  // namespace vegetation_nav
