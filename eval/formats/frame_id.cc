#include "eval/formats/frame_id.h"

#include <cstdio>

namespace rio10 {
namespace {

bool AllDigits(std::string_view text) {
  if (text.empty()) return false;
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

int ToInt(std::string_view digits) {
  int value = 0;
  for (const char c : digits) value = value * 10 + (c - '0');
  return value;
}

bool Fail(std::string* why, std::string message) {
  if (why != nullptr) *why = std::move(message);
  return false;
}

bool ParseSequenceInto(std::string_view text, SequenceId* out, std::string* why) {
  // seqXX_YY
  if (text.size() != 8 || text.substr(0, 3) != "seq" || text[5] != '_' ||
      !AllDigits(text.substr(3, 2)) || !AllDigits(text.substr(6, 2))) {
    return Fail(why, "expected a sequence id like seq02_03 (seq + 2 digits + _ + 2 digits)");
  }
  out->scene = ToInt(text.substr(3, 2));
  out->scan = ToInt(text.substr(6, 2));
  if (out->scene < 1 || out->scan < 1) {
    return Fail(why, "scene and scan numbers start at 01");
  }
  return true;
}

}  // namespace

std::string SequenceId::ToString() const {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "seq%02d_%02d", scene, scan);
  return buffer;
}

std::string FrameId::ToString() const { return sequence.ToString() + "/" + FileStem(); }

std::string FrameId::FileStem() const {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "frame-%06d", index);
  return buffer;
}

std::optional<SequenceId> ParseSequenceId(std::string_view text, std::string* why) {
  SequenceId id;
  if (!ParseSequenceInto(text, &id, why)) return std::nullopt;
  return id;
}

std::optional<FrameId> ParseFrameId(std::string_view text, std::string* why) {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) {
    Fail(why, "expected a frame id like seq02_03/frame-000042 (no '/' found)");
    return std::nullopt;
  }
  FrameId id;
  if (!ParseSequenceInto(text.substr(0, slash), &id.sequence, why)) return std::nullopt;
  const std::string_view frame = text.substr(slash + 1);
  if (frame.size() != 12 || frame.substr(0, 6) != "frame-" || !AllDigits(frame.substr(6))) {
    Fail(why, "expected frame-NNNNNN (6 digits) after the '/'");
    return std::nullopt;
  }
  id.index = ToInt(frame.substr(6));
  return id;
}

std::optional<int> FrameIndexOfFileName(std::string_view file_name) {
  if (file_name.size() < 13 || file_name.substr(0, 6) != "frame-" ||
      !AllDigits(file_name.substr(6, 6)) || file_name[12] != '.') {
    return std::nullopt;
  }
  return ToInt(file_name.substr(6, 6));
}

}  // namespace rio10
