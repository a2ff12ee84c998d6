// OBJ meshes: ReadObjMesh. The input is split at NUL bytes into mesh.obj, mesh.refined.mtl and
// mesh.refined_0.png, written side by side in the scratch folder (the names the RIO10 layout
// uses, so a seed's `mtllib` / `map_Kd` lines find them).
#include <cstddef>
#include <cstdint>

#include "render/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = rio10::fuzz::SplitInput(rio10::fuzz::AsText(data, size), '\0', 3);
  const auto obj = rio10::fuzz::WriteScratchFile("mesh.obj", parts[0]);
  rio10::fuzz::WriteScratchFile("mesh.refined.mtl", parts.size() > 1 ? parts[1] : "");
  rio10::fuzz::WriteScratchFile("mesh.refined_0.png", parts.size() > 2 ? parts[2] : "");
  const auto mesh = rio10::ReadObjMesh(obj);
  (void)mesh;
  return 0;
}
