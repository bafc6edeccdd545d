// Fuzz target of the mesh readers: the first byte picks the format (OBJ, OFF or PLY), the rest is the
// file. read_mesh() must read it or refuse it with std::invalid_argument; what it reads must have
// finite positions and polygons that MeshTopology accepts or refuses the same way.

#include "shape_manifold/mesh_io.h"
#include "shape_manifold/mesh_topology.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

// One file per process and format, rewritten for every input (read_mesh() takes a path), removed at exit.
struct ScratchFiles {
  std::string paths[3];
  ScratchFiles() {
    const char* const extensions[] = {"obj", "off", "ply"};
    for (int i = 0; i < 3; ++i) paths[i] = "/tmp/shape_manifold_fuzz_" + std::to_string(getpid()) + "." + extensions[i];
  }
  ~ScratchFiles() {
    for (const std::string& path : paths) std::remove(path.c_str());
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const ScratchFiles scratch;
  const std::string& path = scratch.paths[data[0] % 3];
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  shape_manifold::PolygonMesh mesh;
  try {
    mesh = shape_manifold::read_mesh(path);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  if (!mesh.positions.allFinite()) std::abort();  // a reader must refuse what it cannot read faithfully
  try {
    shape_manifold::MeshTopology::from_polygons(static_cast<int>(mesh.positions.rows()), mesh.corner_vertices,
                                                mesh.polygon_sizes);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
