#include "tandem/planner/obstacle_map.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>
#include <tuple>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/read_file.hpp"
#include "tandem/messaging/quote.hpp"

namespace tandem::planner {
namespace {

constexpr int kTreeDepth = 16;  // OctoMap's keys: 16 levels below the root
constexpr std::size_t kMaxMapBytes = 512u << 20;

// OctoMap's text header: "# Octomap OcTree file" or "# Octomap OcTree binary file", then "id",
// "size" and "res" lines (comments start with '#'), then "data" and the node stream.
struct Header {
  bool binary = false;
  std::string id;
  std::size_t size = 0;  ///< nodes
  double resolution = 0.0;
  std::size_t data_offset = 0;
};

Header parse_header(std::string_view bytes, const std::string& where) {
  Header h;
  std::size_t pos = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= bytes.size() || pos > 4096) return false;
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) return false;
    line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  };
  std::string_view line;
  if (!next_line(line)) throw Error(where + ": not an OctoMap file (no header line)");
  if (line.rfind("# Octomap OcTree binary file", 0) == 0)
    h.binary = true;
  else if (line.rfind("# Octomap OcTree file", 0) != 0)
    throw Error(where + ": not an OctoMap file: the first line is " + messaging::quote(line, 60) +
                ", expected '# Octomap OcTree file' or '# Octomap OcTree binary file'");
  bool has_id = false, has_size = false, has_res = false;
  while (true) {
    if (!next_line(line)) throw Error(where + ": header without a 'data' line");
    if (line.empty() || line.front() == '#') continue;
    if (line == "data") break;
    std::istringstream s{std::string(line)};
    std::string token;
    s >> token;
    if (token == "id") {
      has_id = static_cast<bool>(s >> h.id);
    } else if (token == "size") {
      long long size = -1;
      has_size = static_cast<bool>(s >> size) && size >= 0;
      h.size = static_cast<std::size_t>(std::max(size, 0LL));
    } else if (token == "res") {
      has_res = static_cast<bool>(s >> h.resolution);
    } else {
      throw Error(where + ": unknown header line " + messaging::quote(line, 60));
    }
  }
  if (!has_id) throw Error(where + ": header without a tree id");
  if (!has_size) throw Error(where + ": header without a valid node count ('size')");
  if (!has_res || !std::isfinite(h.resolution) || h.resolution < 1e-3 || h.resolution > 10.0)
    throw Error(where + ": header 'res' must be a resolution in [0.001, 10] m");
  if (h.id != "OcTree")
    throw Error(where + ": tree id " + messaging::quote(h.id) +
                ": only OcTree (occupancy) maps are supported");
  h.data_offset = pos;
  return h;
}

// Walks the node stream as OctoMap's readers will, before they run: they trust it (no depth
// limit, no end-of-data check: a corrupt stream recurses on garbage). Counts the nodes.
class NodeStreamCheck {
 public:
  NodeStreamCheck(std::string_view data, const std::string& where) : data_(data), where_(where) {}

  // writeBinary: per inner node two bytes, two bits per child: 01 occupied leaf, 10 free leaf,
  // 11 inner node (read next, depth first), 00 none.
  std::size_t binary() {
    if (!data_.empty()) binary_node(0);
    finish();
    return nodes_;
  }
  // write: per node its value (float log-odds) and a byte of child bits, depth first.
  std::size_t full() {
    if (!data_.empty()) full_node(0);
    finish();
    return nodes_;
  }

 private:
  void binary_node(int depth) {
    ++nodes_;
    need(2);
    const auto b0 = static_cast<unsigned char>(data_[pos_]);
    const auto b1 = static_cast<unsigned char>(data_[pos_ + 1]);
    pos_ += 2;
    bool inner[8];
    for (int i = 0; i < 8; ++i) {
      const unsigned byte = i < 4 ? b0 : b1;
      const unsigned bits = (byte >> (2 * (i % 4))) & 3u;
      inner[i] = bits == 3u;
      if (bits == 1u || bits == 2u) ++nodes_;
    }
    for (int i = 0; i < 8; ++i)
      if (inner[i]) {
        if (depth + 1 >= kTreeDepth) deeper();
        binary_node(depth + 1);
      }
  }
  void full_node(int depth) {
    ++nodes_;
    need(5);
    float value;
    std::memcpy(&value, data_.data() + pos_, sizeof value);
    if (!std::isfinite(value))
      throw Error(where_ + ": corrupt tree data: a node value is not finite at byte " +
                  std::to_string(pos_));
    const auto children = static_cast<unsigned char>(data_[pos_ + 4]);
    pos_ += 5;
    for (int i = 0; i < 8; ++i)
      if ((children >> i) & 1u) {
        if (depth + 1 > kTreeDepth) deeper();
        full_node(depth + 1);
      }
  }
  void need(std::size_t n) const {
    if (pos_ + n > data_.size())
      throw Error(where_ + ": corrupt tree data: truncated at byte " + std::to_string(pos_) +
                  " of " + std::to_string(data_.size()));
  }
  [[noreturn]] void deeper() const {
    throw Error(where_ + ": corrupt tree data: nodes deeper than OctoMap's 16 levels at byte " +
                std::to_string(pos_));
  }
  void finish() const {
    if (pos_ != data_.size())
      throw Error(where_ + ": corrupt tree data: " + std::to_string(data_.size() - pos_) +
                  " bytes after the tree");
  }

  std::string_view data_;
  const std::string& where_;
  std::size_t pos_ = 0, nodes_ = 0;
};

// The tree of serialized bytes, checked first; throws naming `where`.
std::unique_ptr<octomap::OcTree> read_tree(std::string_view bytes, const std::string& where,
                                           Header& header) {
  header = parse_header(bytes, where);
  const std::string_view data = bytes.substr(header.data_offset);
  NodeStreamCheck check(data, where);
  const std::size_t nodes = header.binary ? check.binary() : check.full();
  if (nodes != header.size)
    throw Error(where + ": corrupt tree data: the header's size says " +
                std::to_string(header.size) + " nodes, the data holds " + std::to_string(nodes));
  auto tree = std::make_unique<octomap::OcTree>(header.resolution);
  if (data.empty()) return tree;
  std::istringstream s{std::string(data)};
  if (header.binary)
    tree->readBinaryData(s);
  else
    tree->readData(s);
  if (!s) throw Error(where + ": OctoMap could not read the tree data");
  return tree;
}

struct Cell {
  int x, y, z;
};

// Disjoint boxes whose union is the cells: runs along x, merged along y into rectangles of equal
// runs, merged along z into boxes of equal rectangles (greedy, not minimal: walls and slabs come
// out whole). Boxes in cell units, inclusive.
std::vector<std::array<int, 6>> merge_cells(std::vector<Cell>& cells) {
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
    return std::tie(a.z, a.y, a.x) < std::tie(b.z, b.y, b.x);
  });
  struct Run {
    int x0, x1, y0, y1, z0, z1;
  };
  std::vector<Run> runs;
  for (const Cell& c : cells) {
    if (!runs.empty() && runs.back().z0 == c.z && runs.back().y0 == c.y &&
        runs.back().x1 + 1 == c.x)
      ++runs.back().x1;
    else
      runs.push_back({c.x, c.x, c.y, c.y, c.z, c.z});
  }
  auto merge = [](std::vector<Run>& in, auto key, auto next, auto extend) {
    std::sort(in.begin(), in.end(), [&](const Run& a, const Run& b) { return key(a) < key(b); });
    std::vector<Run> out;
    for (const Run& r : in) {
      if (!out.empty() && next(out.back(), r))
        extend(out.back(), r);
      else
        out.push_back(r);
    }
    in = std::move(out);
  };
  merge(
      runs, [](const Run& r) { return std::tie(r.z0, r.x0, r.x1, r.y0); },
      [](const Run& a, const Run& b) {
        return a.z0 == b.z0 && a.x0 == b.x0 && a.x1 == b.x1 && a.y1 + 1 == b.y0;
      },
      [](Run& a, const Run& b) { a.y1 = b.y1; });
  merge(
      runs, [](const Run& r) { return std::tie(r.x0, r.x1, r.y0, r.y1, r.z0); },
      [](const Run& a, const Run& b) {
        return a.x0 == b.x0 && a.x1 == b.x1 && a.y0 == b.y0 && a.y1 == b.y1 && a.z1 + 1 == b.z0;
      },
      [](Run& a, const Run& b) { a.z1 = b.z1; });
  std::vector<std::array<int, 6>> boxes;
  boxes.reserve(runs.size());
  for (const Run& r : runs) boxes.push_back({r.x0, r.y0, r.z0, r.x1, r.y1, r.z1});
  return boxes;
}

}  // namespace

bool SelfFilter::excludes(const Eigen::Vector3d& voxel_min, double edge) const {
  const Eigen::Vector3d size = Eigen::Vector3d::Constant(edge);
  for (const auto& [center, radius] : balls)
    if (box_distance_squared(center, voxel_min, size) <= radius * radius) return true;
  return false;
}

void box_signed_distance(const ObstacleBox& box, const Eigen::Vector3d& p, ObstacleDistance& out) {
  out.closest = p.cwiseMax(box.lo).cwiseMin(box.hi);
  const Eigen::Vector3d e = p - out.closest;
  const double d = e.norm();
  if (d > 1e-12) {
    out.distance = d;
    out.gradient = e / d;
    out.hessian.setZero();
    for (int a = 0; a < 3; ++a) out.hessian(a, a) = e[a] != 0.0 ? 1.0 : 0.0;
    out.hessian -= out.gradient * out.gradient.transpose();
    out.hessian /= d;
    return;
  }
  double depth = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
    for (const double sign : {-1.0, 1.0}) {
      const double to_face = sign < 0 ? p[a] - box.lo[a] : box.hi[a] - p[a];
      if (to_face < depth) {
        depth = to_face;
        out.gradient.setZero();
        out.gradient[a] = sign;
        out.closest = p;
        out.closest[a] = sign < 0 ? box.lo[a] : box.hi[a];
      }
    }
  out.distance = -depth;
  out.hessian.setZero();
}

ObstacleMap::ObstacleMap(std::unique_ptr<octomap::OcTree> tree, const ObstacleMapOptions& options,
                         std::string source, SelfFilter filter)
    : tree_(std::move(tree)),
      options_(options),
      source_(std::move(source)),
      filter_(std::move(filter)) {
  resolution_ = tree_->getResolution();
  if (!(options_.self_filter >= 0.0) || !std::isfinite(options_.floor))
    throw Error(source_ + ": the obstacle options' floor must be finite, self_filter >= 0");
  const double floor = options_.floor + 1e-9 * resolution_;
  auto stopped = [&] {
    if (options_.stop && options_.stop->load()) throw Error(source_ + ": the build was stopped");
  };
  // Count first: a pruned node of 2^k voxels a side expands to 8^k of them.
  std::size_t count = 0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    stopped();
    if (!tree_->isNodeOccupied(*it) || it.getZ() + 0.5 * it.getSize() <= floor) continue;
    const std::size_t side = std::size_t{1} << (kTreeDepth - static_cast<int>(it.getDepth()));
    count += side * side * side;
    if (count > options_.max_voxels)
      throw Error(source_ + ": the map holds more than " + std::to_string(options_.max_voxels) +
                  " occupied voxels at its finest resolution (the limit)");
  }
  // The filter's bounding box rejects most voxels before the balls are tried.
  Eigen::Vector3d filter_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d filter_hi = -filter_lo;
  for (const auto& [center, radius] : filter_.balls) {
    filter_lo = filter_lo.cwiseMin(center - Eigen::Vector3d::Constant(radius));
    filter_hi = filter_hi.cwiseMax(center + Eigen::Vector3d::Constant(radius));
  }
  std::vector<Cell> cells;
  cells.reserve(count);
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const int side = 1 << (kTreeDepth - static_cast<int>(it.getDepth()));
    const double half = 0.5 * it.getSize();
    const int x0 = static_cast<int>(std::lround((it.getX() - half) / resolution_));
    const int y0 = static_cast<int>(std::lround((it.getY() - half) / resolution_));
    const int z0 = static_cast<int>(std::lround((it.getZ() - half) / resolution_));
    for (int z = z0; z < z0 + side; ++z) {
      stopped();
      if ((z + 1) * resolution_ <= floor) continue;
      for (int y = y0; y < y0 + side; ++y)
        for (int x = x0; x < x0 + side; ++x) {
          const Eigen::Vector3d lo = Eigen::Vector3d(x, y, z) * resolution_;
          const bool near_filter = (lo.array() <= filter_hi.array()).all() &&
                                   (lo.array() + resolution_ >= filter_lo.array()).all();
          if (near_filter && filter_.excludes(lo, resolution_)) continue;
          cells.push_back({x, y, z});
        }
    }
  }
  voxels_ = cells.size();
  if (cells.empty()) return;
  for (const auto& b : merge_cells(cells))
    boxes_.push_back({Eigen::Vector3d(b[0], b[1], b[2]) * resolution_,
                      Eigen::Vector3d(b[3] + 1, b[4] + 1, b[5] + 1) * resolution_});
  // Buckets over the boxes' bounding box, each listing the boxes that overlap it.
  bucket_ = std::max(0.2, resolution_);
  Eigen::Vector3d lo = boxes_.front().lo, hi = boxes_.front().hi;
  for (const auto& b : boxes_) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  origin_ = (lo / bucket_).array().floor().matrix() * bucket_;
  std::size_t buckets = 1;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - origin_[a]) / bucket_)));
    buckets *= static_cast<std::size_t>(dims_[a]);
  }
  if (buckets > options_.max_buckets) {
    std::ostringstream s;
    s << source_ << ": the occupied voxels span " << hi.x() - lo.x() << " x " << hi.y() - lo.y()
      << " x " << hi.z() - lo.z() << " m, " << buckets << " buckets of " << bucket_
      << " m (the limit is " << options_.max_buckets << ")";
    throw Error(s.str());
  }
  auto range = [&](const ObstacleBox& b, Eigen::Array3i& first, Eigen::Array3i& last) {
    for (int a = 0; a < 3; ++a) {
      first[a] = std::clamp(static_cast<int>(std::floor((b.lo[a] - origin_[a]) / bucket_)), 0,
                            dims_[a] - 1);
      last[a] = std::clamp(static_cast<int>(std::ceil((b.hi[a] - origin_[a]) / bucket_)) - 1,
                           first[a], dims_[a] - 1);
    }
  };
  auto index = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1]) +
            static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(x);
  };
  bucket_start_.assign(buckets + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::size_t b = 0; b < buckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
      bucket_boxes_.resize(bucket_start_.back());
      fill.assign(bucket_start_.begin(), bucket_start_.end() - 1);
    }
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
      Eigen::Array3i first, last;
      range(boxes_[i], first, last);
      for (int z = first[2]; z <= last[2]; ++z)
        for (int y = first[1]; y <= last[1]; ++y)
          for (int x = first[0]; x <= last[0]; ++x) {
            const std::size_t b = index(x, y, z);
            if (pass == 0)
              ++bucket_start_[b + 1];
            else
              bucket_boxes_[fill[b]++] = static_cast<std::uint32_t>(i);
          }
    }
  }
}

ObstacleMap::~ObstacleMap() = default;

void ObstacleMap::boxes_near(const Eigen::Vector3d& p, double radius,
                             std::vector<std::uint32_t>& out) const {
  out.clear();
  if (boxes_.empty() || !(radius >= 0.0)) return;
  Eigen::Array3i first, last;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor((p[a] - radius - origin_[a]) / bucket_);
    const double hi = std::floor((p[a] + radius - origin_[a]) / bucket_);
    if (!(hi >= 0.0) || !(lo < dims_[a])) return;  // also NaN
    first[a] = static_cast<int>(std::max(lo, 0.0));
    last[a] = static_cast<int>(std::min(hi, dims_[a] - 1.0));
  }
  const double r2 = radius * radius;
  for (int z = first[2]; z <= last[2]; ++z)
    for (int y = first[1]; y <= last[1]; ++y)
      for (int x = first[0]; x <= last[0]; ++x) {
        const std::size_t b = (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1]) +
                               static_cast<std::size_t>(y)) *
                                  static_cast<std::size_t>(dims_[0]) +
                              static_cast<std::size_t>(x);
        for (std::uint32_t i = bucket_start_[b]; i < bucket_start_[b + 1]; ++i) {
          const ObstacleBox& box = boxes_[bucket_boxes_[i]];
          if (box_distance_squared(p, box.lo, box.hi - box.lo) <= r2)
            out.push_back(bucket_boxes_[i]);
        }
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void ObstacleMap::distance(const Eigen::Vector3d& p, double max_distance,
                           ObstacleDistance& out) const {
  out = ObstacleDistance{};
  out.distance = max_distance;
  out.closest = p;
  std::vector<std::uint32_t> near;
  boxes_near(p, max_distance, near);
  ObstacleDistance d;
  for (const std::uint32_t b : near) {
    box_signed_distance(boxes_[b], p, d);
    if (d.distance < out.distance) {
      out = d;
      out.box = static_cast<int>(b);
    }
  }
}

std::shared_ptr<const ObstacleMap> load_obstacle_map(const std::string& file,
                                                     const ObstacleMapOptions& options,
                                                     const SelfFilter& filter) {
  const std::string bytes = read_regular_file(file, kMaxMapBytes, "obstacle map");
  Header header;
  auto tree = read_tree(bytes, file, header);
  return std::make_shared<const ObstacleMap>(std::move(tree), options, file, filter);
}

std::shared_ptr<const ObstacleMap> obstacle_map_from_message(const tandem::octomap_t& msg,
                                                             const ObstacleMapOptions& options,
                                                             const SelfFilter& filter) {
  if (msg.frame != "world")
    throw Error("octomap_t.frame: " + messaging::quote(msg.frame) +
                ", expected 'world' (maps are in world coordinates)");
  if (msg.id != "OcTree")
    throw Error("octomap_t.id: " + messaging::quote(msg.id) +
                ": only OcTree (occupancy) maps are supported");
  if (msg.binary != 0 && msg.binary != 1)
    throw Error("octomap_t.binary: " + std::to_string(msg.binary) + ", expected 0 or 1");
  if (msg.num_bytes < 0 || static_cast<std::size_t>(msg.num_bytes) != msg.data.size())
    throw Error("octomap_t.num_bytes: " + std::to_string(msg.num_bytes) + " for " +
                std::to_string(msg.data.size()) + " bytes of data");
  if (msg.data.size() > kMaxMapBytes)
    throw Error("octomap_t.data: larger than " + std::to_string(kMaxMapBytes >> 20) + " MiB");
  if (!std::isfinite(msg.resolution) || msg.resolution < 1e-3 || msg.resolution > 10.0)
    throw Error("octomap_t.resolution: " + std::to_string(msg.resolution) +
                " m, expected [0.001, 10]");
  const std::string_view bytes(reinterpret_cast<const char*>(msg.data.data()), msg.data.size());
  Header header;
  auto tree = read_tree(bytes, "octomap_t.data", header);
  if (header.binary != (msg.binary == 1))
    throw Error(std::string("octomap_t.binary: ") + (msg.binary ? "1" : "0") + " but the data is " +
                (header.binary ? "writeBinary()" : "write()") + " format");
  // OctoMap's writers print the resolution to 6 digits.
  if (std::abs(header.resolution - msg.resolution) > 1e-5 * msg.resolution) {
    std::ostringstream s;
    s << "octomap_t.resolution: " << msg.resolution << " m disagrees with the tree's "
      << header.resolution << " m";
    throw Error(s.str());
  }
  std::ostringstream source;
  source << "octomap_t of utime " << msg.utime;
  return std::make_shared<const ObstacleMap>(std::move(tree), options, source.str(), filter);
}

std::shared_ptr<const ObstacleMap> make_obstacle_map(const octomap::OcTree& tree,
                                                     const ObstacleMapOptions& options,
                                                     const std::string& source,
                                                     const SelfFilter& filter) {
  return std::make_shared<const ObstacleMap>(std::make_unique<octomap::OcTree>(tree), options,
                                             source, filter);
}

tandem::octomap_t octomap_message(const octomap::OcTree& tree, bool binary, int64_t utime) {
  // OctoMap's own header, written here at full precision (its writers print 6 digits, and a
  // "done." on stdout).
  std::ostringstream s;
  s.precision(17);
  s << "# Octomap OcTree " << (binary ? "binary " : "") << "file\nid " << tree.getTreeType()
    << "\nsize " << tree.size() << "\nres " << tree.getResolution() << "\ndata\n";
  if (binary)
    tree.writeBinaryData(s);
  else
    tree.writeData(s);
  const std::string bytes = s.str();
  tandem::octomap_t msg{};
  msg.utime = utime;
  msg.frame = "world";
  msg.resolution = tree.getResolution();
  msg.id = tree.getTreeType();
  msg.binary = binary ? 1 : 0;
  msg.data.assign(bytes.begin(), bytes.end());
  msg.num_bytes = static_cast<int32_t>(msg.data.size());
  return msg;
}

}  // namespace tandem::planner
