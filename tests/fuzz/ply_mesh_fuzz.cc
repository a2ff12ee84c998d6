// PLY meshes and labels: ReadPlyMesh and ReadPlyLabels on the same bytes.
#include <cstddef>
#include <cstdint>

#include "render/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = rio10::fuzz::WriteScratchFile("labels.ply", rio10::fuzz::AsText(data, size));
  const auto mesh = rio10::ReadPlyMesh(path);
  const auto labels = rio10::ReadPlyLabels(path);
  (void)mesh;
  (void)labels;
  return 0;
}
