#include "hmcl/sim/world.hpp"

#include "yaml_items.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace hmcl::sim {

std::optional<double> World::groundHeight(double x, double y, double z_from, double max_drop) const {
  const double d = castRay(Eigen::Vector3d(x, y, z_from), Eigen::Vector3d(0, 0, -1), max_drop);
  if (d == kNoHit) return std::nullopt;
  return z_from - d;
}

// ---- Box ----------------------------------------------------------------------------------

Eigen::AlignedBox3d Box::aabb() const {
  const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  const Eigen::Vector3d e(c * half_size.x() + s * half_size.y(), s * half_size.x() + c * half_size.y(), half_size.z());
  return Eigen::AlignedBox3d(center - e, center + e);
}

bool Box::contains(const Eigen::Vector3d& p, double margin) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d d = p - center;
  const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  return (local.cwiseAbs() - half_size).maxCoeff() < -margin;
}

double Box::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const {
  // Slab test in the box's own frame.
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d d = origin - center;
  const Eigen::Vector3d o(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Eigen::Vector3d v(c * direction.x() + s * direction.y(), -s * direction.x() + c * direction.y(), direction.z());
  double t_near = 0.0, t_far = max_range;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) < 1e-15) {
      if (std::abs(o[i]) > half_size[i]) return kNoHit;
      continue;
    }
    double t0 = (-half_size[i] - o[i]) / v[i], t1 = (half_size[i] - o[i]) / v[i];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return kNoHit;
  }
  return t_near;
}

// ---- BoxWorld -----------------------------------------------------------------------------

BoxWorld::BoxWorld(std::string name, std::vector<Box> boxes, std::string origin)
    : name_(std::move(name)), origin_(std::move(origin)), boxes_(std::move(boxes)) {
  order_.resize(boxes_.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  if (!boxes_.empty()) build(0, static_cast<int>(boxes_.size()));
}

int BoxWorld::build(int first, int count) {
  Node node;
  node.bounds.setEmpty();
  for (int i = first; i < first + count; ++i) node.bounds.extend(boxes_[order_[i]].aabb());
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 2) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split along the longest axis of the box centres.
  Eigen::AlignedBox3d centres;
  centres.setEmpty();
  for (int i = first; i < first + count; ++i) centres.extend(boxes_[order_[i]].aabb().center());
  int axis;
  centres.sizes().maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                   [&](int a, int b) { return boxes_[a].aabb().center()[axis] < boxes_[b].aabb().center()[axis]; });
  const int left = build(first, half);
  const int right = build(first + half, count - half);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

namespace {
// Entry distance of a ray into an axis-aligned box, or kNoHit beyond max_range.
double rayAabb(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& inv_dir,
               double max_range) {
  double t_near = 0.0, t_far = max_range;
  for (int i = 0; i < 3; ++i) {
    double t0 = (box.min()[i] - origin[i]) * inv_dir[i], t1 = (box.max()[i] - origin[i]) * inv_dir[i];
    if (std::isnan(t0) || std::isnan(t1)) {  // parallel ray exactly on a slab plane
      if (origin[i] < box.min()[i] || origin[i] > box.max()[i]) return kNoHit;
      continue;
    }
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return kNoHit;
  }
  return t_near;
}
}  // namespace

double BoxWorld::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const {
  if (nodes_.empty()) return kNoHit;
  const Eigen::Vector3d inv_dir = direction.cwiseInverse();
  double best = max_range;
  bool hit = false;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (rayAabb(node.bounds, origin, inv_dir, best) == kNoHit) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const double t = boxes_[order_[i]].intersect(origin, direction, best);
        if (t != kNoHit && t <= best) {
          best = t;
          hit = true;
        }
      }
      continue;
    }
    // Visit the nearer child first (pushed last).
    const double tl = rayAabb(nodes_[node.left].bounds, origin, inv_dir, best);
    const double tr = rayAabb(nodes_[node.right].bounds, origin, inv_dir, best);
    if (tl <= tr) {
      if (tr != kNoHit) stack[top++] = node.right;
      if (tl != kNoHit) stack[top++] = node.left;
    } else {
      if (tl != kNoHit) stack[top++] = node.left;
      if (tr != kNoHit) stack[top++] = node.right;
    }
  }
  return hit ? best : kNoHit;
}

bool BoxWorld::insideSolid(const Eigen::Vector3d& p, double margin) const {
  if (nodes_.empty()) return false;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!node.bounds.contains(p)) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (boxes_[order_[i]].contains(p, margin)) return true;
      }
      continue;
    }
    stack[top++] = node.left;
    stack[top++] = node.right;
  }
  return false;
}

std::vector<Eigen::Vector3d> BoxWorld::sampleSurfaces(double spacing) const {
  std::vector<Eigen::Vector3d> points;
  for (const Box& box : boxes_) {
    const Eigen::Matrix3d rotation = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int nu = std::max(1, static_cast<int>(std::ceil(2.0 * box.half_size[u] / spacing)));
      const int nv = std::max(1, static_cast<int>(std::ceil(2.0 * box.half_size[v] / spacing)));
      for (int side = -1; side <= 1; side += 2) {
        for (int i = 0; i <= nu; ++i) {
          for (int j = 0; j <= nv; ++j) {
            Eigen::Vector3d local;
            local[axis] = side * box.half_size[axis];
            local[u] = -box.half_size[u] + 2.0 * box.half_size[u] * i / nu;
            local[v] = -box.half_size[v] + 2.0 * box.half_size[v] * j / nv;
            const Eigen::Vector3d p = box.center + rotation * local;
            if (!insideSolid(p, 1e-6)) points.push_back(p);
          }
        }
      }
    }
  }
  return points;
}

Eigen::AlignedBox3d BoxWorld::bounds() const {
  return nodes_.empty() ? Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()) : nodes_[0].bounds;
}

std::string BoxWorld::description() const {
  return std::to_string(boxes_.size()) + " boxes" + (origin_.empty() ? "" : " from " + origin_);
}

// ---- OctoMapWorld -------------------------------------------------------------------------

OctoMapWorld::OctoMapWorld(const std::string& bt_path, double floor_z) : path_(bt_path), floor_z_(floor_z) {
  if (!std::filesystem::is_regular_file(bt_path)) throw ConfigError(bt_path + ": no such OctoMap file");
  tree_ = std::make_unique<octomap::OcTree>(0.1);
  if (!tree_->readBinary(bt_path)) throw ConfigError(bt_path + ": not a readable binary OctoMap (.bt)");
  name_ = std::filesystem::path(bt_path).stem().string();
}

OctoMapWorld::~OctoMapWorld() = default;

std::optional<double> OctoMapWorld::groundHeight(double x, double y, double z_from, double max_drop) const {
  const auto z = World::groundHeight(x, y, z_from, max_drop);
  if (std::isnan(floor_z_) || z_from < floor_z_) return z;
  const double res = tree_->getResolution();
  if (!z || (*z > floor_z_ - 2.5 * res && *z < floor_z_ + 0.5 * res) || *z < floor_z_) return floor_z_;
  return z;
}

double OctoMapWorld::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const {
  const octomap::point3d o(origin.x(), origin.y(), origin.z()), d(direction.x(), direction.y(), direction.z());
  octomap::point3d end;
  if (!tree_->castRay(o, d, end, /*ignoreUnknownCells=*/true, max_range)) return kNoHit;
  // Exact entry point on the hit voxel's faces, not its centre.
  octomap::point3d entry;
  double range = (end - o).norm();
  if (tree_->getRayIntersection(o, d, end, entry, 0.0)) range = (entry - o).norm();
  return range <= max_range ? range : kNoHit;
}

std::vector<Eigen::Vector3d> OctoMapWorld::sampleSurfaces(double spacing) const {
  // Occupied voxels at the finest level; subdivided when the requested spacing is finer.
  std::vector<Eigen::Vector3d> points;
  const double res = tree_->getResolution();
  const int sub = std::max(1, static_cast<int>(std::round(res / spacing)));
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::round(size / res))) * sub;
    const double step = size / n;
    const octomap::point3d c = it.getCoordinate();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          points.emplace_back(c.x() - size / 2 + (i + 0.5) * step, c.y() - size / 2 + (j + 0.5) * step,
                              c.z() - size / 2 + (k + 0.5) * step);
  }
  return points;
}

Eigen::AlignedBox3d OctoMapWorld::bounds() const {
  double x0, y0, z0, x1, y1, z1;
  tree_->getMetricMin(x0, y0, z0);
  tree_->getMetricMax(x1, y1, z1);
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

std::string OctoMapWorld::description() const {
  std::ostringstream s;
  s << "OctoMap " << path_ << " (" << tree_->getResolution() * 100 << " cm, " << tree_->getNumLeafNodes() << " leaves)";
  return s.str();
}

// ---- loading ------------------------------------------------------------------------------

namespace {
constexpr double kDeg = M_PI / 180.0;

void addFloors(const Config& world, std::vector<Box>& boxes) {
  for (const auto& item : detail::listItems(world, "floors")) {
    const auto lo = item.vector("min", 2), hi = item.vector("max", 2);
    const double z = item.number("z", 0.0), thickness = item.positive("thickness", 0.1);
    if (hi[0] <= lo[0] || hi[1] <= lo[1]) item.fail("max", "must be greater than min in x and y");
    Box b;
    b.name = item.text("name", "floor");
    b.center = Eigen::Vector3d((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, z - thickness / 2);
    b.half_size = Eigen::Vector3d((hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, thickness / 2);
    item.finish();
    boxes.push_back(b);
  }
}

void addWalls(const Config& world, double default_height, double default_thickness, std::vector<Box>& boxes) {
  for (const auto& item : detail::listItems(world, "walls")) {
    const auto a = item.vector("from", 2), b = item.vector("to", 2);
    const double height = item.positive("height", default_height),
                 thickness = item.positive("thickness", default_thickness);
    const double z = item.number("z", 0.0);
    const Eigen::Vector2d pa(a[0], a[1]), pb(b[0], b[1]);
    const double length = (pb - pa).norm();
    if (length <= 0.0) item.fail("to", "wall has zero length");
    Box w;
    w.name = item.text("name", "wall");
    const Eigen::Vector2d mid = (pa + pb) / 2;
    w.center = Eigen::Vector3d(mid.x(), mid.y(), z + height / 2);
    // Extended by half the thickness at both ends so that walls meeting at a corner close it.
    w.half_size = Eigen::Vector3d(length / 2 + thickness / 2, thickness / 2, height / 2);
    w.yaw = std::atan2(pb.y() - pa.y(), pb.x() - pa.x());
    item.finish();
    boxes.push_back(w);
  }
}

void addBoxes(const Config& world, std::vector<Box>& boxes) {
  for (const auto& item : detail::listItems(world, "boxes")) {
    Box b;
    b.name = item.text("name", "box");
    if (item.has("min")) {
      const auto lo = item.vector("min", 3), hi = item.vector("max", 3);
      for (int i = 0; i < 3; ++i) {
        if (hi[i] <= lo[i]) item.fail("max", "must be greater than min on every axis");
        b.center[i] = (lo[i] + hi[i]) / 2;
        b.half_size[i] = (hi[i] - lo[i]) / 2;
      }
    } else {
      const auto c = item.vector("center", 3), s = item.vector("size", 3);
      for (int i = 0; i < 3; ++i) {
        if (s[i] <= 0) item.fail("size", "every size must be > 0");
        b.center[i] = c[i];
        b.half_size[i] = s[i] / 2;
      }
      b.yaw = item.number("yaw_deg", 0.0) * kDeg;
    }
    item.finish();
    boxes.push_back(b);
  }
}

void addStaircases(const Config& world, std::vector<Box>& boxes) {
  for (const auto& item : detail::listItems(world, "staircases")) {
    const auto start = item.vector("start", 3);
    const double yaw = item.number("yaw_deg", 0.0) * kDeg;
    const double width = item.positive("width"), rise = item.positive("rise"), run = item.positive("run");
    const double steps_value = item.number("steps");
    const int steps = static_cast<int>(steps_value);
    if (steps < 1 || steps != steps_value) item.fail("steps", "must be a positive integer");
    const std::string name = item.text("name", "stairs");
    item.finish();
    // Step i (1..n): a solid block from the base up to base + i·rise, over [(i-1)·run, i·run] along
    // the staircase axis (yaw), centred across its width on the start point.
    const Eigen::Vector2d axis(std::cos(yaw), std::sin(yaw));
    for (int i = 1; i <= steps; ++i) {
      Box b;
      b.name = name + "_" + std::to_string(i);
      const Eigen::Vector2d c = Eigen::Vector2d(start[0], start[1]) + axis * ((i - 0.5) * run);
      b.center = Eigen::Vector3d(c.x(), c.y(), start[2] + i * rise / 2);
      b.half_size = Eigen::Vector3d(run / 2, width / 2, i * rise / 2);
      b.yaw = yaw;
      boxes.push_back(b);
    }
  }
}
}  // namespace

std::unique_ptr<World> loadWorld(const Config& world_file) {
  const Config world = world_file.section("world");
  if (world.has("octomap")) {
    const std::string path = world.getPath("octomap");
    world.get<std::string>("name", "");
    const double floor_z = world.get<double>("floor_z", std::numeric_limits<double>::quiet_NaN());
    world_file.requireAllKeysUsed();
    return std::make_unique<OctoMapWorld>(path, floor_z);
  }
  const std::string name = world.get<std::string>("name");
  const double wall_height = world.getInRange<double>("wall_height", 0.1, 20.0, 2.5);
  const double wall_thickness = world.getInRange<double>("wall_thickness", 0.01, 2.0, 0.1);
  std::vector<Box> boxes;
  addFloors(world, boxes);
  addWalls(world, wall_height, wall_thickness, boxes);
  addBoxes(world, boxes);
  addStaircases(world, boxes);
  world_file.requireAllKeysUsed();
  if (boxes.empty())
    throw ConfigError(world_file.file() + ": key 'world' defines no floors, walls, boxes or staircases");
  return std::make_unique<BoxWorld>(name, std::move(boxes),
                                    std::filesystem::path(world_file.file()).filename().string());
}

}  // namespace hmcl::sim
