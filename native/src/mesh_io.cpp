#include "shape_manifold/mesh_io.h"

#include <algorithm>
#include <cctype>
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

void check_indices(const std::string& path, PolygonMesh& mesh) {
  const auto V = static_cast<int>(mesh.positions.rows());
  for (int v : mesh.corner_vertices) {
    if (v < 0 || v >= V) fail(path, "face uses vertex " + std::to_string(v) + " of " + std::to_string(V));
  }
}

Points to_points(const std::vector<double>& xyz) {
  return Eigen::Map<const Points>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
}

PolygonMesh read_obj(const std::string& path, std::istream& in) {
  PolygonMesh mesh;
  std::vector<double> xyz;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      double x, y, z;
      if (!(fields >> x >> y >> z)) fail(path, "line " + std::to_string(line_number) + ": a vertex needs 3 numbers");
      xyz.insert(xyz.end(), {x, y, z});
    } else if (tag == "f") {
      int size = 0;
      std::string corner;
      while (fields >> corner) {
        long index = 0;
        try {
          index = std::stol(corner.substr(0, corner.find('/')));
        } catch (const std::exception&) {
          fail(path, "line " + std::to_string(line_number) + ": bad face corner '" + corner + "'");
        }
        const long count = static_cast<long>(xyz.size() / 3);
        mesh.corner_vertices.push_back(static_cast<int>(index > 0 ? index - 1 : count + index));
        ++size;
      }
      mesh.polygon_sizes.push_back(size);
    }
  }
  mesh.positions = to_points(xyz);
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

PolygonMesh read_off(const std::string& path, std::istream& in) {
  std::string line;
  if (!content_line(in, line) || line.rfind("OFF", 0) != 0) fail(path, "not an OFF file (no OFF header)");
  std::istringstream header(line.substr(3));
  long vertices = -1, faces = -1;
  if (!(header >> vertices)) {
    if (!content_line(in, line)) fail(path, "missing vertex and face counts");
    header = std::istringstream(line);
    header >> vertices;
  }
  header >> faces;
  if (vertices < 0 || faces < 0) fail(path, "bad vertex and face counts");
  PolygonMesh mesh;
  std::vector<double> xyz;
  for (long v = 0; v < vertices; ++v) {
    double x, y, z;
    if (!content_line(in, line) || !(std::istringstream(line) >> x >> y >> z)) fail(path, "vertex " + std::to_string(v) + " is malformed");
    xyz.insert(xyz.end(), {x, y, z});
  }
  for (long f = 0; f < faces; ++f) {
    if (!content_line(in, line)) fail(path, "face " + std::to_string(f) + " is missing");
    std::istringstream fields(line);
    int size = 0;
    fields >> size;
    for (int k = 0; k < size; ++k) {
      int index;
      if (!(fields >> index)) fail(path, "face " + std::to_string(f) + " is malformed");
      mesh.corner_vertices.push_back(index);
    }
    mesh.polygon_sizes.push_back(size);
  }
  mesh.positions = to_points(xyz);
  return mesh;
}

struct PlyProperty {
  std::string name, type, count_type;  // count_type set for lists
};

int type_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

double read_binary(std::istream& in, const std::string& type) {
  unsigned char bytes[8] = {};
  in.read(reinterpret_cast<char*>(bytes), type_size(type));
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

PolygonMesh read_ply(const std::string& path, std::istream& in) {
  std::string line, format;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) fail(path, "not a PLY file");
  struct Element { std::string name; long count; std::vector<PlyProperty> properties; };
  std::vector<Element> elements;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string word;
    fields >> word;
    if (word == "format") fields >> format;
    else if (word == "element") { Element e; fields >> e.name >> e.count; elements.push_back(e); }
    else if (word == "property" && !elements.empty()) {
      PlyProperty p;
      fields >> p.type;
      if (p.type == "list") fields >> p.count_type >> p.type;
      fields >> p.name;
      elements.back().properties.push_back(p);
    } else if (word == "end_header") break;
  }
  const bool binary = format == "binary_little_endian";
  if (!binary && format != "ascii") fail(path, "PLY format '" + format + "' is not supported (ascii, binary_little_endian)");
  PolygonMesh mesh;
  std::vector<double> xyz;
  for (const Element& element : elements) {
    for (long i = 0; i < element.count; ++i) {
      std::istringstream ascii;
      if (!binary) {
        if (!content_line(in, line)) fail(path, element.name + " " + std::to_string(i) + " is missing");
        ascii = std::istringstream(line);
      }
      auto next = [&](const std::string& type) {
        double value = 0;
        if (binary) value = read_binary(in, type);
        else ascii >> value;
        if (!in || (!binary && !ascii)) fail(path, element.name + " " + std::to_string(i) + " is malformed");
        return value;
      };
      double point[3] = {0, 0, 0};
      for (const PlyProperty& p : element.properties) {
        if (!p.count_type.empty()) {
          const int size = static_cast<int>(next(p.count_type));
          for (int k = 0; k < size; ++k) {
            const double index = next(p.type);
            if (element.name == "face") mesh.corner_vertices.push_back(static_cast<int>(index));
          }
          if (element.name == "face") mesh.polygon_sizes.push_back(size);
        } else {
          const double value = next(p.type);
          if (element.name == "vertex" && (p.name == "x" || p.name == "y" || p.name == "z")) point[p.name[0] - 'x'] = value;
        }
      }
      if (element.name == "vertex") xyz.insert(xyz.end(), point, point + 3);
    }
  }
  mesh.positions = to_points(xyz);
  return mesh;
}

}  // namespace

PolygonMesh read_mesh(const std::string& path) {
  const std::string ext = extension(path);
  if (ext != "obj" && ext != "off" && ext != "ply") fail(path, "unknown mesh format '." + ext + "' (use .obj, .off or .ply)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  PolygonMesh mesh = ext == "obj" ? read_obj(path, in) : ext == "off" ? read_off(path, in) : read_ply(path, in);
  if (mesh.positions.rows() == 0) fail(path, "holds no vertices");
  check_indices(path, mesh);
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
