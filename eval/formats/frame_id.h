// Sequence and frame identifiers of the RIO10 layout (docs/FORMATS.md#dataset-layout):
// sequence `seqXX_YY` (scene XX, scan YY; scan 01 trains, 02 validates, 03+ test) and
// frame `seqXX_YY/frame-NNNNNN` (six-digit index).
#pragma once

#include <compare>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace rio10 {

struct SequenceId {
  int scene = 0;  // 1..99
  int scan = 0;   // 1..99

  std::string ToString() const;  // "seq02_03"
  auto operator<=>(const SequenceId&) const = default;
};

struct FrameId {
  SequenceId sequence;
  int index = 0;  // 0..999999

  std::string ToString() const;  // "seq02_03/frame-000042"
  // "frame-000042", the file name stem inside the sequence folder.
  std::string FileStem() const;
  // A dense 64-bit key that orders like the id (for hash maps and sorting).
  std::uint64_t Key() const {
    return (static_cast<std::uint64_t>(sequence.scene) << 40) |
           (static_cast<std::uint64_t>(sequence.scan) << 24) | static_cast<std::uint64_t>(index);
  }
  auto operator<=>(const FrameId&) const = default;
};

// Strict parsers: exactly `seq` + 2 digits + `_` + 2 digits (scene and scan >= 1), and
// `/frame-` + 6 digits for frames. On failure `why` (if given) says what is wrong.
std::optional<SequenceId> ParseSequenceId(std::string_view text, std::string* why = nullptr);
std::optional<FrameId> ParseFrameId(std::string_view text, std::string* why = nullptr);

// The frame index of a file name such as "frame-000042.color.jpg"; nullopt for other names.
std::optional<int> FrameIndexOfFileName(std::string_view file_name);

}  // namespace rio10

template <>
struct std::hash<rio10::FrameId> {
  std::size_t operator()(const rio10::FrameId& id) const noexcept {
    return std::hash<std::uint64_t>{}(id.Key());
  }
};
template <>
struct std::hash<rio10::SequenceId> {
  std::size_t operator()(const rio10::SequenceId& id) const noexcept {
    return std::hash<int>{}(id.scene * 1000 + id.scan);
  }
};
