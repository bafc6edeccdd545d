#include "shape_manifold/mesh_io.h"

#include "expect_invalid.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace shape_manifold::test {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test for the files it writes, removed afterwards.
class TempFolder {
 public:
  TempFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    path_ = fs::temp_directory_path() / ("shape_manifold_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempFolder() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(file(name), std::ios::binary) << content;
    return file(name);
  }

 private:
  fs::path path_;
};

// The small mixed polygon mesh the hand-written files below describe: a triangle, a quad, a pentagon.
TestMesh mixed_polygons() {
  TestMesh mesh;
  mesh.positions.resize(7, 3);
  mesh.positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0.5, 2.5, 1, 0.25, -1, 0.5, 1.125;
  mesh.corners = {0, 1, 2, /* quad */ 0, 2, 3, 6, /* pentagon */ 1, 4, 5, 2, 3};
  mesh.sizes = {3, 4, 5};
  return mesh;
}

void expect_same_mesh(const PolygonMesh& read, const TestMesh& expected) {
  ASSERT_EQ(read.positions.rows(), expected.positions.rows());
  EXPECT_EQ((read.positions - expected.positions).cwiseAbs().maxCoeff(), 0.0) << "positions must round trip exactly";
  EXPECT_EQ(read.corner_vertices, expected.corners);
  EXPECT_EQ(read.polygon_sizes, expected.sizes);
}

std::string vertex_lines(const Points& positions, const std::string& prefix) {
  std::ostringstream out;
  out.precision(17);
  for (Eigen::Index v = 0; v < positions.rows(); ++v) {
    out << prefix << positions(v, 0) << ' ' << positions(v, 1) << ' ' << positions(v, 2) << '\n';
  }
  return out.str();
}

std::string face_lines(const TestMesh& mesh, bool with_size, int base) {
  std::ostringstream out;
  std::size_t offset = 0;
  for (int size : mesh.sizes) {
    out << (with_size ? std::to_string(size) : std::string("f"));
    for (int k = 0; k < size; ++k) out << ' ' << mesh.corners[offset + k] + base;
    out << '\n';
    offset += size;
  }
  return out.str();
}

class ObjRoundTripTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(ObjRoundTripTest, WriteObjThenReadMeshGivesTheSameMesh) {
  const TempFolder folder;
  const TestMesh& mesh = GetParam().mesh;
  const std::string path = folder.file("round_trip.obj");
  write_obj(path, mesh.positions, mesh.corners, mesh.sizes);
  expect_same_mesh(read_mesh(path), mesh);
}

INSTANTIATE_TEST_SUITE_P(Families, ObjRoundTripTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(MeshIo, ReadsObjCornerFormsNegativeIndicesAndUpperCaseExtension) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  const std::string obj = "# written by the test\no mixed\n" + vertex_lines(mesh.positions, "v ") +
                          "vt 0 0\nvn 0 0 1\ns off\n"
                          "f 1/1/1 2/1/1 3/1/1\n"  // vertex/texture/normal
                          "f 1//1 3//1 4//1 7//1\n"  // vertex//normal
                          "f -6 -3 -2 -5 -4\n";      // relative to the 7 vertices read so far
  expect_same_mesh(read_mesh(folder.write("mixed.OBJ", obj)), mesh);
}

TEST(MeshIo, ReadsTextFilesAfterAUtf8ByteOrderMarkAndObjCommentsAtLineEnds) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  const std::string bom = "\xEF\xBB\xBF";
  const std::string obj = vertex_lines(mesh.positions, "v ") + "f 1 2 3 # a triangle\nf 1 3 4 7\nf 2 5 6 3 4 # five\n";
  const PolygonMesh plain = read_mesh(folder.write("plain.obj", obj));
  EXPECT_EQ(plain.corner_vertices.size(), 12u);
  const PolygonMesh marked = read_mesh(folder.write("marked.obj", bom + obj));
  EXPECT_EQ(marked.positions, plain.positions);
  EXPECT_EQ(marked.corner_vertices, plain.corner_vertices);
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(read_mesh(folder.write("marked.off", bom + off)).positions.rows(), 3);
}

TEST(MeshIo, ReadsAsciiOffWithCommentsAndCountsOnEitherLine) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  const std::string body = vertex_lines(mesh.positions, "") + "# faces follow\n\n" + face_lines(mesh, true, 0);
  expect_same_mesh(read_mesh(folder.write("same_line.off", "OFF 7 3 0\n" + body)), mesh);
  expect_same_mesh(read_mesh(folder.write("next_line.off", "OFF\n# counts\n7 3 0\n" + body)), mesh);
}

// Each line of `lines` with `extra` appended (the colours, normals or texture coordinates of OFF variants).
std::string with_extra(const std::string& lines, const std::string& extra) {
  std::istringstream in(lines);
  std::string out, line;
  while (std::getline(in, line)) out += line + extra + "\n";
  return out;
}

TEST(MeshIo, ReadsOffVariantsWithColoursNormalsAndTextureCoordinatesAsOff) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  const std::string vertices = vertex_lines(mesh.positions, ""), faces = face_lines(mesh, true, 0);
  for (const auto& [keyword, extra] : std::vector<std::pair<std::string, std::string>>{
           {"COFF", " 0.5 0.25 1 1"}, {"NOFF", " 0 0 1"}, {"CNOFF", " 0 0 1 255 0 0 255"}, {"STOFF", " 0.5 0.5"},
           {"STCNOFF", " 0.5 0.5 0.1 0.2 0.3 1 0 0 1"}}) {
    const std::string text = keyword + "\n7 3 0\n" + with_extra(vertices, extra) + with_extra(faces, " 200 10 10");
    expect_same_mesh(read_mesh(folder.write(keyword + ".off", text)), mesh);
  }
}

std::string ply_header(const std::string& format, const TestMesh& mesh) {
  return "ply\nformat " + format + " 1.0\ncomment written by the test\nelement vertex " +
         std::to_string(mesh.vertex_count()) +
         "\nproperty double x\nproperty double y\nproperty double z\nproperty float nx\nproperty uchar red\n"
         "element face " + std::to_string(mesh.sizes.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST(MeshIo, ReadsAsciiPlySkippingOtherProperties) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  std::string vertices = vertex_lines(mesh.positions, "");
  std::string body;
  std::istringstream lines(vertices);
  for (std::string line; std::getline(lines, line);) body += line + " 0.5 200\n";  // nx and red
  body += face_lines(mesh, true, 0);
  expect_same_mesh(read_mesh(folder.write("mixed.ply", ply_header("ascii", mesh) + body)), mesh);
}

template <typename T>
void append_binary(std::string& out, T value, bool big_endian) {
  std::string bytes(reinterpret_cast<const char*>(&value), sizeof(value));
  if (big_endian) std::reverse(bytes.begin(), bytes.end());  // the test machines are little-endian
  out += bytes;
}

// The mixed polygons as a binary PLY file in either byte order, with the header ply_header() writes.
std::string binary_ply(const TestMesh& mesh, bool big_endian) {
  std::string content = ply_header(big_endian ? "binary_big_endian" : "binary_little_endian", mesh);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    for (int c = 0; c < 3; ++c) append_binary(content, mesh.positions(v, c), big_endian);
    append_binary(content, 0.5f, big_endian);
    append_binary(content, std::uint8_t{200}, big_endian);
  }
  std::size_t offset = 0;
  for (int size : mesh.sizes) {
    append_binary(content, static_cast<std::uint8_t>(size), big_endian);
    for (int k = 0; k < size; ++k) append_binary(content, static_cast<std::int32_t>(mesh.corners[offset + k]), big_endian);
    offset += size;
  }
  return content;
}

TEST(MeshIo, ReadsBinaryPlyInBothByteOrders) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  expect_same_mesh(read_mesh(folder.write("little.ply", binary_ply(mesh, false))), mesh);
  expect_same_mesh(read_mesh(folder.write("big.ply", binary_ply(mesh, true))), mesh);
}

TEST(MeshIo, RefusesBinaryPlyWithNanPositionInBothByteOrders) {
  const TempFolder folder;
  TestMesh mesh = mixed_polygons();
  mesh.positions(4, 1) = std::numeric_limits<double>::quiet_NaN();
  for (bool big_endian : {false, true}) {
    const std::string path = folder.write("nan.ply", binary_ply(mesh, big_endian));
    expect_invalid([&] { read_mesh(path); }, {"nan.ply", "vertex 4", "NaN or infinite"});
  }
}

TEST(MeshIo, RefusesEveryTruncationOfABinaryPly) {
  const TempFolder folder;
  const TestMesh mesh = mixed_polygons();
  const std::string whole = binary_ply(mesh, false);
  const std::size_t body = ply_header("binary_little_endian", mesh).size();
  for (std::size_t length = body; length < whole.size(); ++length) {
    const std::string path = folder.write("cut.ply", whole.substr(0, length));
    expect_invalid([&] { read_mesh(path); }, {"cut.ply", "cut short"});
  }
}

TEST(MeshIo, TakesOnlyTheVertexIndexListOfAPlyFace) {
  const TempFolder folder;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar float texcoord\nproperty list uchar int vertex_index\n"
      "property list uchar uint flags\nend_header\n0 0 0\n1 0 0\n0 1 0\n6 0 0 1 0 0 1 3 0 1 2 2 7 7\n";
  const PolygonMesh read = read_mesh(folder.write("lists.ply", ply));
  EXPECT_EQ(read.corner_vertices, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(read.polygon_sizes, (std::vector<int>{3}));
}

TEST(MeshIo, WriteObjThrowsRuntimeErrorWhereItCannotWrite) {
  const TestMesh mesh = mixed_polygons();
  EXPECT_THROW(write_obj("/nonexistent-folder/mesh.obj", mesh.positions, mesh.corners, mesh.sizes), std::runtime_error);
}

struct BadFile {
  std::string name;
  std::string file;     // file name written in the temp folder
  std::string content;  // empty: the file is not created
  std::string says;     // besides the file name, the message holds this (if not empty)
};

class BadFileTest : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadFileTest, ThrowsInvalidArgumentNamingTheFile) {
  const TempFolder folder;
  const BadFile& bad = GetParam();
  const std::string path = bad.content.empty() ? folder.file(bad.file) : folder.write(bad.file, bad.content);
  try {
    read_mesh(path);
    ADD_FAILURE() << "read_mesh accepted " << bad.file;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(bad.file), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(bad.says), std::string::npos) << error.what();
  }
}

const std::string kTriangleVertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
const std::string kOffTriangle = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
const std::string kPlyTriangleHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";

INSTANTIATE_TEST_SUITE_P(
    BadFiles, BadFileTest,
    ::testing::Values(BadFile{"missing_file", "missing.obj", ""},
                      BadFile{"unknown_extension", "mesh.stl", "solid mesh\n"},
                      BadFile{"obj_index_out_of_range", "range.obj", kTriangleVertices + "f 1 2 4\n",
                              "line 4: face uses vertex 3, outside [0, 3)"},
                      BadFile{"obj_index_zero", "zero.obj", kTriangleVertices + "f 0 1 2\n",
                              "line 4: face corner '0' uses vertex 0, which OBJ does not have (indices start at 1"},
                      BadFile{"obj_two_corners", "two.obj", kTriangleVertices + "f 2 4\n",
                              "line 4: a face needs at least 3 corners, got 2"},
                      BadFile{"obj_relative_before_first", "relative.obj", kTriangleVertices + "f -1 -2 -4\n",
                              "line 4: face corner '-4' counts back past the first vertex"},
                      BadFile{"obj_fractional_corner", "fraction.obj", kTriangleVertices + "f 1 2.5 3\n",
                              "line 4: bad face corner '2.5'"},
                      BadFile{"obj_short_vertex", "short.obj", "v 0 0\n"},
                      BadFile{"obj_nan_vertex", "nan.obj", "v 0 nan 0\n", "line 1: a vertex needs 3 finite numbers"},
                      BadFile{"obj_huge_vertex", "huge.obj", "v 0 1e400 0\n", "line 1: a vertex needs 3 finite numbers"},
                      BadFile{"bom_only", "bom.obj", "\xEF\xBB\xBF", "holds no vertices"},
                      BadFile{"obj_bad_corner", "corner.obj", kTriangleVertices + "f 1 x 3\n"},
                      BadFile{"obj_without_vertices", "empty.obj", "# nothing here\n"},
                      BadFile{"off_without_header", "header.off", "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
                      BadFile{"off_index_out_of_range", "range.off", kOffTriangle + "3 0 1 3\n",
                              "face 0: face uses vertex 3, outside [0, 3)"},
                      BadFile{"off_negative_face_size", "negative.off", kOffTriangle + "-3 0 1 2\n",
                              "face 0: a face needs at least 3 corners, got -3"},
                      BadFile{"off_two_corner_face", "two.off", kOffTriangle + "2 0 1\n",
                              "face 0: a face needs at least 3 corners, got 2"},
                      BadFile{"off_missing_vertex", "vertex.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n"},
                      BadFile{"off_of_4d_points", "points4.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n",
                              "'4OFF' files are not supported"},
                      BadFile{"off_binary", "binary.off", "OFF BINARY\n", "binary OFF is not supported"},
                      BadFile{"off_missing_face", "face.off", kOffTriangle},
                      BadFile{"ply_index_out_of_range", "range.ply", kPlyTriangleHeader + "3 0 1 5\n",
                              "face 0: face uses vertex 5, outside [0, 3)"},
                      BadFile{"ply_negative_face_size", "negative.ply", kPlyTriangleHeader + "-3 0 1 2\n",
                              "face 0: bad list length -3"},
                      BadFile{"ply_two_corner_face", "two.ply", kPlyTriangleHeader + "2 0 1\n",
                              "face 0: a face needs at least 3 corners, got 2"},
                      BadFile{"ply_missing_face", "face.ply", kPlyTriangleHeader, "face 0 is missing"},
                      BadFile{"ply_without_z", "noz.ply",
                              "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                              "end_header\n0 0\n",
                              "the PLY vertex element has no 'z' property"},
                      BadFile{"ply_face_without_vertex_list", "nolist.ply",
                              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                              "property float z\nelement face 1\nproperty list uchar int corners\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                              "no 'vertex_indices' (or 'vertex_index') list property"},
                      BadFile{"ply_without_end_header", "open.ply", "ply\nformat ascii 1.0\nelement vertex 1\n",
                              "no end_header"},
                      BadFile{"ply_unknown_format", "format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n",
                              "PLY format 'binary_middle_endian' is not supported"}),
    param_name<BadFile>);

}  // namespace
}  // namespace shape_manifold::test
