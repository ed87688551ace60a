#include "hmcl/map/occupancy_map.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace hmcl::map {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool keyLess(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  if (a.z() != b.z()) return a.z() < b.z();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.x() < b.x();
}

// liboctomap reports parse problems on stderr and returns false or nullptr; we turn that into
// an exception naming the file. The header line is checked first because a file with the wrong
// magic makes some versions of the reader loop over garbage.
std::shared_ptr<octomap::OcTree> readOcTree(const std::string& path, const std::string& ext) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw MapError(path + ": cannot open map file");
  std::string first_line;
  std::getline(file, first_line);
  const bool binary_header = first_line.rfind("# Octomap OcTree binary file", 0) == 0;
  const bool full_header = first_line.rfind("# Octomap OcTree file", 0) == 0;
  if (ext == ".bt" && !binary_header) {
    throw MapError(path + ": not an OctoMap binary (.bt) file (bad header '" + first_line.substr(0, 40) + "')");
  }
  if (ext == ".ot" && !full_header) {
    throw MapError(path + ": not an OctoMap (.ot) file (bad header '" + first_line.substr(0, 40) + "')");
  }
  file.close();
  // liboctomap chats on std::cerr ("Reading binary octree type OcTree"); keep it for errors only.
  std::ostringstream octomap_says;
  struct CerrTo {
    std::streambuf* old;
    explicit CerrTo(std::ostream& to) : old(std::cerr.rdbuf(to.rdbuf())) {}
    ~CerrTo() { std::cerr.rdbuf(old); }
  };
  const auto said = [&] { return octomap_says.str().empty() ? "" : " (liboctomap: " + octomap_says.str() + ")"; };
  if (ext == ".bt") {
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    bool ok;
    {
      CerrTo quiet(octomap_says);
      ok = tree->readBinary(path);
    }
    if (!ok) throw MapError(path + ": corrupt OctoMap binary file (liboctomap could not read it)" + said());
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> abstract;
  {
    CerrTo quiet(octomap_says);
    abstract.reset(octomap::AbstractOcTree::read(path));
  }
  if (!abstract) throw MapError(path + ": corrupt OctoMap file (liboctomap could not read it)" + said());
  auto* tree = dynamic_cast<octomap::OcTree*>(abstract.get());
  if (!tree) throw MapError(path + ": unsupported octree type '" + abstract->getTreeType() + "' (need OcTree)");
  abstract.release();
  return std::shared_ptr<octomap::OcTree>(tree);
}

// More finest-resolution cells than this (1.2 GB of keys) is a corrupt file, not a map: geb079 has 185,673.
constexpr int64_t kMaxCells = 100000000;

std::vector<Eigen::Vector3i> occupiedKeys(const octomap::OcTree& tree, const std::string& path) {
  std::vector<Eigen::Vector3i> keys;
  const int max_depth = static_cast<int>(tree.getTreeDepth());
  const int center = static_cast<int>(tree.coordToKey(0.0));  // key of the cell [0, resolution)
  int64_t cells = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int64_t span = int64_t(1) << (max_depth - static_cast<int>(it.getDepth()));
    if ((cells += span * span * span) > kMaxCells)
      throw MapError(path + ": the octree expands to more than " + std::to_string(kMaxCells) +
                     " occupied cells at its finest resolution (corrupt file?)");
  }
  keys.reserve(static_cast<size_t>(cells));
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (max_depth - static_cast<int>(it.getDepth()));  // pruned leaves cover span^3 cells
    const octomap::OcTreeKey corner = it.getIndexKey();
    for (int dz = 0; dz < span; ++dz)
      for (int dy = 0; dy < span; ++dy)
        for (int dx = 0; dx < span; ++dx)
          keys.emplace_back(corner[0] + dx - center, corner[1] + dy - center, corner[2] + dz - center);
  }
  return keys;
}

std::vector<Eigen::Vector3i> voxelKeys(const std::vector<Eigen::Vector3f>& points, double resolution) {
  std::vector<Eigen::Vector3i> keys;
  keys.reserve(points.size());
  for (const auto& p : points) {
    // Non-finite points, and points so far out that their cell index does not fit an int, are skipped.
    if (!p.allFinite() || (p.cast<double>().cwiseAbs() / resolution).maxCoeff() >= double(1 << 30)) continue;
    keys.emplace_back(static_cast<int>(std::floor(p.x() / resolution)),
                      static_cast<int>(std::floor(p.y() / resolution)),
                      static_cast<int>(std::floor(p.z() / resolution)));
  }
  return keys;
}

// A count read from a header as text for a message: any double, no undefined conversion.
std::string countText(double count) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(0) << count;
  return text.str();
}

// The x, y, z of every point PCL read, taken from its raw data with every offset checked: PCL's
// own conversion trusts the header's field offsets, point and row steps, and read past the data
// for a damaged .pcd (found by fuzzing), or took point 0 of an empty cloud. Points a header
// claims beyond the data make the file corrupt (a PLY camera element claiming a 66 GB image).
std::vector<Eigen::Vector3f> xyzPoints(const pcl::PCLPointCloud2& blob, const std::string& path, const std::string& kind) {
  const uint64_t width = blob.width, height = blob.height, point_step = blob.point_step, row_step = blob.row_step;
  const uint64_t data = blob.data.size();
  const uint64_t claimed = width * height;
  const auto corrupt = [&](const std::string& why) { return MapError(path + ": corrupt " + kind + " file (" + why + ")"); };
  if (claimed == 0) return {};
  if (point_step == 0 || claimed > data / point_step)
    throw corrupt("its header claims " + std::to_string(claimed) + " points, its data holds " +
                  std::to_string(point_step ? data / point_step : 0));
  // Rows: row_step apart (PCL's layout); every row must hold its points and lie inside the data.
  const uint64_t step = height > 1 ? row_step : width * point_step;
  // (In divisions: the products of two 32-bit header fields could wrap 64 bits.)
  if (height > 1 && (row_step < width * point_step || (height - 1) > (data - width * point_step) / row_step))
    throw corrupt("its rows do not fit its data");
  uint32_t offsets[3] = {0, 0, 0};
  uint8_t types[3] = {0, 0, 0};
  const char* names[3] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    bool found = false;
    for (const auto& field : blob.fields) {
      if (field.name != names[axis]) continue;
      const uint64_t bytes = field.datatype == pcl::PCLPointField::FLOAT64 ? 8 : 4;
      if (field.datatype != pcl::PCLPointField::FLOAT32 && field.datatype != pcl::PCLPointField::FLOAT64)
        throw corrupt(std::string("field ") + names[axis] + " is not a float");
      if (uint64_t(field.offset) + bytes > point_step) throw corrupt(std::string("field ") + names[axis] + " lies outside its point");
      offsets[axis] = field.offset, types[axis] = field.datatype, found = true;
      break;
    }
    if (!found) throw corrupt("no x, y, z fields");
  }
  std::vector<Eigen::Vector3f> points;
  points.reserve(size_t(claimed));
  for (uint64_t row = 0; row < height; ++row)
    for (uint64_t col = 0; col < width; ++col) {
      const uint8_t* point = blob.data.data() + row * step + col * point_step;
      Eigen::Vector3f p;
      for (int axis = 0; axis < 3; ++axis) {
        if (types[axis] == pcl::PCLPointField::FLOAT64) {
          double v;
          std::memcpy(&v, point + offsets[axis], sizeof v);
          p[axis] = float(v);
        } else {
          std::memcpy(&p[axis], point + offsets[axis], sizeof(float));
        }
      }
      points.push_back(p);
    }
  return points;
}

// PCL 1.13's PCD reader crashes on some non-PCD input and its PLY reader accepts odd files, so
// the header is checked first.
void checkPointCloudHeader(const std::string& path, const std::string& ext) {
  if (ext == ".ply") {
    std::ifstream file(path, std::ios::binary);
    std::string line;
    std::getline(file, line);
    if (line.rfind("ply", 0) != 0) throw MapError(path + ": not a PLY file (first line is not 'ply')");
    // PCL's reader allocates every element's items as the header counts them, before reading one:
    // a 14 kB file whose header claimed 51 GB (found by fuzzing). An item takes at least a byte
    // in any PLY format, so no count may exceed the file's size.
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(path, ec);
    for (int lines = 0; lines < 10000 && std::getline(file, line) && line.rfind("end_header", 0) != 0; ++lines) {
      std::istringstream words(line);
      std::string keyword, name;
      double count = 0;
      if (!(words >> keyword) || keyword != "element") continue;
      if (!(words >> name >> count) || !(count >= 0))
        throw MapError(path + ": corrupt ply file (bad element line '" + line.substr(0, 80) + "')");
      if (count > double(size))
        throw MapError(path + ": corrupt ply file (element '" + name + "' claims " + countText(count) +
                       " items in a " + std::to_string(size) + "-byte file)");
    }
    return;
  }
  // PCL's header parser allocates POINTS × the point's bytes while it reads the header: a 1 kB
  // file claiming 108,800,003 points made it allocate 1.3 GB, and a SIZE of 10^80 (read by PCL
  // as INT_MAX) one point of 2 GB (both found by fuzzing). So every number PCL sizes memory by
  // must be a plain integer (SIZE 1, 2, 4 or 8 bytes), and the claim must fit the file, checked
  // at every line as PCL reads them: ascii needs a byte a point at least, binary every byte,
  // binary_compressed at most LZF's ratio (below 100) of it. Keywords match by prefix, as PCL's do.
  {
    std::ifstream file(path, std::ios::binary);
    std::error_code ec;
    const double size = double(std::filesystem::file_size(path, ec));
    const auto claimsTooMuch = [&](double points) {
      return MapError(path + ": corrupt pcd file (its header claims " + countText(points) + " points in a " +
                      std::to_string(uint64_t(size)) + "-byte file)");
    };
    std::string line;
    double points = -1;
    std::vector<double> sizes, counts;
    const auto pointBytes = [&] {
      double bytes = 0;
      for (size_t k = 0; k < sizes.size(); ++k) bytes += sizes[k] * (k < counts.size() ? counts[k] : 1.0);
      return bytes;
    };
    for (int lines = 0; lines < 1000 && std::getline(file, line); ++lines) {
      std::istringstream words(line);
      std::string keyword, word;
      words >> keyword;
      const auto is = [&](const char* name) { return keyword.rfind(name, 0) == 0; };
      if (is("DATA")) {
        words >> word;
        const double limit = word == "ascii" ? size : word == "binary" ? size / std::max(1.0, pointBytes())
                                                                        : 100 * size / std::max(1.0, pointBytes());
        if (points > limit) throw claimsTooMuch(points);
        break;
      }
      if (!(is("SIZE") || is("COUNT") || is("WIDTH") || is("HEIGHT") || is("POINTS"))) continue;
      std::vector<double> values;
      while (words >> word) {
        const bool integer = word.size() <= 18 && std::all_of(word.begin(), word.end(), [](unsigned char c) { return std::isdigit(c); });
        const double value = integer ? double(std::stoull(word)) : -1;
        const bool valid = integer && (is("SIZE") ? (value == 1 || value == 2 || value == 4 || value == 8)
                                                  : !is("COUNT") || (value >= 1 && value <= size));
        if (valid && !is("SIZE") && !is("COUNT") && value > 100 * size) throw claimsTooMuch(value);
        if (!valid) throw MapError(path + ": corrupt pcd file (bad " + keyword.substr(0, 8) +
                                   " value '" + word.substr(0, 24) + "')");
        values.push_back(value);
      }
      if (is("SIZE")) sizes = values;
      if (is("COUNT")) counts = values;
      if (is("POINTS")) points = values.empty() ? -1 : values.front();
      if (points * std::max(1.0, pointBytes()) > 100 * size) throw claimsTooMuch(points);
    }
  }
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_index = 0;
  int status = -1;
  try {  // PCL's header parser throws on some damage (std::out_of_range from a field list, seen by fuzzing)
    status = pcl::PCDReader().readHeader(path, header, origin, orientation, version, data_type, data_index);
  } catch (const std::exception& e) {
    throw MapError(path + ": corrupt or unreadable pcd file (bad header: " + e.what() + ")");
  }
  if (status < 0) throw MapError(path + ": corrupt or unreadable pcd file (bad header)");
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& field : header.fields) {
    has_x |= field.name == "x", has_y |= field.name == "y", has_z |= field.name == "z";
  }
  if (!(has_x && has_y && has_z)) throw MapError(path + ": corrupt or unreadable pcd file (no x, y, z fields)");
  if (header.width * header.height == 0) throw MapError(path + ": point cloud file has no points");
}

}  // namespace

OccupancyMap OccupancyMap::load(const std::string& path, double point_cloud_resolution) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw MapError(path + ": map file not found");
  if (std::filesystem::is_directory(path, ec)) throw MapError(path + ": is a directory, not a map file");
  if (std::filesystem::file_size(path, ec) == 0) throw MapError(path + ": map file is empty (0 bytes)");
  const std::string ext = lowerExtension(path);
  if (ext == ".bt" || ext == ".ot") {
    std::shared_ptr<octomap::OcTree> tree = readOcTree(path, ext);
    OccupancyMap map = fromCellKeys(occupiedKeys(*tree, path), tree->getResolution(), path);
    map.octree_ = tree;
    return map;
  }
  if (ext == ".pcd" || ext == ".ply") {
    if (!(point_cloud_resolution > 0)) throw MapError(path + ": point cloud resolution must be > 0");
    checkPointCloudHeader(path, ext);
    std::vector<Eigen::Vector3f> points;
    try {
      pcl::PCLPointCloud2 blob;
      const int status = ext == ".pcd" ? pcl::io::loadPCDFile(path, blob) : pcl::io::loadPLYFile(path, blob);
      if (status < 0)
        throw MapError(path + ": corrupt or unreadable " + ext.substr(1) + " file (PCL could not parse it)");
      points = xyzPoints(blob, path, ext.substr(1));
    } catch (const MapError&) {
      throw;
    } catch (const std::exception& e) {
      throw MapError(path + ": corrupt or unreadable " + ext.substr(1) + " file (PCL: " + e.what() + ")");
    }
    return fromPointCloud(points, point_cloud_resolution, path);
  }
  throw MapError(path + ": unknown map file extension '" + ext + "' (expected .bt, .ot, .pcd or .ply)");
}

OccupancyMap OccupancyMap::fromPoints(const std::vector<Eigen::Vector3f>& points, double resolution) {
  if (!(resolution > 0)) throw MapError("<points>: resolution must be > 0");
  return fromCellKeys(voxelKeys(points, resolution), resolution, "<points>");
}

OccupancyMap OccupancyMap::fromPointCloud(const std::vector<Eigen::Vector3f>& points, double resolution,
                                          std::string source) {
  if (!(resolution > 0)) throw MapError(source + ": resolution must be > 0");
  OccupancyMap map = fromCellKeys(voxelKeys(points, resolution), resolution, source);
  map.cloud_points_.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) map.cloud_points_.push_back(p);
  return map;
}

OccupancyMap OccupancyMap::fromCellKeys(std::vector<Eigen::Vector3i> keys, double resolution, std::string source) {
  std::sort(keys.begin(), keys.end(), keyLess);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.empty()) throw MapError(source + ": map has no occupied cells (nothing to localize against)");
  OccupancyMap map;
  map.resolution_ = resolution;
  map.source_ = std::move(source);
  map.points_.reserve(keys.size());
  for (const auto& k : keys) {
    const Eigen::Vector3d centre = (k.cast<double>().array() + 0.5) * resolution;
    map.points_.push_back(centre.cast<float>());
    map.bounds_.extend(centre - Eigen::Vector3d::Constant(resolution / 2));
    map.bounds_.extend(centre + Eigen::Vector3d::Constant(resolution / 2));
  }
  return map;
}

std::shared_ptr<octomap::OcTree> OccupancyMap::toOcTree() const {
  auto tree = std::make_shared<octomap::OcTree>(resolution_);
  for (const auto& p : points_) tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, true);
  tree->updateInnerOccupancy();
  return tree;
}

}  // namespace hmcl::map
