#pragma once
/// @file The simulated world: a material raster and height field (the ground, incl. curbs,
/// ramps, ditches and the grass canopy) plus 3D primitives (walls, buildings, trunks, bushes,
/// boxes, columns), with ray casting accelerated by coarse grids. Map frame, z up, metres.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/sim/material.hpp"

namespace vegetation_nav {
namespace sim {

/// Human-readable material name ("asphalt", ...), "unknown" for out-of-range ids.
const char* materialName(Material m);

/// A solid primitive standing in the world.
struct Primitive {
  enum class Type : uint8_t { Box = 0, Cylinder = 1, Ellipsoid = 2 };
  Type type = Type::Box;
  Material material = Material::Box;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m] map
  /// [m] Box: half extents (x, y, z in the box frame); Cylinder: (radius, radius, half height)
  /// (vertical axis); Ellipsoid: semi-axes (x, y, z in the box frame).
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  double yaw = 0.0;  ///< [rad] rotation about z (Box, Ellipsoid)
};

/// The grass canopy as a turbid medium: leaf area spread through the layer between the support
/// and the canopy top, so a beam's first return comes from a blade inside the canopy, at a depth
/// drawn from the gap probability exp(-G * L(depth) / cos(theta)) (Monsi & Saeki 1953, Nilson
/// 1971; sources and measured effects in docs/simulator.md). The draw is a hash of the world seed
/// and the 3 mm spot where the beam enters the canopy: blades are static, runs are deterministic.
struct CanopyConfig {
  /// true (default): the turbid medium; false (config/sim_canopy_opaque.yaml): the canopy top
  /// is an opaque surface, the envelope (the simulator before issue 12; docs/simulator.md,
  /// "Grass canopy").
  bool volume = true;
  double grass_leaf_area_index = 4.5;             ///< [m^2/m^2] dense mown turf
  double dry_grass_leaf_area_index = 2.5;         ///< [m^2/m^2] dry, sparser patches
  double tile_joint_grass_leaf_area_index = 1.5;  ///< [m^2/m^2] tufts in the tile joints
  double leaf_projection = 0.5;   ///< G: leaf area projected on the beam (spherical leaf angles)
  double profile_exponent = 1.0;  ///< p: leaf area density grows as (depth below the top)^p
  /// Share [0, 1] of the grass and dry-grass cells that lie in unmown patches (where the
  /// mower did not pass: along trees, lawn edges); 0 = the scenarios' mown heights only.
  double unmown_share = 0.0;
  double unmown_height_min_m = 0.08;  ///< [m] canopy height range of unmown patches (one
  double unmown_height_max_m = 0.15;  ///< [m] height per patch, varying smoothly between them)
  /// true (default since issue 12): a beam footprint across a lawn edge returns the mix of both
  /// sides (core/sim/footprint.hpp); false: the footprint's centre (config/sim_canopy_turbid.yaml,
  /// config/sim_canopy_opaque.yaml).
  bool edge_mixing = true;
  /// Leaf area index for a ground material (0 = no canopy volume).
  double leafAreaIndex(Material m) const;
  bool validate(std::string* why) const;
  /// Reads a flat `key: value` file over the current values (missing keys keep them, unknown
  /// keys are errors), as LaserSensorConfig::load does; config/sim_canopy.yaml has the defaults.
  bool load(const std::string& path, std::string* err);
  bool parse(const std::string& text, std::string* err);
  std::string toString() const;
};

/// One ray-cast result.
struct RayHit {
  double range = 0.0;                                 ///< [m] along the unit direction
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, facing the ray origin side
  Material material = Material::None;
  double wetness = 0.0;    ///< [0,1] surface wetness at the hit (sensor model input)
  double variation = 0.0;  ///< [-1,1] smooth per-patch variation (reflectance jitter)
  /// [m] how far past the canopy top the return came from (0 off the canopy): blade depth
  /// along the beam.
  double canopy_depth = 0.0;
};

class World {
 public:
  World() = default;
  /// A flat (height 0) world of nx * ny cells of `resolution` m, lower-left corner (x0, y0),
  /// filled with `fill`.
  World(double x0, double y0, int nx, int ny, double resolution, Material fill);

  // --- geometry of the raster
  double originX() const { return x0_; }
  double originY() const { return y0_; }
  int sizeX() const { return nx_; }
  int sizeY() const { return ny_; }
  double resolution() const { return res_; }
  bool inside(double x, double y) const;
  /// Cell index of (x, y); false if outside.
  bool cellOf(double x, double y, int* ix, int* iy) const;

  // --- queries (outside the raster: height 0, Material::None)
  /// [m] top of the visible surface (grass canopy included).
  double heightAt(double x, double y) const;
  /// [m] what wheels stand on: heightAt minus the grass canopy.
  double supportAt(double x, double y) const;
  Material materialAt(double x, double y) const;
  /// Unit surface normal of the ground at (x, y) from the height field (curb steps excluded).
  Eigen::Vector3d normalAt(double x, double y) const;
  /// Smooth per-patch fields in [0,1], deterministic in (seed, x, y): `channel` 0 = reflectance
  /// variation, 1 = wetness, 2..7 free for other uses.
  double patchField(double x, double y, int channel) const;

  /// Casts a ray from `origin` along `dir` (need not be unit) up to `max_range` [m]. True on a
  /// hit, with range, normal (unit, towards the origin side) and material.
  bool raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
               double* range, Eigen::Vector3d* normal, Material* material) const;
  /// Same, filling a RayHit (also wetness / variation for the sensor model).
  bool raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
               RayHit* hit) const;

  // --- building (scenarios)
  void setCell(int ix, int iy, Material m, float height, float canopy = 0.f);
  Material cellMaterial(int ix, int iy) const { return mat_[idx(ix, iy)]; }
  float cellHeight(int ix, int iy) const { return h_[idx(ix, iy)]; }
  float cellCanopy(int ix, int iy) const { return canopy_[idx(ix, iy)] * 0.001f; }
  /// Fills the axis-aligned rectangle [x0,x1] x [y0,y1] with material m at `height` (+canopy).
  void fillRect(double x0, double y0, double x1, double y1, Material m, double height,
                double canopy = 0.0);
  /// Oriented rectangle: centre, length along `yaw`, width across it.
  void fillOrientedRect(double cx, double cy, double yaw, double length, double width, Material m,
                        double height, double canopy = 0.0);
  void addPrimitive(const Primitive& p);
  /// The canopy model used at ray time (may be changed after finalize()).
  void setCanopy(const CanopyConfig& c) { canopy_cfg_ = c; }
  /// Raises the canopy of c.unmown_share of the grass and dry-grass cells (those where a
  /// patch field of a few metres is highest, so the share is exact) to
  /// unmown_height_min_m..max_m, one height per patch; supports stay, and a cell already
  /// taller keeps its canopy. Returns the cells raised. Call finalize() after it.
  size_t applyUnmownPatches(const CanopyConfig& c);
  const CanopyConfig& canopy() const { return canopy_cfg_; }
  const std::vector<Primitive>& primitives() const { return prims_; }
  /// Must be called after building and before ray casting (builds the acceleration grids).
  void finalize();

  // --- metadata (stored in the truth file)
  std::string scenario;
  uint64_t seed = 0;
  bool has_goal = false;
  double goal_x = 0.0, goal_y = 0.0;

  /// Grass step below which a height change between cells is rendered as a slope, not a wall.
  static constexpr double kStepThreshold = 0.035;

  /// Writes the ground-truth file (text header, then uint8 materials and float32 heights, row
  /// major, x fastest; format in docs/simulator.md). Atomic (temporary file + rename).
  bool writeTruth(const std::string& path, std::string* err) const;
  /// Reads a file written by writeTruth; false + *err on a malformed or truncated file.
  bool readTruth(const std::string& path, std::string* err);

 private:
  size_t idx(int ix, int iy) const { return static_cast<size_t>(iy) * nx_ + ix; }
  bool raycastTerrain(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax, double* t,
                      Eigen::Vector3d* n, int* hit_ix, int* hit_iy, double* depth) const;
  bool raycastPrims(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax, double* t,
                    Eigen::Vector3d* n, Material* m) const;

  double x0_ = 0.0, y0_ = 0.0, res_ = 0.05;
  int nx_ = 0, ny_ = 0;
  std::vector<Material> mat_;
  std::vector<float> h_;
  std::vector<uint8_t> canopy_;  ///< [mm] grass canopy above the support
  CanopyConfig canopy_cfg_;
  std::vector<Primitive> prims_;
  // coarse terrain blocks (max height per kBlock x kBlock cells)
  static constexpr int kBlock = 16;
  int bx_ = 0, by_ = 0;
  std::vector<float> block_max_;
  // primitive grid
  double pcell_ = 4.0;
  int px_ = 0, py_ = 0;
  double pz_max_ = 0.0;
  std::vector<std::vector<uint32_t>> pgrid_;
  double terrain_max_ = 0.0;
};

}  // namespace sim
}  // namespace vegetation_nav
