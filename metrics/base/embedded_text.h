// Files compiled into the binary by cmake/EmbedFile.cmake arrive as arrays of string_view
// chunks (a single literal has a length limit); these put a file's chunks back together.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rio10 {

void AppendEmbeddedChunks(const std::string_view* chunks, std::size_t count, std::string& out);
std::string JoinEmbeddedChunks(const std::string_view* chunks, std::size_t count);

}  // namespace rio10
