#include "tandem/planner/obstacle_map.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

#include "tandem/dynamics/error.hpp"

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
    throw Error(where + ": not an OctoMap file: the first line is '" +
                std::string(line.substr(0, 60)) +
                "', expected '# Octomap OcTree file' or '# Octomap OcTree binary file'");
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
      throw Error(where + ": unknown header line '" + std::string(line.substr(0, 60)) + "'");
    }
  }
  if (!has_id) throw Error(where + ": header without a tree id");
  if (!has_size) throw Error(where + ": header without a valid node count ('size')");
  if (!has_res || !std::isfinite(h.resolution) || h.resolution < 1e-3 || h.resolution > 10.0)
    throw Error(where + ": header 'res' must be a resolution in [0.001, 10] m");
  if (h.id != "OcTree")
    throw Error(where + ": tree id '" + h.id + "': only OcTree (occupancy) maps are supported");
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

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

}  // namespace

ObstacleMap::ObstacleMap(std::unique_ptr<octomap::OcTree> tree, const ObstacleMapOptions& options,
                         std::string source)
    : tree_(std::move(tree)), options_(options), source_(std::move(source)) {
  resolution_ = tree_->getResolution();
  if (!(options_.self_filter >= 0.0) || !std::isfinite(options_.floor))
    throw Error(source_ + ": the obstacle options' floor must be finite, self_filter >= 0");
  // Voxels per bucket edge: about 0.1 m, a whole number of voxels so every voxel lies in one.
  const auto per_bucket = std::max<std::int64_t>(1, std::llround(0.1 / resolution_));
  bucket_ = static_cast<double>(per_bucket) * resolution_;
  // Count first: a pruned node of 2^k voxels a side expands to 8^k of them.
  std::size_t count = 0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double top = it.getZ() + 0.5 * it.getSize();
    if (top <= options_.floor + 1e-9 * resolution_) continue;
    const std::size_t side = std::size_t{1} << (kTreeDepth - static_cast<int>(it.getDepth()));
    count += side * side * side;
    if (count > options_.max_voxels)
      throw Error(source_ + ": the map holds more than " + std::to_string(options_.max_voxels) +
                  " occupied voxels at its finest resolution (the limit)");
  }
  std::vector<Eigen::Array3i> cells;
  cells.reserve(count);
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const int side = 1 << (kTreeDepth - static_cast<int>(it.getDepth()));
    const double half = 0.5 * it.getSize();
    const Eigen::Array3i lo(static_cast<int>(std::lround((it.getX() - half) / resolution_)),
                            static_cast<int>(std::lround((it.getY() - half) / resolution_)),
                            static_cast<int>(std::lround((it.getZ() - half) / resolution_)));
    for (int z = 0; z < side; ++z) {
      if ((lo[2] + z + 1) * resolution_ <= options_.floor + 1e-9 * resolution_) continue;
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) cells.push_back(lo + Eigen::Array3i(x, y, z));
    }
  }
  if (cells.empty()) return;
  Eigen::Array3i lo = cells.front(), hi = cells.front();
  for (const auto& c : cells) {
    lo = lo.min(c);
    hi = hi.max(c);
  }
  Eigen::Array3i first;
  std::size_t buckets = 1;
  for (int a = 0; a < 3; ++a) {
    first[a] = static_cast<int>(floor_div(lo[a], per_bucket));
    dims_[a] = static_cast<int>(floor_div(hi[a], per_bucket)) - first[a] + 1;
    buckets *= static_cast<std::size_t>(dims_[a]);
  }
  if (buckets > options_.max_buckets) {
    std::ostringstream s;
    s << source_ << ": the occupied voxels span " << dims_[0] * bucket_ << " x "
      << dims_[1] * bucket_ << " x " << dims_[2] * bucket_ << " m, " << buckets << " buckets of "
      << bucket_ << " m (the limit is " << options_.max_buckets << ")";
    throw Error(s.str());
  }
  origin_ = first.cast<double>() * bucket_;
  // Voxels sorted by bucket (a counting sort), each bucket a range.
  std::vector<std::uint32_t> of(cells.size());
  bucket_start_.assign(buckets + 1, 0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    Eigen::Array3i b;
    for (int a = 0; a < 3; ++a)
      b[a] = static_cast<int>(floor_div(cells[i][a], per_bucket)) - first[a];
    of[i] = static_cast<std::uint32_t>(bucket_index(b[0], b[1], b[2]));
    ++bucket_start_[of[i] + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  voxel_min_.resize(cells.size());
  std::vector<std::uint32_t> fill(bucket_start_.begin(), bucket_start_.end() - 1);
  for (std::size_t i = 0; i < cells.size(); ++i)
    voxel_min_[fill[of[i]]++] = cells[i].cast<double>() * resolution_;
  // Chebyshev distance transform of the occupied buckets: two chamfer passes over the 26
  // neighbours, exact for this metric.
  clearance_.assign(buckets, 255);
  for (std::size_t b = 0; b < buckets; ++b)
    if (bucket_start_[b + 1] > bucket_start_[b]) clearance_[b] = 0;
  auto pass = [&](int sign) {
    const int n = static_cast<int>(buckets);
    for (int step = 0; step < n; ++step) {
      const int b = sign > 0 ? step : n - 1 - step;
      const int x = b % dims_[0], y = (b / dims_[0]) % dims_[1], z = b / (dims_[0] * dims_[1]);
      int best = clearance_[static_cast<std::size_t>(b)];
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            // Only neighbours this pass has already visited.
            const int order = (dz * 3 + dy) * 3 + dx;
            if (sign * order >= 0) continue;
            const int nx = x + dx, ny = y + dy, nz = z + dz;
            if (nx < 0 || ny < 0 || nz < 0 || nx >= dims_[0] || ny >= dims_[1] || nz >= dims_[2])
              continue;
            best = std::min(best, clearance_[bucket_index(nx, ny, nz)] + 1);
          }
      clearance_[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(std::min(best, 255));
    }
  };
  pass(1);
  pass(-1);
}

ObstacleMap::~ObstacleMap() = default;

bool ObstacleMap::bucket_range(const Eigen::Vector3d& p, double radius, Range& r) const {
  if (voxel_min_.empty()) return false;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor((p[a] - radius - origin_[a]) / bucket_);
    const double hi = std::floor((p[a] + radius - origin_[a]) / bucket_);
    if (!(hi >= 0.0) || !(lo < dims_[a])) return false;  // also NaN
    r.lo[a] = static_cast<int>(std::max(lo, 0.0));
    r.hi[a] = static_cast<int>(std::min(hi, dims_[a] - 1.0));
  }
  return true;
}

void ObstacleMap::distance(const Eigen::Vector3d& p, double max_distance, ObstacleDistance& out,
                           const std::vector<std::uint8_t>& excluded) const {
  out.distance = max_distance;
  out.gradient.setZero();
  out.hessian.setZero();
  out.closest = p;
  out.voxel = -1;
  Range range;
  if (!bucket_range(p, max_distance, range)) return;
  // p's bucket (maybe outside the grid) and the first ring of buckets around it that can hold a
  // voxel: the coarse clearance inside the grid, the way to the grid outside it.
  Eigen::Array3i c;
  int ring = 0;
  for (int a = 0; a < 3; ++a) {
    c[a] = static_cast<int>(std::clamp(std::floor((p[a] - origin_[a]) / bucket_), -1e8, 1e8));
    ring = std::max({ring, -c[a], c[a] - (dims_[a] - 1)});
  }
  if (ring == 0) ring = clearance_[bucket_index(c[0], c[1], c[2])];
  const int last_ring = std::max({c[0] - range.lo[0], range.hi[0] - c[0], c[1] - range.lo[1],
                                  range.hi[1] - c[1], c[2] - range.lo[2], range.hi[2] - c[2]});
  double best2 = max_distance * max_distance;
  int best = -1;
  // Visits bucket (x, y, z); true when p lies in (or on) a voxel: nothing can be nearer.
  auto visit = [&](int x, int y, int z) {
    const std::size_t b = bucket_index(x, y, z);
    const std::uint32_t end = bucket_start_[b + 1];
    if (bucket_start_[b] == end) return false;
    const Eigen::Vector3d corner = origin_ + Eigen::Vector3d(x, y, z) * bucket_;
    if (box_distance_squared(p, corner, bucket_) >= best2) return false;
    for (std::uint32_t i = bucket_start_[b]; i < end; ++i) {
      if (!excluded.empty() && excluded[i]) continue;
      const double d2 = box_distance_squared(p, voxel_min_[i], resolution_);
      if (d2 < best2) {
        best2 = d2;
        best = static_cast<int>(i);
        if (d2 == 0.0) return true;
      }
    }
    return false;
  };
  for (bool inside = false; ring <= last_ring && !inside; ++ring) {
    // Every bucket of ring s (Chebyshev distance s from p's) is at least s - 1 buckets away.
    const double gap = (ring - 1) * bucket_;
    if (ring > 1 && gap * gap >= best2) break;
    const int x0 = std::max(c[0] - ring, range.lo[0]), x1 = std::min(c[0] + ring, range.hi[0]);
    for (int z = std::max(c[2] - ring, range.lo[2]);
         z <= std::min(c[2] + ring, range.hi[2]) && !inside; ++z)
      for (int y = std::max(c[1] - ring, range.lo[1]);
           y <= std::min(c[1] + ring, range.hi[1]) && !inside; ++y) {
        if (std::abs(z - c[2]) == ring || std::abs(y - c[1]) == ring) {
          for (int x = x0; x <= x1 && !inside; ++x) inside = visit(x, y, z);
          continue;
        }
        // Inside the ring's cube in y and z: only its two x faces.
        if (c[0] - ring >= range.lo[0] && c[0] - ring <= range.hi[0])
          inside = visit(c[0] - ring, y, z);
        if (!inside && ring > 0 && c[0] + ring >= range.lo[0] && c[0] + ring <= range.hi[0])
          inside = visit(c[0] + ring, y, z);
      }
  }
  if (best < 0) return;
  const Eigen::Vector3d& lo = voxel_min_[static_cast<std::size_t>(best)];
  const Eigen::Vector3d hi = lo.array() + resolution_;
  out.voxel = best;
  out.closest = p.cwiseMax(lo).cwiseMin(hi);
  const Eigen::Vector3d e = p - out.closest;
  const double d = e.norm();
  if (d > 1e-12) {
    // Outside: d = |p - clamp(p)|; d^2 d / dp^2 = (D - n n^T) / d, D the axes clamped.
    out.distance = d;
    out.gradient = e / d;
    for (int a = 0; a < 3; ++a) out.hessian(a, a) = e[a] != 0.0 ? 1.0 : 0.0;
    out.hessian -= out.gradient * out.gradient.transpose();
    out.hessian /= d;
    return;
  }
  // Inside (or on the surface): minus the depth below the nearest face, whose outward normal is
  // the gradient; it continues the outside distance across that face.
  double depth = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
    for (const double sign : {-1.0, 1.0}) {
      const double to_face = sign < 0 ? p[a] - lo[a] : hi[a] - p[a];
      if (to_face < depth) {
        depth = to_face;
        out.gradient.setZero();
        out.gradient[a] = sign;
        out.closest = p;
        out.closest[a] = sign < 0 ? lo[a] : hi[a];
      }
    }
  out.distance = -depth;
}

namespace {

std::string read_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw Error(file + ": cannot open the obstacle map");
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<std::size_t>(size) > kMaxMapBytes)
    throw Error(file + ": obstacle map larger than " + std::to_string(kMaxMapBytes >> 20) + " MiB");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), size)) throw Error(file + ": cannot read the obstacle map");
  return bytes;
}

}  // namespace

std::shared_ptr<const ObstacleMap> load_obstacle_map(const std::string& file,
                                                     const ObstacleMapOptions& options) {
  const std::string bytes = read_file(file);
  Header header;
  auto tree = read_tree(bytes, file, header);
  return std::make_shared<const ObstacleMap>(std::move(tree), options, file);
}

std::shared_ptr<const ObstacleMap> obstacle_map_from_message(const tandem::octomap_t& msg,
                                                             const ObstacleMapOptions& options) {
  if (msg.frame != "world")
    throw Error("octomap_t.frame: '" + msg.frame +
                "', expected 'world' (maps are in world "
                "coordinates)");
  if (msg.id != "OcTree")
    throw Error("octomap_t.id: '" + msg.id + "': only OcTree (occupancy) maps are supported");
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
  return std::make_shared<const ObstacleMap>(std::move(tree), options, source.str());
}

std::shared_ptr<const ObstacleMap> make_obstacle_map(const octomap::OcTree& tree,
                                                     const ObstacleMapOptions& options,
                                                     const std::string& source) {
  return std::make_shared<const ObstacleMap>(std::make_unique<octomap::OcTree>(tree), options,
                                             source);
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
