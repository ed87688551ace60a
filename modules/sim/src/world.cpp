#include "hmcl/sim/world.hpp"

#include "yaml_items.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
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

// ---- worlds that differ from their maps -------------------------------------------------

namespace {
// Where a ray leaves a box it is inside of (or crosses), for skipping removed geometry.
double exitDistance(const Box& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector3d d = origin - box.center;
  const Eigen::Vector3d o(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Eigen::Vector3d v(c * direction.x() + s * direction.y(), -s * direction.x() + c * direction.y(), direction.z());
  double t_far = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) < 1e-15) continue;
    t_far = std::min(t_far, std::max((-box.half_size[i] - o[i]) / v[i], (box.half_size[i] - o[i]) / v[i]));
  }
  return std::max(0.0, t_far);
}

double nearestBox(const std::vector<Box>& boxes, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                  double max_range) {
  double best = kNoHit;
  for (const Box& b : boxes) best = std::min(best, b.intersect(origin, direction, std::min(best, max_range)));
  return best;
}
}  // namespace

Box Pedestrian::at(double time_s) const {
  std::vector<double> along{0.0};
  for (size_t i = 1; i < path.size(); ++i) along.push_back(along.back() + (path[i] - path[i - 1]).head<2>().norm());
  const double length = along.back();
  Box b;
  b.name = name;
  b.half_size = size / 2;
  if (!(length > 0)) {
    b.center = path.front() + Eigen::Vector3d(0, 0, size.z() / 2);
    return b;
  }
  // Back and forth: position s along the path, folded into [0, length].
  double s = std::fmod(start_offset + speed * time_s, 2 * length);
  if (s < 0) s += 2 * length;
  const bool returning = s > length;
  if (returning) s = 2 * length - s;
  size_t k = 1;
  while (k + 1 < path.size() && along[k] < s) ++k;
  const double f = (s - along[k - 1]) / std::max(1e-12, along[k] - along[k - 1]);
  const Eigen::Vector3d p = path[k - 1] + f * (path[k] - path[k - 1]);
  const Eigen::Vector3d dir = (returning ? -1.0 : 1.0) * (path[k] - path[k - 1]);
  b.center = p + Eigen::Vector3d(0, 0, size.z() / 2);
  b.yaw = std::atan2(dir.y(), dir.x());
  return b;
}

MismatchWorld::MismatchWorld(std::string name, std::shared_ptr<const World> world, std::shared_ptr<const World> map,
                             Mismatch mismatch)
    : name_(std::move(name)), world_(std::move(world)), map_(std::move(map)), mismatch_(std::move(mismatch)) {
  std::vector<Box> extra = mismatch_.map_only;
  extra.insert(extra.end(), mismatch_.glass.begin(), mismatch_.glass.end());
  map_extra_ = std::make_unique<BoxWorld>(name_ + " map extras", std::move(extra));
}

double MismatchWorld::castStatic(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                                 bool& is_glass) const {
  // The world's own geometry, skipping what lies inside map-only boxes (removed since mapping).
  double offset = 0, hit = kNoHit;
  for (int guard = 0; guard < 64 && offset <= max_range; ++guard) {
    const Eigen::Vector3d from = origin + offset * direction;
    const double t = world_->castRay(from, direction, max_range - offset);
    if (t == kNoHit) break;
    const Eigen::Vector3d p = from + t * direction;
    const auto inside = std::find_if(mismatch_.map_only.begin(), mismatch_.map_only.end(),
                                     [&](const Box& b) { return b.contains(p, -1e-6); });
    if (inside == mismatch_.map_only.end()) {
      hit = offset + t;
      break;
    }
    offset += t + exitDistance(*inside, p, direction) + 1e-6;
  }
  const double unmapped = nearestBox(mismatch_.unmapped, origin, direction, std::min(hit, max_range));
  const double glass = nearestBox(mismatch_.glass, origin, direction, std::min(std::min(hit, unmapped), max_range));
  is_glass = glass != kNoHit && glass <= std::min(hit, unmapped);
  return std::min(std::min(hit, unmapped), glass);
}

double MismatchWorld::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double max_range) const {
  bool is_glass = false;
  return castStatic(origin, direction, max_range, is_glass);  // glass is solid for walking
}

double MismatchWorld::castRayAt(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                                double time_s) const {
  bool is_glass = false;
  double t = castStatic(origin, direction, max_range, is_glass);
  for (const Pedestrian& w : mismatch_.people) {
    const double p = w.at(time_s).intersect(origin, direction, std::min(t, max_range));
    if (p != kNoHit && p <= t) t = p, is_glass = false;
  }
  if (is_glass) return kNoHit;
  if (mismatch_.no_return_beyond > 0 && t != kNoHit && t > mismatch_.no_return_beyond) return kNoHit;
  return t;
}

double MismatchWorld::castRayMapped(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                    double max_range) const {
  return std::min(map_->castRay(origin, direction, max_range), map_extra_->castRay(origin, direction, max_range));
}

std::vector<Eigen::Vector3d> MismatchWorld::sampleSurfaces(double spacing) const {
  std::vector<Eigen::Vector3d> points = map_->sampleSurfaces(spacing);
  if (!map_extra_->boxes().empty()) {
    const std::vector<Eigen::Vector3d> extra = map_extra_->sampleSurfaces(spacing);
    points.insert(points.end(), extra.begin(), extra.end());
  }
  return points;
}

Eigen::AlignedBox3d MismatchWorld::bounds() const {
  Eigen::AlignedBox3d b = map_->bounds();
  for (const Box& box : mismatch_.unmapped) b.extend(box.aabb());
  if (!map_extra_->boxes().empty()) b.extend(map_extra_->bounds());
  return b;
}

std::string MismatchWorld::description() const {
  std::ostringstream s;
  s << map_->description() << ", differing from its map: " << mismatch_.unmapped.size() << " unmapped, "
    << mismatch_.map_only.size() << " map-only, " << mismatch_.glass.size() << " glass boxes, "
    << mismatch_.people.size() << " people";
  if (mismatch_.no_return_beyond > 0) s << ", no return beyond " << mismatch_.no_return_beyond << " m";
  return s.str();
}

std::optional<double> MismatchWorld::groundHeight(double x, double y, double z_from, double max_drop) const {
  return world_->groundHeight(x, y, z_from, max_drop);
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

void addBoxes(const Config& world, std::vector<Box>& boxes, const std::string& key = "boxes") {
  for (const auto& item : detail::listItems(world, key)) {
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

static std::vector<Pedestrian> readPeople(const Config& world) {
  std::vector<Pedestrian> people;
  for (const auto& item : detail::listItems(world, "people")) {
    Pedestrian w;
    w.name = item.text("name", "person");
    if (item.has("size")) {
      const auto s = item.vector("size", 3);
      for (int i = 0; i < 3; ++i) {
        if (!(s[i] > 0)) item.fail("size", "every size must be > 0");
        w.size[i] = s[i];
      }
    }
    w.speed = item.positive("speed", w.speed);
    w.start_offset = item.number("start_offset", 0.0);
    const YAML::Node path = item.child("path");
    if (!path.IsSequence() || path.size() < 2) item.fail("path", "expected a list of at least two [x, y] or [x, y, z]");
    for (const auto& point : path) {
      if (!point.IsSequence() || point.size() < 2 || point.size() > 3)
        item.fail("path", "every point must be [x, y] or [x, y, z]");
      try {
        w.path.emplace_back(point[0].as<double>(), point[1].as<double>(), point.size() == 3 ? point[2].as<double>() : 0.0);
      } catch (const YAML::Exception&) {
        item.fail("path", "every point must be [x, y] or [x, y, z] numbers");
      }
    }
    item.finish();
    people.push_back(w);
  }
  return people;
}

// A variant: `base` (another world file) with a mismatch between what the sensors see and the map.
static std::unique_ptr<World> loadVariant(const Config& world_file) {
  const Config world = world_file.section("world");
  const std::string name = world.get<std::string>("name");
  const Config base_file = Config::load(world.getPath("base"));
  if (base_file.section("world").has("base"))
    throw ConfigError(world_file.file() + ": key 'world.base': " + base_file.file() + " is a variant itself");
  std::shared_ptr<const World> map = loadWorld(base_file);
  std::shared_ptr<const World> sensed = map;
  const auto removed = detail::listItems(world, "removed");
  if (!removed.empty()) {
    const auto* boxes = dynamic_cast<const BoxWorld*>(map.get());
    if (!boxes)
      throw ConfigError(world_file.file() + ": key 'world.removed': only box worlds have named boxes; use map_only");
    std::set<std::string> names;
    for (const auto& item : removed) {
      if (!item.isScalar()) item.fail("", "expected a box name");
      const std::string n = item.node().as<std::string>();
      if (std::none_of(boxes->boxes().begin(), boxes->boxes().end(), [&](const Box& b) { return b.name == n; }))
        item.fail("", "no box named '" + n + "' in " + base_file.file());
      names.insert(n);
    }
    std::vector<Box> kept;
    for (const Box& b : boxes->boxes())
      if (!names.count(b.name)) kept.push_back(b);
    sensed = std::make_shared<BoxWorld>(name, std::move(kept), std::filesystem::path(base_file.file()).filename().string());
  }
  Mismatch m;
  addBoxes(world, m.unmapped, "unmapped");
  addBoxes(world, m.map_only, "map_only");
  addBoxes(world, m.glass, "glass");
  m.people = readPeople(world);
  m.no_return_beyond = world.getInRange<double>("no_return_beyond", 0.0, 1e4, 0.0);
  world_file.requireAllKeysUsed();
  return std::make_unique<MismatchWorld>(name, std::move(sensed), std::move(map), std::move(m));
}

std::unique_ptr<World> loadWorld(const Config& world_file) {
  const Config world = world_file.section("world");
  if (world.has("base")) return loadVariant(world_file);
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
