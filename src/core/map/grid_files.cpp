#include "vegetation_nav/core/map/grid_files.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/io/key_value_file.hpp"

namespace vegetation_nav {

namespace {

const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

const std::array<uint32_t, 256>& crcTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  return table;
}

uint32_t crc32(const unsigned char* p, std::size_t n, uint32_t crc = 0) {
  const auto& t = crcTable();
  crc ^= 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) crc = t[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return crc ^ 0xffffffffu;
}

uint32_t adler32(const unsigned char* p, std::size_t n) {
  uint32_t a = 1, b = 0;
  while (n > 0) {
    const std::size_t k = std::min<std::size_t>(n, 5552);  // no overflow before the modulo
    for (std::size_t i = 0; i < k; ++i) {
      a += p[i];
      b += a;
    }
    a %= 65521u;
    b %= 65521u;
    p += k;
    n -= k;
  }
  return (b << 16) | a;
}

void put32(std::string* s, uint32_t v) {
  for (int sh = 24; sh >= 0; sh -= 8) s->push_back(static_cast<char>((v >> sh) & 0xff));
}

uint32_t get32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

void putChunk(std::string* out, const char type[4], const std::string& data) {
  put32(out, static_cast<uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out->append(body);
  put32(out, crc32(reinterpret_cast<const unsigned char*>(body.data()), body.size()));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

std::string directoryOf(const std::string& path) {
  const std::size_t s = path.find_last_of('/');
  return s == std::string::npos ? std::string() : path.substr(0, s + 1);
}

std::string baseName(const std::string& path) {
  const std::size_t s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

}  // namespace

std::string encodePng(const Image& img) {
  if (img.width <= 0 || img.height <= 0 || (img.channels != 1 && img.channels != 3) ||
      img.pixels.size() != static_cast<std::size_t>(img.width) * img.height * img.channels)
    return std::string();
  const std::size_t row = static_cast<std::size_t>(img.width) * img.channels;
  std::string raw;
  raw.reserve((row + 1) * img.height);
  for (int y = 0; y < img.height; ++y) {
    raw.push_back('\0');  // filter: none
    raw.append(reinterpret_cast<const char*>(&img.pixels[y * row]), row);
  }
  std::string z;
  z.reserve(raw.size() + raw.size() / 65535 * 5 + 16);
  z.push_back(0x78);  // deflate, 32 K window
  z.push_back(0x01);  // no dictionary, fastest; (0x78 * 256 + 0x01) % 31 == 0
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? 1 : 0);  // BFINAL, BTYPE 00 = stored
    z.push_back(static_cast<char>(n & 0xff));
    z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xff));
    z.push_back(static_cast<char>((~n >> 8) & 0xff));
    z.append(raw, pos, n);
    pos += n;
  } while (pos < raw.size());
  put32(&z, adler32(reinterpret_cast<const unsigned char*>(raw.data()), raw.size()));

  std::string out(reinterpret_cast<const char*>(kSignature), 8);
  std::string ihdr;
  put32(&ihdr, static_cast<uint32_t>(img.width));
  put32(&ihdr, static_cast<uint32_t>(img.height));
  ihdr.push_back(8);                              // bit depth
  ihdr.push_back(img.channels == 1 ? 0 : 2);      // gray / RGB
  ihdr.push_back(0);                              // deflate
  ihdr.push_back(0);                              // adaptive filtering
  ihdr.push_back(0);                              // no interlace
  putChunk(&out, "IHDR", ihdr);
  putChunk(&out, "IDAT", z);
  putChunk(&out, "IEND", std::string());
  return out;
}

bool decodePng(const std::string& data, Image* out, std::string* err) {
  auto fail = [&](const std::string& why) {
    if (err) *err = why;
    return false;
  };
  const auto* d = reinterpret_cast<const unsigned char*>(data.data());
  if (data.size() < 8 || std::memcmp(d, kSignature, 8) != 0) return fail("not a PNG file");
  std::size_t pos = 8;
  uint32_t width = 0, height = 0;
  int color = -1, channels = 0;
  std::string z;
  bool end = false;
  while (!end) {
    if (pos + 12 > data.size()) return fail("truncated PNG (no IEND)");
    const uint32_t len = get32(d + pos);
    if (len > data.size() - pos - 12) return fail("truncated PNG chunk");
    const std::string type(data, pos + 4, 4);
    if (crc32(d + pos + 4, len + 4) != get32(d + pos + 8 + len))
      return fail("PNG chunk " + type + ": CRC mismatch");
    const unsigned char* c = d + pos + 8;
    if (type == "IHDR") {
      if (len != 13) return fail("bad IHDR");
      width = get32(c);
      height = get32(c + 4);
      color = c[9];
      if (c[8] != 8) return fail("PNG bit depth " + std::to_string(c[8]) + " (only 8 is read)");
      if (c[10] != 0 || c[11] != 0) return fail("unknown PNG compression or filter method");
      if (c[12] != 0) return fail("interlaced PNG (not read)");
      switch (color) {
        case 0: channels = 1; break;
        case 2: channels = 3; break;
        case 4: channels = 2; break;
        case 6: channels = 4; break;
        default: return fail("PNG colour type " + std::to_string(color) + " (palette) not read");
      }
      if (width == 0 || height == 0 || width > (1u << 16) || height > (1u << 16))
        return fail("PNG size " + std::to_string(width) + " x " + std::to_string(height));
    } else if (type == "IDAT") {
      z.append(reinterpret_cast<const char*>(c), len);
    } else if (type == "IEND") {
      end = true;
    }
    pos += 12 + len;
  }
  if (channels == 0) return fail("PNG without IHDR");
  // zlib stream of stored deflate blocks.
  const auto* zp = reinterpret_cast<const unsigned char*>(z.data());
  if (z.size() < 6 || (zp[0] & 0x0f) != 8 || ((zp[0] << 8) | zp[1]) % 31 != 0 || (zp[1] & 0x20))
    return fail("PNG image data: bad zlib header");
  std::string raw;
  const std::size_t row = static_cast<std::size_t>(width) * channels;
  raw.reserve((row + 1) * height);
  std::size_t zpos = 2;
  for (bool last = false; !last;) {
    if (zpos + 5 > z.size()) return fail("PNG image data truncated");
    const unsigned char h = zp[zpos];
    last = h & 1;
    if (((h >> 1) & 3) != 0)
      return fail("PNG image data uses compressed deflate blocks (this reader reads the "
                  "uncompressed files writePng writes; convert others with e.g. "
                  "`convert in.png -define png:compression-level=0 out.png`)");
    const unsigned n = zp[zpos + 1] | (zp[zpos + 2] << 8);
    const unsigned nn = zp[zpos + 3] | (zp[zpos + 4] << 8);
    if ((n ^ 0xffffu) != nn) return fail("PNG image data: corrupt stored block");
    zpos += 5;
    if (zpos + n > z.size()) return fail("PNG image data truncated");
    raw.append(z, zpos, n);
    zpos += n;
  }
  if (zpos + 4 > z.size() ||
      get32(zp + zpos) != adler32(reinterpret_cast<const unsigned char*>(raw.data()), raw.size()))
    return fail("PNG image data: checksum mismatch");
  if (raw.size() != (row + 1) * height) return fail("PNG image data has the wrong size");
  // Unfilter (bytes per pixel = channels at 8 bits), then drop alpha.
  std::vector<uint8_t> px(row * height);
  for (uint32_t y = 0; y < height; ++y) {
    const unsigned char f = static_cast<unsigned char>(raw[y * (row + 1)]);
    const auto* src = reinterpret_cast<const unsigned char*>(raw.data()) + y * (row + 1) + 1;
    uint8_t* cur = &px[y * row];
    const uint8_t* prev = y ? &px[(y - 1) * row] : nullptr;
    for (std::size_t i = 0; i < row; ++i) {
      const int a = i >= static_cast<std::size_t>(channels) ? cur[i - channels] : 0;
      const int b = prev ? prev[i] : 0;
      const int cc = prev && i >= static_cast<std::size_t>(channels) ? prev[i - channels] : 0;
      int v = src[i];
      switch (f) {
        case 0: break;
        case 1: v += a; break;
        case 2: v += b; break;
        case 3: v += (a + b) / 2; break;
        case 4: v += paeth(a, b, cc); break;
        default: return fail("PNG row " + std::to_string(y) + ": unknown filter " + std::to_string(f));
      }
      cur[i] = static_cast<uint8_t>(v & 0xff);
    }
  }
  const int keep = (channels == 2 || channels == 4) ? channels - 1 : channels;
  Image img(static_cast<int>(width), static_cast<int>(height), keep);
  for (std::size_t i = 0, n = std::size_t(width) * height; i < n; ++i)
    for (int k = 0; k < keep; ++k) img.pixels[i * keep + k] = px[i * channels + k];
  *out = std::move(img);
  return true;
}

bool writePng(const std::string& path, const Image& img, std::string* err) {
  const std::string bytes = encodePng(img);
  if (bytes.empty()) {
    if (err) *err = path + ": malformed image (" + std::to_string(img.width) + " x " +
                    std::to_string(img.height) + " x " + std::to_string(img.channels) + ")";
    return false;
  }
  return writeFileAtomic(path, bytes, err);
}

bool readPng(const std::string& path, Image* out, std::string* err) {
  std::string data;
  if (!readFile(path, &data, err)) return false;
  if (!decodePng(data, out, err)) {
    if (err) *err = path + ": " + *err;
    return false;
  }
  return true;
}

bool writeMapServerGrid(const std::string& yaml_path, const Grid2D<int8_t>& grid,
                        const std::vector<std::pair<std::string, std::string>>& extra,
                        std::string* err) {
  if (grid.empty()) {
    if (err) *err = yaml_path + ": empty grid";
    return false;
  }
  std::string png = yaml_path;
  const std::size_t dot = png.rfind('.');
  if (dot != std::string::npos && png.find('/', dot) == std::string::npos) png.resize(dot);
  png += ".png";
  Image img(grid.sizeX(), grid.sizeY(), 1);
  for (int iy = 0; iy < grid.sizeY(); ++iy)  // top image row = highest y
    for (int ix = 0; ix < grid.sizeX(); ++ix)
      *img.at(ix, grid.sizeY() - 1 - iy) = static_cast<uint8_t>(grid.at(ix, iy));
  if (!writePng(png, img, err)) return false;
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "image: %s\nresolution: %.9g\norigin: [%.9g, %.9g, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
                "# raw: every pixel is the cell's OccupancyGrid value (0..100, 255 = -1 unknown)\n"
                "mode: raw\n",
                baseName(png).c_str(), grid.resolution(), grid.originX(), grid.originY());
  std::string yaml = buf;
  for (const auto& kv : extra) yaml += kv.first + ": " + kv.second + "\n";
  return writeFileAtomic(yaml_path, yaml, err);
}

bool readMapServerGrid(const std::string& yaml_path, Grid2D<int8_t>* grid, std::string* err,
                       MapServerYaml* yaml_out) {
  auto fail = [&](const std::string& why) {
    if (err) *err = yaml_path + ": " + why;
    return false;
  };
  KeyValueFile f;
  std::string e;
  if (!f.load(yaml_path, &e)) return fail(e);
  MapServerYaml y;
  std::vector<double> origin;
  long negate = 0;
  if (!f.getString("image", &y.image, &e) || !f.getDouble("resolution", &y.resolution, &e) ||
      !f.getDoubleList("origin", &origin, &e) || !f.getDouble("occupied_thresh", &y.occupied_thresh, &e) ||
      !f.getDouble("free_thresh", &y.free_thresh, &e))
    return fail(e);
  if (f.has("negate") && !f.getInt("negate", &negate, &e)) return fail(e);
  if (f.has("mode") && !f.getString("mode", &y.mode, &e)) return fail(e);
  y.negate = negate ? 1 : 0;
  if (origin.size() != 3) return fail("origin must be [x, y, yaw]");
  y.origin_x = origin[0];
  y.origin_y = origin[1];
  y.origin_yaw = origin[2];
  if (!(y.resolution > 0)) return fail("resolution must be > 0");
  if (y.origin_yaw != 0.0) return fail("a rotated origin (yaw != 0) is not supported");
  if (y.mode != "trinary" && y.mode != "scale" && y.mode != "raw")
    return fail("unknown mode '" + y.mode + "' (trinary, scale or raw)");
  if (y.mode != "raw" && !(y.free_thresh < y.occupied_thresh))
    return fail("free_thresh must be below occupied_thresh");
  Image img;
  const std::string png = y.image.size() && y.image[0] == '/' ? y.image : directoryOf(yaml_path) + y.image;
  if (!readPng(png, &img, &e)) return fail(e);
  Grid2D<int8_t> g(y.origin_x, y.origin_y, y.resolution, img.width, img.height, -1);
  for (int py = 0; py < img.height; ++py)
    for (int px = 0; px < img.width; ++px) {
      const uint8_t* p = img.at(px, py);
      double avg = 0;
      for (int k = 0; k < img.channels; ++k) avg += p[k];
      avg /= img.channels;
      if (y.negate) avg = 255.0 - avg;
      int v;
      if (y.mode == "raw") {
        v = static_cast<int8_t>(static_cast<uint8_t>(avg));
      } else {
        const double occ = (255.0 - avg) / 255.0;
        if (occ > y.occupied_thresh) v = 100;
        else if (occ < y.free_thresh) v = 0;
        else if (y.mode == "trinary") v = -1;
        else v = static_cast<int>(1 + 98 * (occ - y.free_thresh) / (y.occupied_thresh - y.free_thresh));
      }
      g.at(px, img.height - 1 - py) = static_cast<int8_t>(v);
    }
  *grid = std::move(g);
  if (yaml_out) *yaml_out = y;
  return true;
}

Grid2D<int8_t> elevationToPercent(const Grid2D<float>& elevation, double z_min, double z_max) {
  Grid2D<int8_t> g(elevation.originX(), elevation.originY(), elevation.resolution(),
                   elevation.sizeX(), elevation.sizeY(), -1);
  const double span = z_max > z_min ? z_max - z_min : 1.0;
  for (std::size_t i = 0; i < elevation.data().size(); ++i) {
    const float z = elevation.data()[i];
    if (!std::isfinite(z)) continue;
    const double f = std::min(1.0, std::max(0.0, (z - z_min) / span));
    g.data()[i] = static_cast<int8_t>(std::lround(100.0 * f));
  }
  return g;
}

Image vegetationPicture(const Grid2D<int8_t>& veg, const Grid2D<int8_t>& cost, int scale) {
  scale = std::max(1, scale);
  Image img(veg.sizeX() * scale, veg.sizeY() * scale, 3, 0);
  const bool with_cost = cost.sizeX() == veg.sizeX() && cost.sizeY() == veg.sizeY() &&
                         cost.originX() == veg.originX() && cost.originY() == veg.originY();
  for (int iy = 0; iy < veg.sizeY(); ++iy)
    for (int ix = 0; ix < veg.sizeX(); ++ix) {
      uint8_t rgb[3] = {225, 225, 225};  // unknown
      const int v = veg.at(ix, iy);
      if (with_cost && cost.at(ix, iy) >= 100) {
        rgb[0] = rgb[1] = rgb[2] = 70;  // obstacle
      } else if (v >= 0) {
        const double f = std::min(100, v) / 100.0;  // blue (street) -> green (vegetation)
        rgb[0] = static_cast<uint8_t>(20);
        rgb[1] = static_cast<uint8_t>(std::lround(60 + 140 * f));
        rgb[2] = static_cast<uint8_t>(std::lround(220 - 190 * f));
      }
      for (int sy = 0; sy < scale; ++sy)
        for (int sx = 0; sx < scale; ++sx) {
          uint8_t* p = img.at(ix * scale + sx, (veg.sizeY() - 1 - iy) * scale + sy);
          p[0] = rgb[0];
          p[1] = rgb[1];
          p[2] = rgb[2];
        }
    }
  return img;
}

void drawPath(Image* img, const Grid2D<int8_t>& g, int scale,
              const std::vector<std::pair<double, double>>& path, const uint8_t rgb[3], int width) {
  if (!img || img->channels != 3 || path.empty() || !(g.resolution() > 0)) return;
  scale = std::max(1, scale);
  const double ppm = scale / g.resolution();  // pixels per metre
  auto toPx = [&](double x, double y, double* px, double* py) {
    *px = (x - g.originX()) * ppm;
    *py = img->height - (y - g.originY()) * ppm;
  };
  const int r = std::max(0, width / 2);
  auto dot = [&](double px, double py) {
    const int cx = static_cast<int>(std::floor(px)), cy = static_cast<int>(std::floor(py));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= img->width || y >= img->height) continue;
        uint8_t* p = img->at(x, y);
        p[0] = rgb[0];
        p[1] = rgb[1];
        p[2] = rgb[2];
      }
  };
  for (std::size_t i = 0; i < path.size(); ++i) {
    double x0, y0, x1, y1;
    toPx(path[i].first, path[i].second, &x0, &y0);
    if (i + 1 == path.size()) {
      dot(x0, y0);
      break;
    }
    toPx(path[i + 1].first, path[i + 1].second, &x1, &y1);
    const int steps = std::max(1, static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0))));
    for (int k = 0; k <= steps; ++k) dot(x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps);
  }
}

}  // namespace vegetation_nav
