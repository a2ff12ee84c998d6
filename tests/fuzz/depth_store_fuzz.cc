// Depth store: DepthStore::Open, then Read of every frame it lists (the bytes go to a scratch
// file).
#include <cstddef>
#include <cstdint>

#include "eval/dataset/depth_store.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = rio10::fuzz::WriteScratchFile("depth.store", rio10::fuzz::AsText(data, size));
  const auto store = rio10::DepthStore::Open(path);
  if (!store.ok()) return 0;
  rio10::DepthImage depth;
  for (const auto& frame : store->Frames()) {
    (void)store->Contains(frame);
    (void)store->Read(frame, &depth);
  }
  return 0;
}
