#include "metrics/base/embedded_text.h"

namespace rio10 {

void AppendEmbeddedChunks(const std::string_view* chunks, std::size_t count, std::string& out) {
  for (std::size_t i = 0; i < count; ++i) out += chunks[i];
}

std::string JoinEmbeddedChunks(const std::string_view* chunks, std::size_t count) {
  std::string out;
  AppendEmbeddedChunks(chunks, count, out);
  return out;
}

}  // namespace rio10
