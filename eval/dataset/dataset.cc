#include "eval/dataset/dataset.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "metrics/base/file_io.h"
#include "metrics/base/text_parse.h"

namespace rio10 {
namespace fs = std::filesystem;

namespace {

std::string SceneFolder(SequenceId sequence) {
  return sequence.ToString().substr(0, 5);  // "seq02"
}

// A JPEG whose main image is cut short: no end-of-image marker (FF D9) after its last
// start-of-scan marker (FF DA). Entropy-coded data stuffs every FF with 00, so these bytes are
// markers; an EXIF thumbnail's own EOI comes before the main image's SOS.
bool IsTruncatedJpeg(std::string_view text) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  if (size < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) return false;  // not a JPEG
  std::size_t last_sos = 0, last_eoi = 0;
  for (std::size_t i = 2; i + 1 < size; ++i) {
    if (bytes[i] != 0xFF) continue;
    if (bytes[i + 1] == 0xDA) last_sos = i;
    if (bytes[i + 1] == 0xD9) last_eoi = i;
  }
  return last_sos == 0 || last_eoi < last_sos;
}

// cv::imread says nothing about why it failed, and decodes a truncated JPEG without an error
// (grey rows at the bottom): tell missing, empty, truncated and undecodable apart.
enum class ImageKind { kPng, kPngOrJpeg };

bool IsPng(std::string_view bytes) { return bytes.starts_with("\x89PNG\r\n\x1a\n"); }
bool IsJpeg(std::string_view bytes) { return bytes.starts_with("\xFF\xD8\xFF"); }

// A dataset image is 540 x 960; this bound only keeps a forged header from allocating GBs.
constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 26;

std::uint32_t BigEndian32(std::string_view bytes, std::size_t at) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < 4; ++i)
    value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

// Only PNG (and for colour images JPEG) bytes reach OpenCV, so no other decoder it carries
// (DICOM, TIFF, ...) ever sees dataset bytes; a PNG's declared size is checked before decoding.
Status CheckImageBytes(const fs::path& path, std::string_view bytes, ImageKind kind) {
  if (IsPng(bytes)) {
    if (bytes.size() < 24) return Error{path.string() + ": truncated PNG header"};
    const std::uint64_t pixels =
        std::uint64_t{BigEndian32(bytes, 16)} * std::uint64_t{BigEndian32(bytes, 20)};
    if (pixels > kMaxImagePixels) {
      return Error{path.string() + ": PNG of " + std::to_string(BigEndian32(bytes, 16)) + " x " +
                   std::to_string(BigEndian32(bytes, 20)) + " pixels, more than any RIO10 image"};
    }
    return OkStatus();
  }
  if (kind == ImageKind::kPngOrJpeg && IsJpeg(bytes)) {
    if (IsTruncatedJpeg(bytes)) {
      return Error{path.string() +
                   ": truncated JPEG (no end-of-image marker after the image data)"};
    }
    return OkStatus();
  }
  return Error{path.string() + ": not a " +
               std::string(kind == ImageKind::kPng ? "PNG" : "PNG or JPEG") +
               " file (its first bytes are no such signature)"};
}

Expected<cv::Mat> ReadImageFile(const fs::path& path, int flags, ImageKind kind) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Error{path.string() + ": file not found"};
  Expected<std::string> bytes = ReadFile(path);
  if (!bytes) return bytes.error();
  if (bytes->empty()) return Error{path.string() + ": file is empty"};
  if (Status checked = CheckImageBytes(path, *bytes, kind); !checked.ok()) return checked.error();
  const cv::Mat encoded(1, static_cast<int>(bytes->size()), CV_8UC1, bytes->data());
  cv::Mat image;
  try {
    image = cv::imdecode(encoded, flags);
  } catch (const cv::Exception& e) {
    return Error{path.string() + ": cannot decode the image: " + e.what()};
  }
  if (image.empty()) {
    return Error{path.string() + ": cannot decode the image (truncated or not an image file)"};
  }
  return image;
}

std::string DescribeType(const cv::Mat& image) {
  const int depth = image.depth();
  const char* depth_name = depth == CV_8U    ? "8-bit"
                           : depth == CV_16U ? "16-bit"
                           : depth == CV_32F ? "32-bit float"
                                             : "other";
  return std::string(depth_name) + " " + std::to_string(image.channels()) + "-channel";
}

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
  auto image = ReadImageFile(path, cv::IMREAD_UNCHANGED, ImageKind::kPng);
  if (!image) return image.error();
  if (image->type() != CV_16UC1) {
    return Error{path.string() + ": expected a 16-bit single-channel depth PNG, found " +
                 DescribeType(*image)};
  }
  DepthImage depth(image->cols, image->rows);
  for (int row = 0; row < image->rows; ++row) {
    const auto* src = image->ptr<std::uint16_t>(row);
    std::copy(src, src + image->cols, depth.pixels.begin() + std::size_t(row) * image->cols);
  }
  return depth;
}

Expected<ColorImage> ReadColorImage(const fs::path& path) {
  auto image = ReadImageFile(path, cv::IMREAD_COLOR, ImageKind::kPngOrJpeg);
  if (!image) return image.error();
  ColorImage color(image->cols, image->rows);
  for (int row = 0; row < image->rows; ++row) {
    const auto* src = image->ptr<cv::Vec3b>(row);
    for (int col = 0; col < image->cols; ++col) {
      color.at(col, row) = Rgb8{src[col][2], src[col][1], src[col][0]};
    }
  }
  return color;
}

Expected<InstanceImage> ReadInstancePng(const fs::path& path) {
  auto image = ReadImageFile(path, cv::IMREAD_UNCHANGED, ImageKind::kPng);
  if (!image) return image.error();
  if (image->channels() != 1 || (image->depth() != CV_16U && image->depth() != CV_8U)) {
    return Error{path.string() + ": expected an 8- or 16-bit single-channel instance PNG, found " +
                 DescribeType(*image)};
  }
  cv::Mat ids;
  image->convertTo(ids, CV_16U);
  InstanceImage instances(ids.cols, ids.rows);
  for (int row = 0; row < ids.rows; ++row) {
    const auto* src = ids.ptr<std::uint16_t>(row);
    std::copy(src, src + ids.cols, instances.pixels.begin() + std::size_t(row) * ids.cols);
  }
  return instances;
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
