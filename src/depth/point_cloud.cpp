#include "depth/point_cloud.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/lzf.hpp"

namespace vitruvian::depth {

namespace fs = std::filesystem;

namespace {

struct Field {
  std::string name;
  char type = 'F';  // F float, I signed, U unsigned
  int size = 4;
  int count = 1;   // values per point (PCD COUNT)
  int offset = 0;  // bytes into a binary row
  int value = 0;   // index of its first value in a point's values
  int bytes() const { return size * count; }
};

double read_value(const char* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 8) {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      } else {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
    case 'I':
      if (f.size == 1) return static_cast<std::int8_t>(*p);
      if (f.size == 2) {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
    default:
      if (f.size == 1) return static_cast<std::uint8_t>(*p);
      if (f.size == 2) {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
  }
}

// Builds the cloud from rows of named values.
struct Layout {
  std::vector<Field> fields;
  int stride = 0;  // bytes of a binary row
  int values = 0;  // values of a point (ascii: of a row)
  /// The index of the value of field `n` in a point's values, -1 without one.
  int value_of(const std::string& n) const {
    for (const auto& f : fields)
      if (f.name == n) return f.value;
    return -1;
  }
};

Point6 make_point(const std::vector<double>& v, const Layout& l) {
  Point6 p;
  p.position = {v[static_cast<std::size_t>(l.value_of("x"))],
                v[static_cast<std::size_t>(l.value_of("y"))],
                v[static_cast<std::size_t>(l.value_of("z"))]};
  const int vx = l.value_of("vx"), vy = l.value_of("vy"), vz = l.value_of("vz");
  if (vx >= 0 && vy >= 0 && vz >= 0) {
    p.velocity = {v[static_cast<std::size_t>(vx)], v[static_cast<std::size_t>(vy)],
                  v[static_cast<std::size_t>(vz)]};
    p.has_velocity = p.velocity.allFinite();
  }
  return p;
}

/// x, y and z present, and the fields read (x y z vx vy vz) single values.
void require_xyz(const Layout& l, const fs::path& path) {
  if (l.value_of("x") < 0 || l.value_of("y") < 0 || l.value_of("z") < 0)
    throw FileError(path.string(), "has no x, y and z fields");
  for (const auto& f : l.fields)
    if (f.count != 1 && (f.name == "x" || f.name == "y" || f.name == "z" || f.name == "vx" ||
                         f.name == "vy" || f.name == "vz"))
      throw FileError(path.string(), "field '" + f.name + "' has COUNT " + std::to_string(f.count) +
                                         " (a coordinate is one value)");
}

/// A field's type and size as PCD/PLY may state them: F 4 or 8, I/U 1, 2 or 4.
void check_field(const Field& f, const fs::path& path) {
  const bool ok = f.type == 'F' ? f.size == 4 || f.size == 8
                                : (f.type == 'I' || f.type == 'U') &&
                                      (f.size == 1 || f.size == 2 || f.size == 4);
  if (!ok)
    throw FileError(path.string(), "field '" + f.name + "' has TYPE " + std::string(1, f.type) +
                                       " SIZE " + std::to_string(f.size) +
                                       " (F 4/8, I or U 1/2/4 are read)");
}

/// A count the header states, bounded by what the rest of the file can hold:
/// `bytes_each` bytes per point (binary), or one value and a separator per
/// field (ascii), so that no header makes us allocate more than the file.
void check_count(long count, std::uintmax_t held, std::uintmax_t bytes_each, const char* what,
                 const fs::path& path) {
  if (count < 0) throw FileError(path.string(), std::string(what) + " must be >= 0");
  if (bytes_each > 0 && static_cast<std::uintmax_t>(count) > held / bytes_each)
    throw FileError(path.string(), "is truncated: its header claims " + std::to_string(count) +
                                       " points, the " + std::to_string(held) +
                                       " bytes after it hold fewer");
}

/// The bytes of the file after the header that `in` has just read.
std::uintmax_t bytes_after_header(std::ifstream& in, std::uintmax_t file_size) {
  const auto at = static_cast<std::uintmax_t>(std::max<std::streamoff>(in.tellg(), 0));
  return file_size - std::min(at, file_size);
}

/// One point's values from an ascii row: exactly one value per field.
void read_ascii_row(std::ifstream& in, std::vector<double>& values, long i, long count,
                    const fs::path& path) {
  std::string line;
  do {
    if (!std::getline(in, line))
      throw FileError(path.string(), "is truncated: " + std::to_string(i) + " of " +
                                         std::to_string(count) + " points");
  } while (line.find_first_not_of(" \t\r") == std::string::npos);
  std::istringstream row(line);
  std::string token;
  std::size_t n = 0;
  while (row >> token) {
    if (n == values.size())
      throw FileError(path.string(), "point " + std::to_string(i) + " has more than " +
                                         std::to_string(values.size()) + " values");
    // Tokens through strtod, which also reads "nan" (no velocity measured).
    char* end = nullptr;
    values[n++] = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0')
      throw FileError(path.string(),
                      "point " + std::to_string(i) + " has a bad value '" + token + "'");
  }
  if (n != values.size())
    throw FileError(path.string(), "point " + std::to_string(i) + " has " + std::to_string(n) +
                                       " values, expected " + std::to_string(values.size()));
}

/// Point `i` of the file from its values, kept unless a coordinate is NaN or
/// infinite (no measurement); FileError for a coordinate or velocity beyond
/// kMaxCloudCoordinate (a km-wide scene has none, and far larger ones
/// overflow the float distances and integer voxel keys downstream).
void keep_point(PointCloud& cloud, const std::vector<double>& values, const Layout& l, long i,
                const fs::path& path) {
  Point6 p = make_point(values, l);
  if (!p.position.allFinite()) return;
  const bool fast = p.has_velocity && p.velocity.lpNorm<Eigen::Infinity>() > kMaxCloudCoordinate;
  if (p.position.lpNorm<Eigen::Infinity>() > kMaxCloudCoordinate || fast)
    throw FileError(path.string(), "point " + std::to_string(i) + " has a " +
                                       (fast ? "velocity" : "coordinate") +
                                       " beyond 1e6 in magnitude (metres, metres per second)");
  cloud.push_back(p);
}

/// Point `i` from a binary row of `l.stride` bytes.
void add_binary_row(PointCloud& cloud, const char* row, const Layout& l,
                    std::vector<double>& values, long i, const fs::path& path) {
  for (const auto& f : l.fields)
    for (int k = 0; k < f.count; ++k)
      values[static_cast<std::size_t>(f.value + k)] = read_value(row + f.offset + k * f.size, f);
  keep_point(cloud, values, l, i, path);
}

PointCloud read_body(std::ifstream& in, const Layout& l, long count, bool binary,
                     const fs::path& path) {
  PointCloud cloud;
  cloud.reserve(static_cast<std::size_t>(count));
  std::vector<double> values(static_cast<std::size_t>(l.values));
  std::vector<char> row(static_cast<std::size_t>(l.stride));
  for (long i = 0; i < count; ++i) {
    if (binary) {
      in.read(row.data(), l.stride);
      if (!in)
        throw FileError(path.string(), "is truncated: " + std::to_string(i) + " of " +
                                           std::to_string(count) + " points");
      add_binary_row(cloud, row.data(), l, values, i, path);
    } else {
      read_ascii_row(in, values, i, count, path);
      keep_point(cloud, values, l, i, path);
    }
  }
  return cloud;
}

/// The fields of PCL's binary_compressed layout: all but the padding fields
/// named "_", which PCL leaves out of the compressed block.
std::vector<const Field*> compressed_fields(const Layout& l) {
  std::vector<const Field*> out;
  for (const auto& f : l.fields)
    if (f.name != "_") out.push_back(&f);
  return out;
}

/// The uncompressed size a binary_compressed block claims, checked against
/// the header's `points` and the bounds; `compressed` its stored size.
std::size_t check_compressed_sizes(std::uint32_t compressed, std::uint32_t claimed,
                                   std::uintmax_t held, long points, std::uintmax_t point_bytes,
                                   const fs::path& path) {
  const std::string p = path.string();
  if (compressed > held)
    throw FileError(p, "is truncated: its binary_compressed block claims " +
                           std::to_string(compressed) + " bytes, the file holds " +
                           std::to_string(held) + " after the sizes");
  if (static_cast<std::uintmax_t>(points) > kMaxCompressedCloudBytes / point_bytes)
    throw FileError(p, "claims " + std::to_string(points) + " points of " +
                           std::to_string(point_bytes) + " bytes, more than the " +
                           std::to_string(kMaxCompressedCloudBytes) +
                           " bytes a binary_compressed cloud may expand to");
  const std::uintmax_t expected = static_cast<std::uintmax_t>(points) * point_bytes;
  if (claimed != expected)
    throw FileError(p, "has a binary_compressed block claiming " + std::to_string(claimed) +
                           " bytes uncompressed, but its " + std::to_string(points) +
                           " points of " + std::to_string(point_bytes) + " bytes are " +
                           std::to_string(expected));
  if (claimed > std::uintmax_t{compressed} * io::kLzfMaxRatio)
    throw FileError(p, "has a binary_compressed block of " + std::to_string(compressed) +
                           " bytes, which cannot expand to the " + std::to_string(claimed) +
                           " it claims");
  return claimed;
}

/// PCL's binary_compressed body: two uint32 (compressed and uncompressed
/// size), then an LZF block expanding to the fields column by column (every
/// point's first field, then every point's second, ...), not row by row.
PointCloud read_compressed_body(std::ifstream& in, const Layout& l, long points,
                                std::uintmax_t held, const fs::path& path) {
  std::uint32_t sizes[2];
  if (held < sizeof sizes || !in.read(reinterpret_cast<char*>(sizes), sizeof sizes))
    throw FileError(path.string(), "is truncated: no binary_compressed sizes after the header");
  const auto fields = compressed_fields(l);
  std::uintmax_t point_bytes = 0;
  for (const Field* f : fields) point_bytes += static_cast<std::uintmax_t>(f->bytes());
  const std::size_t size =
      check_compressed_sizes(sizes[0], sizes[1], held - sizeof sizes, points, point_bytes, path);
  std::vector<unsigned char> block(sizes[0]);
  if (!in.read(reinterpret_cast<char*>(block.data()), static_cast<std::streamsize>(block.size())))
    throw FileError(path.string(), "is truncated inside its binary_compressed block");
  std::vector<char> columns;
  try {
    columns = io::lzf_decompress(block, size);
  } catch (const Error& e) {
    throw FileError(path.string(),
                    std::string("has a corrupt binary_compressed block: ") + e.what());
  }
  // Each field's column starts after the columns of the fields before it.
  std::vector<std::size_t> column(fields.size());
  for (std::size_t f = 1; f < fields.size(); ++f)
    column[f] = column[f - 1] + static_cast<std::size_t>(points) * fields[f - 1]->bytes();
  PointCloud cloud;
  cloud.reserve(static_cast<std::size_t>(points));
  std::vector<double> values(static_cast<std::size_t>(l.values));
  std::vector<char> row(static_cast<std::size_t>(l.stride));
  for (std::size_t i = 0; i < static_cast<std::size_t>(points); ++i) {
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const auto n = static_cast<std::size_t>(fields[f]->bytes());
      std::memcpy(row.data() + fields[f]->offset, columns.data() + column[f] + i * n, n);
    }
    add_binary_row(cloud, row.data(), l, values, static_cast<long>(i), path);
  }
  return cloud;
}

/// The numbers after a PCD header key; FileError naming the key when one is no number.
template <class T>
std::vector<T> header_values(std::istringstream& ss, const std::string& key, const fs::path& path) {
  std::vector<T> out;
  std::string token;
  while (ss >> token) {
    std::istringstream t(token);
    T v{};
    if (!(t >> v) || !t.eof())
      throw FileError(path.string(), key + " has a bad value '" + token + "'");
    out.push_back(v);
  }
  return out;
}

/// One number after a PCD header key.
long header_value(std::istringstream& ss, const std::string& key, const fs::path& path) {
  const auto v = header_values<long>(ss, key, path);
  if (v.size() != 1) throw FileError(path.string(), key + " needs one whole number");
  return v[0];
}

/// What a PCD header states, read up to and including its DATA line.
struct PcdHeader {
  std::vector<std::string> names;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  long points = -1, width = 0, height = 1;
  std::string data;
};

PcdHeader read_pcd_header(std::ifstream& in, const fs::path& path) {
  PcdHeader h;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "FIELDS") {
      std::string n;
      while (ss >> n) h.names.push_back(n);
    } else if (key == "SIZE") {
      h.sizes = header_values<int>(ss, key, path);
    } else if (key == "TYPE") {
      char t;
      while (ss >> t) h.types.push_back(t);
    } else if (key == "COUNT") {
      h.counts = header_values<int>(ss, key, path);
    } else if (key == "WIDTH")
      h.width = header_value(ss, key, path);
    else if (key == "HEIGHT")
      h.height = header_value(ss, key, path);
    else if (key == "POINTS")
      h.points = header_value(ss, key, path);
    else if (key == "DATA") {
      ss >> h.data;
      break;
    }
  }
  if (h.data.empty()) throw FileError(path.string(), "is not a PCD file (no DATA line)");
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    throw FileError(path.string(),
                    "has PCD data '" + h.data + "' (ascii, binary or binary_compressed)");
  return h;
}

/// The fields a PCD header states, each checked; COUNT values in [1, 65536].
Layout pcd_layout(const PcdHeader& h, const fs::path& path) {
  if (h.sizes.size() != h.names.size() || h.types.size() != h.names.size() ||
      (!h.counts.empty() && h.counts.size() != h.names.size()))
    throw FileError(path.string(), "has FIELDS, SIZE, TYPE and COUNT of different lengths");
  Layout l;
  long long offset = 0, values = 0;
  for (std::size_t i = 0; i < h.names.size(); ++i) {
    Field f{h.names[i], h.types[i], h.sizes[i], h.counts.empty() ? 1 : h.counts[i]};
    check_field(f, path);
    if (f.count < 1 || f.count > 65536)
      throw FileError(path.string(), "field '" + f.name + "' has COUNT " + std::to_string(f.count) +
                                         " (1 to 65536)");
    f.offset = static_cast<int>(offset);
    f.value = static_cast<int>(values);
    offset += f.bytes();
    values += f.count;
    if (offset > (1 << 24))  // also keeps the int offsets above from overflowing
      throw FileError(path.string(), "has points of more than 16 MiB");
    l.fields.push_back(f);
  }
  l.stride = static_cast<int>(offset);
  l.values = static_cast<int>(values);
  require_xyz(l, path);
  return l;
}

PointCloud read_pcd(const fs::path& path) {
  const std::uintmax_t file_size = io::regular_file_size(path);
  std::ifstream in(path, std::ios::binary);
  const PcdHeader h = read_pcd_header(in, path);
  const Layout l = pcd_layout(h, path);
  const bool binary = h.data != "ascii", compressed = h.data == "binary_compressed";
  const std::uintmax_t held = bytes_after_header(in, file_size);
  // A compressed point may take less than a byte (at most kLzfMaxRatio per byte).
  const std::uintmax_t room = compressed ? held * io::kLzfMaxRatio : held;
  check_count(h.width, room, 1, "WIDTH", path);
  check_count(h.height, room, 1, "HEIGHT", path);
  long points = h.points;
  if (points < 0) {  // WIDTH x HEIGHT, or more than the file holds where that overflows
    const auto w = static_cast<std::uintmax_t>(h.width), ht = static_cast<std::uintmax_t>(h.height);
    points = static_cast<long>(w != 0 && ht > room / w ? room + 1 : w * ht);
  }
  if (compressed) return read_compressed_body(in, l, points, held, path);
  // An ascii point takes a value and a separator per value at least.
  const std::uintmax_t each =
      binary ? static_cast<std::uintmax_t>(l.stride) : 2 * static_cast<std::uintmax_t>(l.values);
  check_count(points, held + 1, each, "POINTS", path);
  return read_body(in, l, points, binary, path);
}

PointCloud read_ply(const fs::path& path) {
  const std::uintmax_t file_size = io::regular_file_size(path);
  std::ifstream in(path, std::ios::binary);
  std::string line, format;
  Layout l;
  long vertices = -1;
  bool in_vertex = false;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) throw FileError(path.string(), "is not a PLY file");
  int offset = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "format")
      ss >> format;
    else if (key == "element") {
      std::string name;
      long n = -1;
      if (!(ss >> name >> n) || n < 0)
        throw FileError(path.string(), "element '" + name + "' has no count");
      in_vertex = name == "vertex";
      if (in_vertex)
        vertices = n;
      else if (vertices < 0)
        throw FileError(path.string(), "has elements before 'vertex' (not supported)");
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      ss >> type >> name;
      if (type == "list") throw FileError(path.string(), "has a list property in 'vertex'");
      static const std::map<std::string, std::pair<char, int>> kinds = {
          {"float", {'F', 4}},  {"float32", {'F', 4}}, {"double", {'F', 8}}, {"float64", {'F', 8}},
          {"uchar", {'U', 1}},  {"uint8", {'U', 1}},   {"char", {'I', 1}},   {"int8", {'I', 1}},
          {"ushort", {'U', 2}}, {"uint16", {'U', 2}},  {"short", {'I', 2}},  {"int16", {'I', 2}},
          {"uint", {'U', 4}},   {"uint32", {'U', 4}},  {"int", {'I', 4}},    {"int32", {'I', 4}}};
      const auto it = kinds.find(type);
      if (it == kinds.end()) throw FileError(path.string(), "has property type '" + type + "'");
      const int value = static_cast<int>(l.fields.size());
      l.fields.push_back({name, it->second.first, it->second.second, 1, offset, value});
      offset += it->second.second;
    } else if (key == "end_header") {
      break;
    }
  }
  if (vertices < 0) throw FileError(path.string(), "has no vertex element");
  if (format != "ascii" && format != "binary_little_endian")
    throw FileError(path.string(),
                    "has PLY format '" + format + "' (ascii or binary_little_endian)");
  l.stride = offset;
  l.values = static_cast<int>(l.fields.size());
  require_xyz(l, path);
  const bool binary = format != "ascii";
  const std::uintmax_t each = binary ? static_cast<std::uintmax_t>(l.stride) : 2 * l.fields.size();
  check_count(vertices, bytes_after_header(in, file_size) + 1, each, "vertex count", path);
  return read_body(in, l, vertices, binary, path);
}

}  // namespace

PointCloud read_cloud(const fs::path& path) {
  if (!fs::exists(path)) throw FileError(path.string(), "does not exist");
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".pcd") return read_pcd(path);
  if (ext == ".ply") return read_ply(path);
  throw FileError(path.string(), "is not a point cloud (.pcd or .ply expected)");
}

void write_ply(const fs::path& path, const PointCloud& cloud) {
  io::write_stream_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\nelement vertex " << cloud.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n"
           "property float vx\nproperty float vy\nproperty float vz\nend_header\n";
    for (const auto& p : cloud) {
      const Eigen::Vector3d v =
          p.has_velocity ? p.velocity : Eigen::Vector3d::Constant(std::nan(""));
      out << p.position.x() << ' ' << p.position.y() << ' ' << p.position.z() << ' ' << v.x() << ' '
          << v.y() << ' ' << v.z() << '\n';
    }
  });
}

void VelocityMergeOptions::check() const {
  require(radius > 0, "merge.radius", "must be positive");
  require(sigma_z > 0, "merge.sigma_z", "must be positive");
  require(rho > 0, "merge.rho", "must be positive");
}

void merge_velocities(PointCloud& dense, const PointCloud& sparse, const VelocityMergeOptions& o) {
  o.check();
  // A voxel hash of the sparse points; the ellipsoid fits in the 3x3x3 cells
  // around a point when the cell is as large as its longest half-axis.
  const double half_z = o.radius / std::sqrt(o.sigma_z);
  const double cell = std::max(o.radius, half_z);
  std::unordered_map<VoxelKey, std::vector<const Point6*>, VoxelKeyHash> grid;
  for (const auto& s : sparse)
    if (s.has_velocity) grid[voxel_key(s.position, cell)].push_back(&s);
  const double r2 = o.radius * o.radius;
  for (auto& c : dense) {
    const auto k = voxel_key(c.position, cell);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int j = 0;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (const Point6* s : it->second) {
            const Eigen::Vector3d d = s->position - c.position;
            // delta_S^2 = (dx^2 + dy^2 + Sigma_z dz^2) / radius^2 < 1
            if (d.x() * d.x() + d.y() * d.y() + o.sigma_z * d.z() * d.z() < r2) {
              sum += s->velocity;
              ++j;
            }
          }
        }
    if (j > 0) {
      c.velocity = o.rho * sum / j;  // Eq. 4.4
      c.has_velocity = true;
    }
  }
}

GroundPlane GroundPlane::from_pose(double height, double pitch_deg, double roll_deg) {
  const double p = pitch_deg * M_PI / 180.0, r = roll_deg * M_PI / 180.0;
  // Camera axes (OpenCV: x right, y down, z forward) in world coordinates
  // (z up, y the horizontal viewing direction).
  const Eigen::Vector3d x0(1, 0, 0), z(0, std::cos(p), -std::sin(p));
  const Eigen::Vector3d y0 = z.cross(x0);
  const Eigen::Vector3d x = std::cos(r) * x0 + std::sin(r) * y0;
  const Eigen::Vector3d y = z.cross(x);
  GroundPlane g;
  g.rotation.col(0) = x;
  g.rotation.col(1) = y;
  g.rotation.col(2) = z;
  g.translation = {0, 0, height};
  return g;
}

GroundPlane GroundPlane::from_plane(const Eigen::Vector3d& normal, double d) {
  const double len = normal.norm();
  if (!(len > 0)) throw OptionError("ground.normal", "must not be zero");
  Eigen::Vector3d n = normal / len;
  d /= len;
  if (d < 0) {  // turn the normal towards the camera (the origin)
    n = -n;
    d = -d;
  }
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - n.x() * n;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitZ() - n.z() * n;
  x.normalize();
  const Eigen::Vector3d y = n.cross(x);
  GroundPlane g;
  g.rotation.row(0) = x.transpose();
  g.rotation.row(1) = y.transpose();
  g.rotation.row(2) = n.transpose();
  g.translation = {0, 0, d};
  return g;
}

void RansacOptions::check() const {
  require(iterations >= 1, "ransac.iterations", "must be >= 1");
  require(tolerance > 0, "ransac.tolerance", "must be positive");
  require(tolerance_per_m >= 0, "ransac.tolerance_per_m", "must be >= 0");
  require(max_tilt_deg > 0 && max_tilt_deg <= 90, "ransac.max_tilt_deg", "must be in (0, 90]");
  require(up_weight >= 0, "ransac.up_weight", "must be >= 0");
  require(min_distance >= 0, "ransac.min_distance", "must be >= 0");
  require(up_hint.norm() > 0, "ransac.up_hint", "must not be zero");
}

GroundPlane estimate_ground(const PointCloud& cloud, const RansacOptions& o, double* share) {
  o.check();
  if (cloud.size() < 3) throw Error("ground plane: fewer than 3 points");
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, cloud.size() - 1);
  const Eigen::Vector3d up = o.up_hint.normalized();
  const double cos_tilt = o.max_tilt_deg >= 90 ? -1.0 : std::cos(o.max_tilt_deg * M_PI / 180.0);
  const auto inlier = [&](const Eigen::Vector3d& n, double d, const Eigen::Vector3d& p) {
    return std::abs(n.dot(p) + d) < o.tolerance + o.tolerance_per_m * std::abs(p.z());
  };
  double best_score = 0;
  long best_count = 0;
  Eigen::Vector3d best_n = up;
  double best_d = 0;
  for (int it = 0; it < o.iterations; ++it) {
    const auto& a = cloud[pick(rng)].position;
    const auto& b = cloud[pick(rng)].position;
    const auto& c = cloud[pick(rng)].position;
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    double d = -n.dot(a);
    if (d < 0) {  // towards the camera (the origin)
      n = -n;
      d = -d;
    }
    if (n.dot(up) < cos_tilt && -n.dot(up) < cos_tilt) continue;
    if (d < o.min_distance) continue;
    long count = 0;
    for (const auto& p : cloud) count += inlier(n, d, p.position);
    const double score = count * (1.0 + o.up_weight * std::max(0.0, n.dot(up)));
    if (score > best_score) {
      best_score = score;
      best_count = count;
      best_n = n;
      best_d = d;
    }
  }
  if (best_count < std::max<long>(3, static_cast<long>(0.03 * cloud.size())))
    throw Error("ground plane: no plane holds 3 % of the " + std::to_string(cloud.size()) +
                " points (give [ground] in the configuration)");
  // Least-squares refinement on the inliers: the normal is the direction of least spread.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> in;
  for (const auto& p : cloud)
    if (inlier(best_n, best_d, p.position)) in.push_back(p.position);
  for (const auto& p : in) mean += p;
  mean /= static_cast<double>(in.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : in) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.dot(best_n) < 0) n = -n;
  if (share) *share = static_cast<double>(in.size()) / static_cast<double>(cloud.size());
  return GroundPlane::from_plane(n, -n.dot(mean));
}

CameraMount camera_mount(const GroundPlane& g) {
  CameraMount m;
  m.height = g.translation.z();
  const Eigen::Vector3d z = g.rotation.col(2), x = g.rotation.col(0);
  m.pitch_deg = std::asin(std::clamp(-z.z(), -1.0, 1.0)) * 180.0 / M_PI;
  // from_pose: the x axis' height is -sin(roll) cos(pitch); undefined looking straight down.
  const double cp = std::cos(m.pitch_deg * M_PI / 180.0);
  m.roll_deg = cp > 1e-6 ? std::asin(std::clamp(-x.z() / cp, -1.0, 1.0)) * 180.0 / M_PI : 0.0;
  return m;
}

PointCloud to_world(const PointCloud& cloud, const GroundPlane& g, double lo, double hi) {
  PointCloud out;
  out.reserve(cloud.size());
  for (const auto& p : cloud) {
    Point6 w;
    w.position = g.to_world(p.position);
    if (w.position.z() < lo || w.position.z() > hi) continue;
    w.velocity = g.rotation * p.velocity;
    w.has_velocity = p.has_velocity;
    out.push_back(w);
  }
  return out;
}

}  // namespace vitruvian::depth
