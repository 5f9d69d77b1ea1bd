// The grid files process_bag writes: PNG encode/decode, map_server YAML + PNG round trip
// (lossless raw mode), map_server's trinary/scale rules on read, corrupt files refused, and
// (where ImageMagick is installed) an independent PNG decoder agreeing with ours.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/map/grid_files.hpp"

using namespace vegetation_nav;

namespace {

std::string tmpDir() {
  char tmpl[] = "/tmp/test_grid_files_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

Grid2D<int8_t> randomGrid(int nx, int ny, uint32_t seed) {
  Grid2D<int8_t> g(-12.3, 45.6, 0.1, nx, ny, -1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(-1, 100);
  for (auto& v : g.data()) v = static_cast<int8_t>(u(rng));
  return g;
}

}  // namespace

TEST(GridFiles, PngRoundTripGrayAndRgb) {
  for (int channels : {1, 3}) {
    // > 65535 bytes of image data: several stored deflate blocks
    Image img(301, 250, channels);
    std::mt19937 rng(channels);
    for (auto& p : img.pixels) p = static_cast<uint8_t>(rng());
    const std::string png = encodePng(img);
    ASSERT_FALSE(png.empty());
    Image back;
    std::string err;
    ASSERT_TRUE(decodePng(png, &back, &err)) << err;
    EXPECT_EQ(back.width, img.width);
    EXPECT_EQ(back.height, img.height);
    EXPECT_EQ(back.channels, channels);
    EXPECT_EQ(back.pixels, img.pixels);
  }
  EXPECT_TRUE(encodePng(Image(0, 3, 1)).empty());
  Image bad(4, 4, 3);
  bad.pixels.pop_back();
  EXPECT_TRUE(encodePng(bad).empty());
}

TEST(GridFiles, MapServerRawRoundTripIsLossless) {
  const std::string dir = tmpDir();
  const Grid2D<int8_t> g = randomGrid(317, 211, 7);
  std::string err;
  ASSERT_TRUE(writeMapServerGrid(dir + "/veg.yaml", g, {{"layer", "vegetation"}}, &err)) << err;
  Grid2D<int8_t> back;
  MapServerYaml y;
  ASSERT_TRUE(readMapServerGrid(dir + "/veg.yaml", &back, &err, &y)) << err;
  EXPECT_EQ(y.image, "veg.png");
  EXPECT_EQ(y.mode, "raw");
  EXPECT_EQ(y.negate, 0);
  EXPECT_DOUBLE_EQ(y.resolution, 0.1);
  EXPECT_NEAR(back.originX(), -12.3, 1e-9);
  EXPECT_NEAR(back.originY(), 45.6, 1e-9);
  ASSERT_EQ(back.sizeX(), g.sizeX());
  ASSERT_EQ(back.sizeY(), g.sizeY());
  EXPECT_EQ(back.data(), g.data());
  // Orientation: cell (0, 0) (lowest y) is the bottom-left pixel of the image.
  Image img;
  ASSERT_TRUE(readPng(dir + "/veg.png", &img, &err)) << err;
  EXPECT_EQ(*img.at(0, img.height - 1), static_cast<uint8_t>(g.at(0, 0)));
  EXPECT_EQ(*img.at(img.width - 1, 0), static_cast<uint8_t>(g.at(g.sizeX() - 1, g.sizeY() - 1)));
  std::string yaml;
  ASSERT_TRUE(readFile(dir + "/veg.yaml", &yaml, &err));
  for (const char* key : {"image:", "resolution:", "origin:", "negate:", "occupied_thresh:",
                          "free_thresh:", "mode:", "layer: vegetation"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key;
}

TEST(GridFiles, MapServerTrinaryAndScaleRules) {
  const std::string dir = tmpDir();
  Image img(4, 1, 1);
  img.pixels = {0, 254, 206, 128};  // occ = 1.0, 0.004, 0.192, 0.498
  std::string err;
  ASSERT_TRUE(writePng(dir + "/m.png", img, &err)) << err;
  for (const std::string mode : {"trinary", "scale"}) {
    ASSERT_TRUE(writeFileAtomic(dir + "/m.yaml",
                                "image: m.png\nresolution: 0.05\norigin: [1.0, 2.0, 0.0]\n"
                                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: " +
                                    mode + "\n",
                                &err));
    Grid2D<int8_t> g;
    ASSERT_TRUE(readMapServerGrid(dir + "/m.yaml", &g, &err)) << err;
    ASSERT_EQ(g.sizeX(), 4);
    EXPECT_EQ(g.at(0, 0), 100);
    EXPECT_EQ(g.at(1, 0), 0);
    EXPECT_EQ(g.at(2, 0), 0);  // just below free_thresh
    if (mode == "trinary") EXPECT_EQ(g.at(3, 0), -1);
    else EXPECT_EQ(g.at(3, 0), static_cast<int8_t>(1 + 98 * (127.0 / 255 - 0.196) / (0.65 - 0.196)));
  }
  // negate flips black and white
  ASSERT_TRUE(writeFileAtomic(dir + "/n.yaml",
                              "image: m.png\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 1\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
                              &err));
  Grid2D<int8_t> g;
  ASSERT_TRUE(readMapServerGrid(dir + "/n.yaml", &g, &err)) << err;
  EXPECT_EQ(g.at(0, 0), 0);
  EXPECT_EQ(g.at(1, 0), 100);
}

TEST(GridFiles, CorruptFilesAreRefused) {
  const std::string dir = tmpDir();
  std::string err;
  const Grid2D<int8_t> g = randomGrid(20, 10, 3);
  ASSERT_TRUE(writeMapServerGrid(dir + "/c.yaml", g, {}, &err)) << err;
  std::string png;
  ASSERT_TRUE(readFile(dir + "/c.png", &png, &err));
  Image img;
  std::string flipped = png;
  flipped[flipped.size() / 2] ^= 0x5a;
  EXPECT_FALSE(decodePng(flipped, &img, &err));
  EXPECT_NE(err.find("CRC"), std::string::npos) << err;
  EXPECT_FALSE(decodePng(png.substr(0, png.size() - 20), &img, &err));
  EXPECT_FALSE(decodePng("GIF89a....", &img, &err));
  ASSERT_TRUE(writeFileAtomic(dir + "/c.png", png.substr(0, 40), &err));
  Grid2D<int8_t> back;
  EXPECT_FALSE(readMapServerGrid(dir + "/c.yaml", &back, &err));
  EXPECT_NE(err.find("c.png"), std::string::npos) << err;
  ASSERT_TRUE(writeFileAtomic(dir + "/d.yaml", "image: c.png\nresolution: 0.1\n", &err));
  EXPECT_FALSE(readMapServerGrid(dir + "/d.yaml", &back, &err));
  EXPECT_NE(err.find("origin"), std::string::npos) << err;
  EXPECT_FALSE(readMapServerGrid(dir + "/missing.yaml", &back, &err));
}

// Our PNGs must decode in a standard decoder, not only in ours.
TEST(GridFiles, ImageMagickDecodesOurPng) {
  if (access("/usr/bin/convert", X_OK) != 0) GTEST_SKIP() << "no /usr/bin/convert";
  const std::string dir = tmpDir();
  Image img(37, 23, 3);
  std::mt19937 rng(11);
  for (auto& p : img.pixels) p = static_cast<uint8_t>(rng());
  std::string err;
  ASSERT_TRUE(writePng(dir + "/i.png", img, &err)) << err;
  const std::string cmd = "/usr/bin/convert " + dir + "/i.png -depth 8 rgb:" + dir + "/i.rgb";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::string rgb;
  ASSERT_TRUE(readFile(dir + "/i.rgb", &rgb, &err)) << err;
  ASSERT_EQ(rgb.size(), img.pixels.size());
  EXPECT_EQ(0, std::memcmp(rgb.data(), img.pixels.data(), rgb.size()));
}

TEST(GridFiles, PictureColoursAndPath) {
  Grid2D<int8_t> veg(0.0, 0.0, 0.5, 4, 2, -1), cost(0.0, 0.0, 0.5, 4, 2, -1);
  veg.at(0, 0) = 0;
  veg.at(1, 0) = 100;
  cost.at(2, 0) = 100;
  const Image img = vegetationPicture(veg, cost, 2);
  ASSERT_EQ(img.width, 8);
  ASSERT_EQ(img.height, 4);
  const uint8_t* street = img.at(0, 3);  // cell (0, 0): bottom-left
  const uint8_t* grass = img.at(2, 3);
  EXPECT_GT(street[2], street[1]);  // blue
  EXPECT_GT(grass[1], grass[2]);    // green
  EXPECT_EQ(img.at(4, 3)[0], 70);   // obstacle
  EXPECT_EQ(img.at(0, 0)[0], 225);  // unknown
  Image p = img;
  const uint8_t red[3] = {255, 0, 0};
  drawPath(&p, veg, 2, {{0.1, 0.9}, {1.9, 0.9}}, red, 1);  // along the top row of cells
  EXPECT_EQ(p.at(0, 0)[0], 255);
  EXPECT_EQ(p.at(7, 0)[0], 255);
  EXPECT_NE(p.at(0, 3)[0], 255);
}
