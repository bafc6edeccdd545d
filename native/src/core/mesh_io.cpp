#include "shape_manifold/mesh_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace shape_manifold {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

std::string extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::string number_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string line_text(int line_number) { return "line " + std::to_string(line_number); }

// Refuses a polygon that cannot span an area; `where` names its line or element.
void check_polygon_size(const std::string& path, const std::string& where, long size) {
  if (size < 3) fail(path, where + ": a face needs at least 3 corners, got " + std::to_string(size));
}

// Refuses a 0-based corner index outside the vertices the file holds.
void check_corner(const std::string& path, const std::string& where, long index, long vertex_count) {
  if (index < 0 || index >= vertex_count) {
    fail(path, where + ": face uses vertex " + std::to_string(index) + ", outside [0, " +
                   std::to_string(vertex_count) + ")");
  }
}

Points to_points(const std::vector<double>& xyz) {
  return Eigen::Map<const Points>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
}

// The 1-based (or, negative, relative) vertex number of an OBJ corner such as "3", "-1", "3/1" or "3//2".
long obj_vertex_number(const std::string& path, int line_number, const std::string& corner) {
  const std::string number = corner.substr(0, corner.find('/'));
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != number.size() || std::labs(value) > std::numeric_limits<int>::max()) {
    fail(path, line_text(line_number) + ": bad face corner '" + corner + "'");
  }
  if (value == 0) {
    fail(path, line_text(line_number) + ": face corner '" + corner +
                   "' uses vertex 0, which OBJ does not have (indices start at 1; negative ones count back from "
                   "the last vertex read)");
  }
  return value;
}

// Reads the corners of an OBJ face line; positive numbers may refer to vertices later in the file.
void read_obj_face(const std::string& path, int line_number, std::istringstream& fields, long vertices_so_far,
                   PolygonMesh& mesh, std::vector<int>& corner_lines) {
  long size = 0;
  std::string corner;
  while (fields >> corner) {
    const long number = obj_vertex_number(path, line_number, corner);
    const long index = number > 0 ? number - 1 : vertices_so_far + number;
    if (index < 0) {
      fail(path, line_text(line_number) + ": face corner '" + corner + "' counts back past the first vertex (" +
                     std::to_string(vertices_so_far) + " read so far)");
    }
    mesh.corner_vertices.push_back(static_cast<int>(index));
    corner_lines.push_back(line_number);
    ++size;
  }
  check_polygon_size(path, line_text(line_number), size);
  mesh.polygon_sizes.push_back(static_cast<int>(size));
}

PolygonMesh read_obj(const std::string& path, std::istream& in) {
  PolygonMesh mesh;
  std::vector<double> xyz;
  std::vector<int> corner_lines;  // the line of each corner, to name it if it is out of range
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);  // a comment to the line's end
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      double x, y, z;
      if (!(fields >> x >> y >> z)) {
        fail(path, line_text(line_number) + ": a vertex needs 3 finite numbers within the range of doubles");
      }
      xyz.insert(xyz.end(), {x, y, z});
    } else if (tag == "f") {
      read_obj_face(path, line_number, fields, static_cast<long>(xyz.size() / 3), mesh, corner_lines);
    }
  }
  mesh.positions = to_points(xyz);
  for (std::size_t c = 0; c < corner_lines.size(); ++c) {
    check_corner(path, line_text(corner_lines[c]), mesh.corner_vertices[c], mesh.positions.rows());
  }
  return mesh;
}

// Next non-empty, non-comment token stream line of an OFF or ASCII PLY body.
bool content_line(std::istream& in, std::string& line) {
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
  }
  return false;
}

void read_off_face(const std::string& path, std::istream& in, long f, long vertex_count, PolygonMesh& mesh) {
  const std::string where = "face " + std::to_string(f);
  std::string line;
  if (!content_line(in, line)) fail(path, where + " is missing");
  std::istringstream fields(line);
  long size = 0;
  if (!(fields >> size)) fail(path, where + " is malformed");
  check_polygon_size(path, where, size);
  for (long k = 0; k < size; ++k) {
    long index;
    if (!(fields >> index)) fail(path, where + " is malformed");
    check_corner(path, where, index, vertex_count);
    mesh.corner_vertices.push_back(static_cast<int>(index));
  }
  mesh.polygon_sizes.push_back(static_cast<int>(size));
}

// Reads the OFF header keyword off `header`: OFF, or a variant whose vertex lines carry more after the
// three coordinates (ST texture coordinates, C a colour, N a normal, in that order: COFF, NOFF, STCNOFF,
// ...), which the reader skips. Points of other than 3 dimensions (4OFF, nOFF) and binary OFF are refused.
void read_off_keyword(const std::string& path, std::istringstream& header) {
  std::string keyword;
  header >> keyword;
  const auto at = keyword.size() >= 3 ? keyword.size() - 3 : std::string::npos;
  if (at == std::string::npos || keyword.compare(at, 3, "OFF") != 0) fail(path, "not an OFF file (no OFF header)");
  const std::string prefix = keyword.substr(0, at);
  static const std::array<const char*, 8> kVariants = {"", "C", "N", "CN", "ST", "STC", "STN", "STCN"};
  if (std::find(kVariants.begin(), kVariants.end(), prefix) == kVariants.end()) {
    fail(path, "'" + keyword + "' files are not supported: only OFF, COFF, NOFF, CNOFF, STOFF, STCOFF, STNOFF and "
               "STCNOFF (3D points, the letters in that order)");
  }
  const auto start = header.tellg();
  std::string next;
  if (header >> next && next == "BINARY") fail(path, "binary OFF is not supported: save it as ASCII OFF, OBJ or PLY");
  header.clear();
  header.seekg(start);
}

PolygonMesh read_off(const std::string& path, std::istream& in) {
  std::string line;
  if (!content_line(in, line)) fail(path, "not an OFF file (no OFF header)");
  std::istringstream header(line);
  read_off_keyword(path, header);
  long vertices = -1, faces = -1;
  if (!(header >> vertices)) {
    if (!content_line(in, line)) fail(path, "missing vertex and face counts");
    header = std::istringstream(line);
    header >> vertices;
  }
  header >> faces;
  if (vertices < 0 || faces < 0 || vertices > std::numeric_limits<int>::max()) fail(path, "bad vertex and face counts");
  PolygonMesh mesh;
  std::vector<double> xyz;
  for (long v = 0; v < vertices; ++v) {
    double x, y, z;
    if (!content_line(in, line) || !(std::istringstream(line) >> x >> y >> z)) fail(path, "vertex " + std::to_string(v) + " is malformed");
    xyz.insert(xyz.end(), {x, y, z});
  }
  for (long f = 0; f < faces; ++f) read_off_face(path, in, f, vertices, mesh);
  mesh.positions = to_points(xyz);
  return mesh;
}

struct PlyProperty {
  std::string name, type, count_type;  // count_type set for lists
  bool is_list() const { return !count_type.empty(); }
};

struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
};

int type_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

PlyProperty read_ply_property(const std::string& path, int line_number, std::istringstream& fields) {
  PlyProperty p;
  fields >> p.type;
  if (p.type == "list") fields >> p.count_type >> p.type;
  fields >> p.name;
  if (!fields || (p.is_list() && type_size(p.count_type) == 0) || type_size(p.type) == 0) {
    fail(path, "header " + line_text(line_number) + ": bad or unsupported property");
  }
  return p;
}

PlyHeader read_ply_header(const std::string& path, std::istream& in) {
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) fail(path, "not a PLY file");
  PlyHeader header;
  for (int line_number = 2; std::getline(in, line); ++line_number) {
    std::istringstream fields(line);
    std::string word;
    fields >> word;
    if (word == "format") {
      fields >> header.format;
    } else if (word == "element") {
      PlyElement e;
      if (!(fields >> e.name >> e.count) || e.count < 0) fail(path, "header " + line_text(line_number) + ": bad element");
      header.elements.push_back(e);
    } else if (word == "property") {
      if (header.elements.empty()) fail(path, "header " + line_text(line_number) + ": a property before any element");
      header.elements.back().properties.push_back(read_ply_property(path, line_number, fields));
    } else if (word == "end_header") {
      return header;
    }
  }
  fail(path, "the PLY header has no end_header line");
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Reads the values of a PLY body one at a time, ASCII or binary in either byte order; every failure to
// read a value (a truncated file, a malformed line) is an error naming the element.
class PlyValues {
 public:
  PlyValues(const std::string& path, std::istream& in, const std::string& format) : path_(path), in_(in) {
    if (format == "binary_little_endian" || format == "binary_big_endian") {
      binary_ = true;
      swap_ = (format == "binary_little_endian") != host_is_little_endian();
    } else if (format != "ascii") {
      fail(path, "PLY format '" + format + "' is not supported (ascii, binary_little_endian, binary_big_endian)");
    }
  }

  // Starts element `index` of `name`: the next line of an ASCII body.
  void start(const std::string& name, long index) {
    where_ = name + " " + std::to_string(index);
    if (binary_) return;
    std::string line;
    if (!content_line(in_, line)) fail(path_, where_ + " is missing");
    line_ = std::istringstream(line);
  }

  double next(const std::string& type) {
    double value = 0;
    if (binary_) value = next_binary(type);
    else line_ >> value;
    if (binary_ ? !in_ : !line_) fail(path_, where_ + " is malformed or cut short");
    return value;
  }

  // The length of a list: a whole number, >= 0.
  long next_count(const std::string& type) {
    const double count = next(type);
    if (!(count >= 0 && count == std::floor(count) && count <= std::numeric_limits<int>::max())) {
      fail(path_, where_ + ": bad list length " + number_text(count));
    }
    return static_cast<long>(count);
  }

  [[noreturn]] void fail_here(const std::string& what) const { fail(path_, where_ + ": " + what); }

 private:
  double next_binary(const std::string& type) {
    unsigned char bytes[8] = {};
    const int size = type_size(type);
    in_.read(reinterpret_cast<char*>(bytes), size);
    if (swap_) std::reverse(bytes, bytes + size);
    auto as = [&](auto value) { std::memcpy(&value, bytes, sizeof(value)); return static_cast<double>(value); };
    if (type == "char" || type == "int8") return as(std::int8_t{});
    if (type == "uchar" || type == "uint8") return as(std::uint8_t{});
    if (type == "short" || type == "int16") return as(std::int16_t{});
    if (type == "ushort" || type == "uint16") return as(std::uint16_t{});
    if (type == "int" || type == "int32") return as(std::int32_t{});
    if (type == "uint" || type == "uint32") return as(std::uint32_t{});
    if (type == "float" || type == "float32") return as(float{});
    return as(double{});
  }

  const std::string& path_;
  std::istream& in_;
  bool binary_ = false;
  bool swap_ = false;
  std::istringstream line_;
  std::string where_;
};

// Position of the property named `name` among `element`'s, or -1.
int property_position(const PlyElement& element, const std::string& name) {
  for (std::size_t k = 0; k < element.properties.size(); ++k) {
    if (element.properties[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

// Positions of the x, y and z properties of the vertex element; each must be present and a single value.
std::array<int, 3> xyz_positions(const std::string& path, const PlyElement& vertex) {
  std::array<int, 3> positions{};
  for (int c = 0; c < 3; ++c) {
    const std::string name(1, static_cast<char>('x' + c));
    positions[c] = property_position(vertex, name);
    if (positions[c] < 0 || vertex.properties[positions[c]].is_list()) {
      fail(path, "the PLY vertex element has no '" + name + "' property (x, y and z are needed)");
    }
  }
  return positions;
}

// Position of the face element's vertex index list (vertex_indices, or vertex_index as some writers say).
int vertex_list_position(const std::string& path, const PlyElement& face) {
  for (const char* name : {"vertex_indices", "vertex_index"}) {
    const int k = property_position(face, name);
    if (k >= 0 && face.properties[k].is_list()) return k;
  }
  fail(path, "the PLY face element has no 'vertex_indices' (or 'vertex_index') list property");
}

void read_ply_vertex(PlyValues& values, const PlyElement& element, const std::array<int, 3>& xyz,
                     std::vector<double>& out) {
  double point[3] = {0, 0, 0};
  for (std::size_t k = 0; k < element.properties.size(); ++k) {
    const PlyProperty& p = element.properties[k];
    const long length = p.is_list() ? values.next_count(p.count_type) : 1;
    for (long i = 0; i < length; ++i) {
      const double value = values.next(p.type);
      for (int c = 0; c < 3; ++c) if (xyz[c] == static_cast<int>(k)) point[c] = value;
    }
  }
  if (!std::isfinite(point[0]) || !std::isfinite(point[1]) || !std::isfinite(point[2])) {
    values.fail_here("a NaN or infinite coordinate");
  }
  out.insert(out.end(), point, point + 3);
}

void read_ply_face(PlyValues& values, const PlyElement& element, int vertex_list, long vertex_count,
                   PolygonMesh& mesh) {
  for (std::size_t k = 0; k < element.properties.size(); ++k) {
    const PlyProperty& p = element.properties[k];
    const bool corners = static_cast<int>(k) == vertex_list;
    const long length = p.is_list() ? values.next_count(p.count_type) : 1;
    if (corners && length < 3) values.fail_here("a face needs at least 3 corners, got " + std::to_string(length));
    for (long i = 0; i < length; ++i) {
      const double index = values.next(p.type);
      if (!corners) continue;
      if (!(index >= 0 && index < vertex_count && index == std::floor(index))) {
        values.fail_here("face uses vertex " + number_text(index) + ", outside [0, " +
                         std::to_string(vertex_count) + ")");
      }
      mesh.corner_vertices.push_back(static_cast<int>(index));
    }
    if (corners) mesh.polygon_sizes.push_back(static_cast<int>(length));
  }
}

// Reads an element the mesh does not use (edges, materials, ...), to reach the next.
void skip_ply_element(PlyValues& values, const PlyElement& element) {
  for (const PlyProperty& p : element.properties) {
    const long length = p.is_list() ? values.next_count(p.count_type) : 1;
    for (long i = 0; i < length; ++i) values.next(p.type);
  }
}

long element_count(const PlyHeader& header, const std::string& name) {
  for (const PlyElement& element : header.elements) if (element.name == name) return element.count;
  return 0;
}

PolygonMesh read_ply(const std::string& path, std::istream& in) {
  const PlyHeader header = read_ply_header(path, in);
  PlyValues values(path, in, header.format);
  const long vertex_count = element_count(header, "vertex");
  if (vertex_count > std::numeric_limits<int>::max()) fail(path, "too many vertices");
  PolygonMesh mesh;
  std::vector<double> xyz;
  for (const PlyElement& element : header.elements) {
    const bool vertex = element.name == "vertex", face = element.name == "face";
    const std::array<int, 3> coordinates = vertex ? xyz_positions(path, element) : std::array<int, 3>{-1, -1, -1};
    const int vertex_list = face ? vertex_list_position(path, element) : -1;
    for (long i = 0; i < element.count; ++i) {
      values.start(element.name, i);
      if (vertex) read_ply_vertex(values, element, coordinates, xyz);
      else if (face) read_ply_face(values, element, vertex_list, vertex_count, mesh);
      else skip_ply_element(values, element);
    }
  }
  mesh.positions = to_points(xyz);
  return mesh;
}

// A UTF-8 byte order mark, which some editors write at the start of a text file, is no part of the mesh.
void skip_byte_order_mark(std::istream& in) {
  char mark[3] = {};
  if (!(in.read(mark, 3) && mark[0] == '\xEF' && mark[1] == '\xBB' && mark[2] == '\xBF')) {
    in.clear();
    in.seekg(0);
  }
}

}  // namespace

PolygonMesh read_mesh(const std::string& path) {
  const std::string ext = extension(path);
  if (ext != "obj" && ext != "off" && ext != "ply") fail(path, "unknown mesh format '." + ext + "' (use .obj, .off or .ply)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  skip_byte_order_mark(in);
  PolygonMesh mesh = ext == "obj" ? read_obj(path, in) : ext == "off" ? read_off(path, in) : read_ply(path, in);
  if (mesh.positions.rows() == 0) fail(path, "holds no vertices");
  return mesh;
}

void write_obj(const std::string& path, const Eigen::Ref<const Points>& positions,
               const std::vector<int>& corner_vertices, const std::vector<int>& polygon_sizes) {
  // Validates sizes and indices the same way a mesh is built (throws std::invalid_argument).
  MeshTopology::from_polygons(static_cast<int>(positions.rows()), corner_vertices, polygon_sizes);
  if (!positions.allFinite()) {
    throw std::invalid_argument(path + ": positions hold a NaN or infinite coordinate, which OBJ cannot hold faithfully");
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the file");
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (Eigen::Index v = 0; v < positions.rows(); ++v) {
    out << "v " << positions(v, 0) << ' ' << positions(v, 1) << ' ' << positions(v, 2) << '\n';
  }
  std::size_t offset = 0;
  for (int size : polygon_sizes) {
    out << 'f';
    for (int k = 0; k < size; ++k) out << ' ' << corner_vertices[offset + k] + 1;
    out << '\n';
    offset += static_cast<std::size_t>(size);
  }
  out.close();  // buffered data reaches the file (or fails, a full disk for one) only here
  if (!out) throw std::runtime_error(path + ": writing failed");
}

}  // namespace shape_manifold
