#include "eval/dataset/dataset.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "metrics/base/file_io.h"
#include "metrics/base/image_decode.h"
#include "metrics/base/text_parse.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace {

std::string SceneFolder(SequenceId sequence) {
  return sequence.ToString().substr(0, 5);  // "seq02"
}

// The bytes of a dataset image into `bytes`: missing and empty files told apart (the decoders
// of metrics/base/image_decode.h check the signature and say why the rest fails).
Status ReadImageBytesInto(const fs::path& path, std::string& bytes) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Error{path.string() + ": file not found"};
  if (Status read = ReadFileInto(path, bytes); !read) return read;
  if (bytes.empty()) return Error{path.string() + ": file is empty"};
  return OkStatus();
}

// A one-channel PNG (IMREAD_UNCHANGED) of an allowed bit depth into `image`; `what` names the
// image kind; `bytes` and `image` are buffers the caller may reuse.
Status ReadGreyPngInto(const fs::path& path, bool eight_bit_allowed, const char* what,
                       std::string& bytes, Image<std::uint16_t>& image) {
  if (Status read = ReadImageBytesInto(path, bytes); !read) return read;
  const std::string name = path.string();
  Expected<PngLayout> layout = ReadPngLayout(bytes, name);
  if (!layout) return layout.error();
  if (layout->channels != 1 || (layout->bit_depth == 8 && !eight_bit_allowed)) {
    return Error{name + ": expected " + what + ", found " + layout->Describe()};
  }
  return DecodeGreyPngInto(bytes, name, image);
}

Expected<Image<std::uint16_t>> ReadGreyPngFile(const fs::path& path, bool eight_bit_allowed,
                                               const char* what) {
  std::string bytes;
  Image<std::uint16_t> image;
  if (Status s = ReadGreyPngInto(path, eight_bit_allowed, what, bytes, image); !s) {
    return s.error();
  }
  return image;
}

constexpr const char* kDepthPngKind = "a 16-bit single-channel depth PNG";

}  // namespace

Expected<Dataset> Dataset::Open(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return Error{root.string() + ": dataset folder not found"};
  auto benchmark = Benchmark::ForDataset(root);
  if (!benchmark) return benchmark.error();
  Dataset dataset;
  dataset.root_ = root;
  dataset.benchmark_ = std::move(*benchmark);
  return dataset;
}

fs::path Dataset::SequenceDir(SequenceId sequence) const {
  return root_ / SceneFolder(sequence) / sequence.ToString();
}
fs::path Dataset::ColorPath(const FrameId& frame) const {
  return SequenceDir(frame.sequence) / (frame.FileStem() + ".color.jpg");
}
fs::path Dataset::PosePath(const FrameId& frame) const {
  return SequenceDir(frame.sequence) / (frame.FileStem() + ".pose.txt");
}
fs::path Dataset::DepthPath(const FrameId& frame) const {
  return SequenceDir(frame.sequence) / (frame.FileStem() + ".rendered.depth.png");
}
fs::path Dataset::InstancesPath(const FrameId& frame) const {
  return root_ / "semantics" / frame.sequence.ToString() / (frame.FileStem() + ".instances.png");
}
fs::path Dataset::InstanceLabelsPath(SequenceId sequence) const {
  return root_ / "semantics" / sequence.ToString() / "instances.txt";
}
fs::path Dataset::ModelDir(SequenceId sequence) const {
  return root_ / "models" / sequence.ToString();
}

Expected<std::vector<FrameId>> Dataset::ListFrames(SequenceId sequence) const {
  const fs::path dir = SequenceDir(sequence);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Error{dir.string() + ": sequence folder not found"};
  std::set<int> indices;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto index = FrameIndexOfFileName(name);
    if (!index) continue;
    const std::string_view suffix = std::string_view(name).substr(12);
    if (suffix == ".color.jpg" || suffix == ".pose.txt" || suffix == ".rendered.depth.png") {
      indices.insert(*index);
    }
  }
  if (ec) return Error{dir.string() + ": cannot list folder: " + ec.message()};
  if (indices.empty()) return Error{dir.string() + ": no frame-NNNNNN.* files in the folder"};
  std::vector<FrameId> frames;
  frames.reserve(indices.size());
  for (const int index : indices) frames.push_back(FrameId{sequence, index});
  return frames;
}

Expected<std::vector<FrameId>> Dataset::ListFrames(Split split) const {
  std::vector<FrameId> frames;
  for (const SequenceId sequence : benchmark_.Sequences(split)) {
    auto sequence_frames = ListFrames(sequence);
    if (!sequence_frames) return sequence_frames.error();
    frames.insert(frames.end(), sequence_frames->begin(), sequence_frames->end());
  }
  return frames;
}

Expected<Pose> ReadPoseMatrixFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Error{path.string() + ": file not found"};
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  Eigen::Matrix4d matrix;
  std::vector<std::string_view> tokens;
  int count = 0;
  LineCursor lines(*text);
  std::string_view line;
  while (lines.Next(line)) {
    SplitBlanks(line, tokens);
    for (const std::string_view token : tokens) {
      if (count == 16) {
        return Error{path.string() + ": more than 16 numbers ('" + std::string(token) + "')"};
      }
      const std::optional<double> value = ParseDouble(token);
      if (!value || !std::isfinite(*value)) {
        return Error{path.string() + ": number " + std::to_string(count + 1) + " '" +
                     std::string(token) + "' is not a finite number"};
      }
      matrix(count / 4, count % 4) = *value;
      ++count;
    }
  }
  if (count < 16) {
    return Error{path.string() + ": expected 16 numbers (4 rows of 4), found " +
                 std::to_string(count) + " (truncated file?)"};
  }
  if ((matrix.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
    return Error{path.string() + ": the last row must be 0 0 0 1"};
  }
  const Eigen::Matrix3d rotation = matrix.topLeftCorner<3, 3>();
  const double orthonormal_error =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormal_error > 1e-3 || rotation.determinant() < 0) {
    return Error{path.string() + ": the upper-left 3x3 block is not a rotation (off by " +
                 std::to_string(orthonormal_error) + ")"};
  }
  return Pose::FromMatrix(matrix);
}

Status WritePoseMatrixFile(const fs::path& path, const Pose& world_from_cam) {
  const Eigen::Matrix4d m = world_from_cam.Matrix();
  std::ostringstream out;
  out.precision(9);
  for (int r = 0; r < 4; ++r) {
    out << m(r, 0) << ' ' << m(r, 1) << ' ' << m(r, 2) << ' ' << m(r, 3) << '\n';
  }
  return WriteFileAtomically(path, out.str());
}

Expected<DepthImage> ReadDepthPng(const fs::path& path) {
  return ReadGreyPngFile(path, false, kDepthPngKind);
}

Status ReadDepthPngInto(const fs::path& path, std::string& file_bytes, DepthImage& depth_mm) {
  return ReadGreyPngInto(path, false, kDepthPngKind, file_bytes, depth_mm);
}

Expected<ColorImage> ReadColorImage(const fs::path& path) {
  std::string bytes;
  if (Status read = ReadImageBytesInto(path, bytes); !read) return read.error();
  return DecodeColorImage(bytes, path.string());
}

Expected<InstanceImage> ReadInstancePng(const fs::path& path) {
  return ReadGreyPngFile(path, true, "an 8- or 16-bit single-channel instance PNG");
}

Expected<std::map<int, std::string>> ReadInstanceLabels(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": file not found"};
  std::map<int, std::string> labels;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
    std::istringstream fields(line);
    int id = 0;
    std::string label;
    if (!(fields >> id) || id < 0) {
      return Error{path.string() + ":" + std::to_string(line_number) +
                   ": expected `id label`, got '" + line + "'"};
    }
    std::getline(fields >> std::ws, label);
    if (!labels.emplace(id, label).second) {
      return Error{path.string() + ":" + std::to_string(line_number) + ": instance id " +
                   std::to_string(id) + " is listed twice"};
    }
  }
  return labels;
}

}  // namespace rio10
